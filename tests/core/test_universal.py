"""The universal-map lookup against direct tight-tolerance solves of the reduced IPM."""

from __future__ import annotations

import json

import numpy as np
import pytest

from chute.core import universal as U
from chute.core.dimensionless import solve_dimensionless
from chute.core.solve import IPMParameters, solve_ipm
from chute.core.universal import universal_lookup
from chute.errors import InputError

TOL = 1e-6  # the brief: <= 1e-6 relative error


def _random_points(rng, n):
    r_p = 10.0 ** rng.uniform(U.U_MIN, U.U_MAX, n)
    z0 = np.exp(rng.uniform(U.LZ_MIN, U.LZ_MAX, n))
    sr = 1.0 + np.exp(rng.uniform(U.LV_MIN, U.LV_MAX, n))
    return r_p, z0, sr


def _direct(r_p, z0, sr):
    # reference: solve_dimensionless at rtol 1e-13 (event-located peak on DOP853 dense output)
    out = [
        solve_dimensionless(a, b, c, rtol=1e-13, n_samples=2)
        for a, b, c in zip(r_p, z0, sr, strict=True)
    ]
    return (
        np.array([s.a_max for s in out]),
        np.array([s.tau_max for s in out]),
        np.array([s.tau_f for s in out]),
        np.array([s.a_max_location for s in out]),
    )


def _check(r_p, z0, sr):
    res = universal_lookup(r_p, z0, sr)
    a, tm, tf, loc = _direct(r_p, z0, sr)
    # a_max/g is compared as 1 + a_max/g (peak drag / weight): a_max/g itself crosses 0
    err_a = np.abs((1.0 + res.a_max_g) / (1.0 + a) - 1.0)
    err_tf = np.abs(res.tau_f / tf - 1.0)
    same = res.a_max_location == loc
    err_tm = np.abs(res.tau_max[same & (tm > 0)] / tm[same & (tm > 0)] - 1.0)
    return res, loc, same, err_a, err_tm, err_tf


@pytest.mark.slow
def test_lookup_matches_direct_solves_at_random_points():
    rng = np.random.default_rng(20240611)
    res, loc, same, err_a, err_tm, err_tf = _check(*_random_points(rng, 300))
    assert err_a.max() <= TOL
    assert err_tf.max() <= TOL
    assert err_tm.max() <= TOL
    # a location may differ only exactly at a kink, where a_max agrees anyway (checked above)
    assert same.mean() >= 0.99
    assert set(loc) == {"start", "interior", "end"}


def test_lookup_each_branch():
    # one point per branch, chosen from the physics: large Z0 -> start; Sabre-like -> interior;
    # short stage (sigma_ratio 1.6) at small Z0 -> end
    r_p = np.array([1e3, 1732.0, 1e5, 30.0, 1e6])
    z0 = np.array([15.0, 1.69, 0.05, 0.5, 19.0])
    sr = np.array([18.75, 18.75, 1.6, 200.0, 10.0])
    res, loc, same, err_a, err_tm, err_tf = _check(r_p, z0, sr)
    assert list(loc) == ["start", "interior", "end", "interior", "interior"]
    assert same.all()
    assert err_a.max() <= TOL and err_tm.max() <= TOL and err_tf.max() <= TOL


def test_lookup_reproduces_the_reference_deployment():
    # reference: the brief's Sabre 150 reference solve, a_max 4.65 g at t_max 0.456 s, t_f 0.879 s
    p = IPMParameters(911.885, 1.08745, 39.064, 0.0786, 1.85806, 34.8387)
    s = solve_ipm(p, rtol=1e-13)
    res = universal_lookup(p.r_p, p.z0, p.sigma_f / p.sigma0)
    assert float(res.a_max_g) * p.g / 9.80665 == pytest.approx(s.a_max_g, rel=TOL)
    assert float(res.tau_max) * p.v0 / p.g == pytest.approx(s.t_max_s, rel=TOL)
    assert float(res.tau_f) * p.v0 / p.g == pytest.approx(s.t_f_s, rel=TOL)
    assert s.a_max_g == pytest.approx(4.65, abs=0.005)


def test_lookup_is_vectorised_and_refuses_outside_points():
    r_p = np.full((2, 3), 1e3)
    res = universal_lookup(r_p, 1.0, np.array([2.0, 10.0, 100.0]))
    assert res.a_max_g.shape == (2, 3) and res.a_max_location.shape == (2, 3)
    assert np.all(res.inside)
    with pytest.raises(InputError, match="z0"):
        universal_lookup([1e3, 1e3], [1.0, 50.0], 10.0)
    with pytest.raises(InputError, match="sigma_ratio"):
        universal_lookup(1e3, 1.0, 1.2)
    flagged = universal_lookup([1e3, 5.0], 1.0, 10.0, outside="nan")
    assert np.isnan(flagged.a_max_g[1]) and flagged.a_max_location[1] == "outside"
    assert not flagged.inside[1] and flagged.inside[0]


def test_table_is_small_and_zc_fit_is_smooth():
    t = U.load_table()
    assert float(t["zc_fit_max_error_ln"]) < 1e-3
    # the tables hold finite numbers only
    assert np.isfinite(t["interior"]).all() and np.isfinite(t["end"]).all()


def test_cli_universal(capsys):
    from chute.cli.main import main

    code = main(
        [
            "universal",
            "--r-p",
            "1732,1e4",
            "--z0",
            "1.69",
            "--sigma-ratio",
            "18.75",
            "--check",
            "--json",
        ]
    )
    rows = json.loads(capsys.readouterr().out)
    assert code == 0 and len(rows) == 2
    for r in rows:
        assert r["a_max_g"] == pytest.approx(r["direct"]["a_max_g"], rel=TOL)
    code = main(["universal", "--r-p", "5", "--z0", "1", "--sigma-ratio", "10"])
    assert code == 2 and "--r-p" in capsys.readouterr().err
