"""The canopy's size in dispersion and design (issue 18): the same size laws as resolve_inputs."""

from __future__ import annotations

import numpy as np
import pytest

from chute import api
from chute.cli.main import main
from chute.scenario import resolve_inputs
from chute.studies.dispersion.inputs import spec_from_scenario
from chute.studies.dispersion.samples import scenario_arrays, uniforms

FT2 = 0.3048**2


def test_a_dispersed_area_resizes_sigma0_k_and_t_ep_per_sample():
    spec = spec_from_scenario({"area": "uniform(120 ft^2, 220 ft^2)"}, n=64, seed=3)
    x = scenario_arrays(spec, uniforms(spec, 0, 64))
    for i in (0, 17, 63):
        s = float(x["sigma_f"][i]) / 2.5  # Sigma_f = C_D(t_f) S
        r = resolve_inputs(area=f"{s!r} m^2")
        assert x["sigma0"][i] == pytest.approx(r.params.sigma0, rel=1e-9)
        assert x["k"][i] == pytest.approx(r.params.k, rel=1e-9)
        assert x["t_ep"][i] == pytest.approx(r.t_ep, rel=1e-9)
        assert x["v0"][i] == pytest.approx(r.params.v0, rel=1e-9)


def test_a_dispersed_area_keeps_the_values_given():
    spec = spec_from_scenario(
        {"area": "uniform(120 ft^2, 220 ft^2)", "k": 0.05, "t_ep": "1 s"}, n=16, seed=1
    )
    x = scenario_arrays(spec, uniforms(spec, 0, 16))
    assert np.all(x["k"] == 0.05) and np.all(x["t_ep"] == 1.0)


@pytest.mark.parametrize(
    "vary,rng,back",
    [
        ("k", "0.03,0.2", lambda v: {"k": v}),
        ("t_ep", "0.5 s,3 s", lambda v: {"t_ep": f"{v!r} s"}),
        ("area", "100 ft^2,300 ft^2", lambda v: {"area": f"{v!r} m^2"}),
    ],
)
def test_design_new_variables_put_back_into_simulate(vary, rng, back):
    d = api.design(vary=vary, range=rng, target="a_max <= 4 g").to_dict()
    a = api.simulate(**back(d["value_si"])).solution.a_max_g
    assert a == pytest.approx(4.0, abs=1e-6)


def test_design_prints_the_sample_count(capsys):
    argv = ["design", "--vary", "k", "--range", "0.03,0.2", "--target", "a_max <= 4 g"]
    assert main(argv) == 0
    out = capsys.readouterr()
    assert "evaluations of 1 sample each" in out.out
    assert out.err == ""  # no progress bar off a terminal


def test_design_progress_bar_on_request(capsys):
    argv = ["design", "--vary", "k", "--range", "0.03,0.2", "--target", "a_max <= 4 g"]
    assert main([*argv, "--progress"]) == 0
    assert "design" in capsys.readouterr().err
