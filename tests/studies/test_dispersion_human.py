"""The ``human`` block of the dispersion JSON (issue 11 metrics over a subsample of issue 10's
samples).

References: ``chute.simulation.simulate`` on a sample's inputs written as quantities with units (the
path of ``chute simulate --json``'s ``human``), and NumPy's percentile of the per-sample
metrics computed one by one.
"""

import dataclasses
import json

import numpy as np
import pytest

from chute.cli.main import main
from chute.simulation import simulate
from chute.studies.dispersion import run as dp
from chute.studies.dispersion.human import HUMAN_KEYS, human_values
from chute.studies.dispersion.inputs import spec_from_scenario

SCENARIO = {
    "weight": "normal(205 lbf, 15 lbf)",
    "v_ff": "uniform(150 ft/s, 190 ft/s)",
    "k": "lognormal(0.0786, 0.3)",
    "altitude": "uniform(0 ft, 12000 ft)",
}


def test_human_keys_subsample_size_and_order():
    spec = spec_from_scenario(SCENARIO, n=60, seed=4)
    h = dp.run_dispersion(spec, sensitivity_n=0, human_n=12).to_dict()["human"]
    assert set(HUMAN_KEYS) <= set(h)
    assert h["n"] == 12 and h["failed"] == 0 and "first 12 samples" in h["subsample"]
    for k in HUMAN_KEYS:
        v = h[k]
        assert list(v) == ["50", "90", "99"]
        assert v["50"] <= v["90"] <= v["99"], k
    assert h["peak_g"]["50"] > 1.0 and h["dri"]["50"] > 1.0
    # fewer samples than human_n: all of them
    small = dp.run_dispersion(dataclasses.replace(spec, n=5), sensitivity_n=0, human_n=12)
    assert small.human["n"] == 5
    assert dp.run_dispersion(spec, sensitivity_n=0, human_n=0).to_dict()["human"] is None


def test_human_is_reproducible_whatever_the_chunking_and_changes_with_the_seed():
    spec = spec_from_scenario(SCENARIO, n=3000, seed=9)
    a = dp.run_dispersion(spec, chunk_size=3000, sensitivity_n=0, human_n=10).human
    b = dp.run_dispersion(spec, chunk_size=700, sensitivity_n=0, human_n=10).human
    assert a == b
    other = dp.run_dispersion(dataclasses.replace(spec, seed=10), sensitivity_n=0, human_n=10)
    assert other.human["peak_g"] != a["peak_g"]


def test_human_sample_equals_chute_simulate_and_percentiles_equal_numpy():
    # sample i's metrics are those chute simulate gives for the same inputs with units
    n = 6
    spec = spec_from_scenario(SCENARIO, n=n, seed=2)
    values, failed = human_values(spec, n)
    assert failed == 0
    x = dp.scenario_arrays(spec, dp.uniforms(spec, 0, n))
    for i in (0, 3):

        def q(name, unit="", i=i):
            a = x[name]
            return f"{float(a if np.ndim(a) == 0 else a[i])!r} {unit}".strip()

        sim = simulate(
            weight=q("weight", "N"),
            density=q("density", "kg/m^3"),
            v_ff=q("v_ff", "m/s"),
            t_ep=q("t_ep", "s"),
            k=q("k"),
            sigma0=q("sigma0", "m^2"),
            sigma_f=q("sigma_f", "m^2"),
        )
        ref = sim.to_dict()["human"]
        for k in HUMAN_KEYS:
            assert values[k][i] == pytest.approx(ref[k], rel=1e-9, abs=1e-12), (i, k)
    h = dp.run_dispersion(spec, sensitivity_n=0, human_n=n).human
    for k in HUMAN_KEYS:
        for q in (50, 90, 99):
            assert h[k][f"{q:g}"] == pytest.approx(np.percentile(values[k], q), rel=1e-12)


def test_given_v0_human_from_the_start_of_slider_descent():
    spec = spec_from_scenario({"v0": "uniform(35 m/s, 45 m/s)"}, n=4, seed=0)
    h = dp.run_dispersion(spec, sensitivity_n=0, human_n=4).human
    assert h["n"] == 4 and h["opening_time_s"]["50"] > 0.0


def test_cli_human_n(capsys):
    args = ["dispersion", "--k", "lognormal(0.0786, 0.3)", "--n", "50", "--json"]
    assert main([*args, "--human-n", "3", "--sensitivity-n", "0"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["human"]["n"] == 3
    assert main([*args, "--human-n", "-1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--human-n" in err[0]
