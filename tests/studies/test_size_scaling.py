"""Size scaling (Eqs. 14-20, Fig. 10), K scaling (Eqs. 21-22) and their CLI commands."""

from __future__ import annotations

import json

import numpy as np
import pytest

from chute.cli.main import main
from chute.core.solve import IPMParameters
from chute.core.two_stage import ReferenceDeployment
from chute.studies.scaling.k import k_scaling_power_law, k_scaling_simulation
from chute.studies.scaling.size import default_reference, large_sigma_limit, size_scaling

#: The paper's reference deployment in SI (Size Scaling section; K = 0.0786 is the catalog's)
REF = ReferenceDeployment(
    weight=911.885,
    density=1.08745,
    v_ff=53.645,
    t_ep=1.18,
    k=0.0786,
    sigma0=1.85806,
    sigma_f=34.8387,
)


def _by(points, opening, method):
    return [p for p in points if p.opening == opening and p.method == method]


def test_ratios_are_one_at_sigma_one():
    # reference: chute 2 = chute 1 when sigma = 1 (identity of the scaling)
    for p in size_scaling([1.0], REF):
        assert p.v0_ratio == pytest.approx(1.0, abs=1e-12)
        assert p.a_max_ratio == pytest.approx(1.0, abs=1e-12)
        assert p.t_max_ratio == pytest.approx(1.0, abs=1e-12)


def test_default_reference_is_the_papers_set():
    # reference: the brief's SI values of the paper's Sabre 150 set; Eq. 8 gives v0 = 39.064 m/s
    ref = default_reference()
    assert ref.v0() == pytest.approx(39.064, rel=1e-4)
    assert ref.v0() / 0.3048 == pytest.approx(128.2, abs=0.05)  # not the stated 125 ft/s


def test_instant_law_eqs17_18_reproduced_by_simulation_in_rp_only_regime():
    # reference: Eqs. 17-18 (a ~ sigma, t ~ sigma^-1.06). They are exact consequences of
    # Eqs. 11-12 where a_max depends on R_p only: tiny Z0 (Sigma0 -> 0) and large R_p. There the
    # local exponents are within ~0.01 of 1/3 (gravity corrections ~ 1/a_max ~ 3 %), so over
    # sigma in [0.8, 1.25] sigma^(3e) differs from the law by < 0.3 %; allow 1 %.
    ref = ReferenceDeployment(
        weight=900.0, density=1.0, v_ff=55.0, t_ep=0.0, k=2.0, sigma0=0.002, sigma_f=300.0
    )
    base = IPMParameters(900.0, 1.0, 55.0, 2.0, 0.002, 300.0)
    assert base.r_p > 4e4 and base.z0 < 5e-3
    pts = size_scaling([0.8, 1.25], ref, openings=("instant",))
    for law, sim in zip(
        _by(pts, "instant", "power_law"), _by(pts, "instant", "simulation"), strict=True
    ):
        assert sim.a_max_location == "interior"
        assert sim.a_max_ratio == pytest.approx(law.a_max_ratio, rel=0.01)
        # Eq. 18's sigma^-1.06 comes from the fitted -0.354 of Eq. 12; the exact gravity-free
        # similarity (tau_max ~ R_p^-1/3) gives sigma^-1: the simulation follows the latter
        assert sim.t_max_ratio == pytest.approx(sim.scale**-1.0, rel=0.01)
        assert sim.t_max_ratio == pytest.approx(law.t_max_ratio, rel=0.02)


def test_instant_law_at_reference_design_reports_its_z0_effect():
    # reference: Eq. 17 at sigma = 0.89; at the reference design Z0 = 3.2 at v0 = v_ff, so the
    # simulated ratio is larger than the law (Z0 ~ sigma^2 also changes); measured 0.907 vs 0.89
    law, sim = (p.a_max_ratio for p in size_scaling([0.89], REF, ("instant",)))
    assert law == pytest.approx(0.89)
    assert 0.89 < sim < 0.93


def test_sabre_120_vs_150():
    # reference: the paper, Size Scaling: sigma ~ 0.89 gives a120/a150 = 1.13 and v0 ratio 1.12.
    # Its Eq. 8 reference v0 (125 ft/s stated vs 128.2 ft/s computed) differs by 2.5 %, and the
    # printed ratios have two decimals, so agreement is expected at the 2-3 % level, not better.
    pts = size_scaling([0.89], REF, ("nominal",))
    law, sim = _by(pts, "nominal", "power_law")[0], _by(pts, "nominal", "simulation")[0]
    assert law.v0_ratio == pytest.approx(1.12, rel=0.02)
    assert law.a_max_ratio == pytest.approx(1.13, rel=0.04)
    assert sim.a_max_ratio == pytest.approx(1.13, rel=0.03)
    assert law.a_max_ratio > 1 and sim.a_max_ratio > 1  # smaller canopy opens harder


def test_nominal_power_law_tends_to_eqs19_20():
    # reference: Eqs. 19-20, the large-sigma limit of Eqs. 15-16 (v0_2 -> v_T1 / sigma); the
    # printed exponents differ by <= 0.008, i.e. <= 2.5 % at sigma = 20, and Eq. 8's v0 is
    # within 0.1 % of v_T at sigma = 20 (exp(-2 g t_ep sigma^2/v_T) is negligible)
    s = 20.0
    law = _by(size_scaling([s], REF, ("nominal",), ("power_law",)), "nominal", "power_law")[0]
    lim = large_sigma_limit([s], REF)
    assert law.a_max_ratio == pytest.approx(lim["a_max_ratio"][0], rel=0.03)
    assert law.t_max_ratio == pytest.approx(lim["t_max_ratio"][0], rel=0.03)


def test_k_scaling_simulation_matches_eqs21_22_in_rp_only_regime():
    # reference: Eqs. 21-22 follow from Eqs. 11-12 at fixed W, v0; where a_max depends on R_p
    # only (tiny Z0, large R_p) the exact exponents are within ~0.01 of 1/3, i.e. < 1 % over a
    # factor 2 in rho K
    p1 = IPMParameters(900.0, 1.0, 55.0, 2.0, 0.002, 300.0)
    sim = k_scaling_simulation(p1, k_2=4.0)
    law = k_scaling_power_law(sim.a_max_1_g, sim.t_max_1_s, 1.0, 2.0, 1.0, 4.0)
    assert sim.a_max_ratio == pytest.approx(law.a_max_ratio, rel=0.01)
    # t: the exact large-R_p exponent is -1/3, not Eq. 12's fitted -0.354 (2^0.021 = 1.5 %)
    assert sim.t_max_ratio == pytest.approx(2.0 ** (-1.0 / 3.0), rel=0.01)
    assert sim.t_max_ratio == pytest.approx(law.t_max_ratio, rel=0.02)
    same = k_scaling_simulation(p1)
    assert same.a_max_ratio == pytest.approx(1.0, abs=1e-12)


def _run(capsys, argv):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_size_scaling_json(capsys):
    code, out, _ = _run(capsys, ["size-scaling", "--sigma", "0.89,1", "--json"])
    assert code == 0
    rows = json.loads(out)
    assert len(rows) == 8
    assert {"sigma", "v0_ratio", "a_max_ratio", "t_max_ratio", "method", "opening"} <= set(rows[0])
    one = [r for r in rows if r["sigma"] == 1.0]
    assert all(abs(r["a_max_ratio"] - 1.0) < 1e-12 for r in one)


def test_cli_size_scaling_bad_sigma(capsys):
    code, _, err = _run(capsys, ["size-scaling", "--sigma", "0,1"])
    assert code == 2 and "--sigma" in err and "Traceback" not in err


def test_cli_size_scaling_imperial_reference(capsys):
    # reference: the same Sabre 150 set given in imperial units must give the same ratios
    argv = [
        "size-scaling",
        "--sigma",
        "0.89",
        "--json",
        "--weight",
        "205 lbf",
        "--density",
        "0.00211 slug/ft^3",
        "--v-ff",
        "176 ft/s",
        "--t-ep",
        "1.18 s",
        "--sigma0",
        "20 ft^2",
    ]
    code, out, _ = _run(capsys, argv)
    rows = {(r["opening"], r["method"]): r for r in json.loads(out)}
    ref = {(p.opening, p.method): p for p in size_scaling([0.89], REF)}
    assert code == 0
    for key, p in ref.items():
        assert rows[key]["a_max_ratio"] == pytest.approx(p.a_max_ratio, rel=1e-4)


def test_cli_k_scaling(capsys):
    code, out, _ = _run(capsys, ["k-scaling", "--k2", "0.1572", "--json"])
    assert code == 0
    res = json.loads(out)["results"]
    assert [r["method"] for r in res] == ["power_law", "simulation"]
    # reference: Eq. 21 with rho K doubled (0.0786 -> 0.1572): 2^0.332
    assert res[0]["a_max_ratio"] == pytest.approx(2.0**0.332)
    code, _, err = _run(capsys, ["k-scaling", "--a-max-g", "5"])
    assert code == 2 and "--t-max" in err


def test_cli_size_scaling_plot(tmp_path, capsys):
    path = tmp_path / "fig10.png"
    code, _, _ = _run(capsys, ["size-scaling", "--plot", str(path)])
    assert code == 0 and path.stat().st_size > 10_000


def test_default_reference_matches_si_constants():
    ref = default_reference()
    assert ref.weight == pytest.approx(REF.weight, rel=1e-5)
    assert ref.density == pytest.approx(REF.density, rel=1e-4)
    assert np.isclose(ref.sigma_f, REF.sigma_f, rtol=1e-5)
