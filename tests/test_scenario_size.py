"""A canopy given by its size (issue 18, item 1): the paper's size scaling, sources, labels."""

from __future__ import annotations

import math

import pytest

from chute import api
from chute.catalog import get_canopy, reference_scenario
from chute.cli.main import main
from chute.core.inputs import k_estimate
from chute.errors import InputError
from chute.scenario import resolve_inputs

FT2 = 0.3048**2
ISSUE = {"weight": "100 kg", "altitude": "3000 m", "v_ff": "55 m/s"}


def test_area_alone_scales_the_sabre_150_by_the_size_laws():
    i = resolve_inputs(area="170 ft^2", **ISSUE)
    ref, sabre = reference_scenario(), get_canopy("Sabre 150")
    sigma = math.sqrt(170 / 150)
    assert i.scale == pytest.approx(sigma, rel=1e-12)
    assert i.area == pytest.approx(170 * FT2, rel=1e-12)
    assert i.params.sigma0 == pytest.approx(ref.sigma0 * sigma**2, rel=1e-12)
    assert i.params.k == pytest.approx(sabre.k * sigma**3, rel=1e-12)
    assert i.t_ep == pytest.approx(ref.t_ep * sigma, rel=1e-12)
    assert i.params.sigma_f == pytest.approx(2.5 * 170 * FT2, rel=1e-12)
    assert i.label == "custom 170 ft^2 scaled from Sabre 150"
    assert i.reference == "Sabre 150"
    for name in ("sigma0", "sigma_f", "k", "t_ep"):
        assert i.sources[name].startswith("scaled from Sabre 150 by sigma = 1.0646"), name


def test_given_values_are_not_scaled():
    i = resolve_inputs(area="170 ft^2", k=0.05, t_ep="1 s", sigma0="21 ft^2")
    assert (i.params.k, i.t_ep) == (0.05, 1.0)
    assert i.params.sigma0 == pytest.approx(21 * FT2)
    assert i.sources["k"] == i.sources["t_ep"] == i.sources["sigma0"] == "option"


def test_resizing_a_canopy_to_its_own_area_changes_nothing():
    base = resolve_inputs()
    same = resolve_inputs(canopy="Sabre 150", area="150 ft^2")
    assert same.scale == pytest.approx(1.0)
    assert same.params == base.params and same.t_ep == base.t_ep


def test_canopy_name_with_area_scales_from_that_canopy():
    i = resolve_inputs(canopy="sabre 120", area="150 ft^2")
    s120 = get_canopy("Sabre 120")
    sigma = math.sqrt(150 / 120)
    assert i.params.sigma0 == pytest.approx(s120.sigma0_m2 * sigma**2, rel=1e-12)
    assert i.params.k == pytest.approx(s120.k * sigma**3, rel=1e-12)
    assert i.label == "custom 150 ft^2 scaled from Sabre 120"
    assert "scaled from Sabre 120" in i.sources["k"]


def test_custom_canopy_needs_its_size_and_accepts_drag_areas():
    with pytest.raises(InputError) as info:
        resolve_inputs(canopy="custom")
    assert info.value.field == "canopy"
    i = resolve_inputs(canopy="custom", sigma_f="425 ft^2", sigma0="22 ft^2", k=0.09)
    assert i.area == pytest.approx(170 * FT2, rel=1e-12)  # S = Sigma_f / C_D(t_f)
    assert (i.params.k, i.sources["sigma0"]) == (0.09, "option")
    assert "scaled from Sabre 150" in i.sources["t_ep"]
    assert i.label.startswith("custom 170 ft^2") and "Sabre 150" in i.label
    j = resolve_inputs(canopy="Custom", area="170 ft^2")
    assert j.params == resolve_inputs(area="170 ft^2").params


def test_eq7_gives_k_sigma3_with_the_slider_mass_held():
    # Eq. 7: K ~ rho L_chord L_span Sigma0 / (m_slider L_line). Every length x sigma, Sigma0 and
    # the slider area x sigma^2: K x sigma^3 with the slider mass held (Eq. 14); a slider whose
    # mass grew with its fabric (x sigma^2) would give K x sigma only.
    s = 1.3
    k1 = k_estimate(1.5, 1.1, 2.0, 6.0, 1.9, 0.3, 5.0)
    held = k_estimate(1.5, 1.1, 2.0 * s, 6.0 * s, 1.9 * s**2, 0.3, 5.0 * s)
    fabric = k_estimate(1.5, 1.1, 2.0 * s, 6.0 * s, 1.9 * s**2, 0.3 * s**2, 5.0 * s)
    assert held / k1 == pytest.approx(s**3)
    assert fabric / k1 == pytest.approx(s)


def test_the_issue_example_matches_size_scaling(capsys):
    sim = api.simulate(area="170 ft^2", **ISSUE)
    assert sim.solution.a_max_g == pytest.approx(5.061, abs=5e-4)
    sized = api.size_scaling(scale=f"{math.sqrt(170 / 150):.6f}", **ISSUE).to_dict()["points"]
    rows = [r for r in sized if r["method"] == "simulation" and r["opening"] == "nominal"]
    assert rows[0]["a_max_g"] == pytest.approx(sim.solution.a_max_g, rel=1e-3)
    argv = ["simulate", "--area", "170 ft^2"]
    for key, value in ISSUE.items():
        argv += ["--" + key.replace("_", "-"), value]
    rc = main(argv)
    out = capsys.readouterr().out
    assert rc == 0
    assert "(custom 170 ft^2 scaled from Sabre 150," in out.splitlines()[0]
    assert "catalog Sabre 150" not in out


def test_default_run_is_unchanged(capsys):
    assert main(["simulate"]) == 0
    assert capsys.readouterr().out.startswith("a_max 4.646 g at t_max 0.4562 s")


def test_compare_d0_follows_the_area():
    c = api.compare(area="170 ft^2").to_dict()
    assert c["classical_inputs"]["area_m2"] == pytest.approx(170 * FT2, rel=1e-12)
    c = api.compare(canopy="custom", sigma_f="425 ft^2").to_dict()
    assert c["classical_inputs"]["area_m2"] == pytest.approx(170 * FT2, rel=1e-12)
