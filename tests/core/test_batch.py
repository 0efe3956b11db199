"""Tests of chute.core.batch.solve_batch (Taylor-series batch kernel).

References: the tight-tolerance single solve ``solve_ipm(rtol=1e-13)`` (DOP853 with root-found
events, an independent integrator), exact values of the model at t = 0 and t = t_f, and the
similarity of the reduced form (solutions depend only on R_p, Z0 and Sigma_f/Sigma0).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from chute.core.batch import (
    STATUS_INVALID,
    STATUS_NOT_REACHED,
    STATUS_OK,
    solve_batch,
)
from chute.core.solve import IPMParameters, solve_ipm
from chute.errors import InputError, ModelError
from chute.studies.sweep import designs, make_spec

LOCATIONS = ("start", "interior", "end")
# the paper's Sabre 150 reference deployment in SI (lead's brief): W, rho, v0, Sigma0, Sigma_f, K
REF = dict(weight=911.885, density=1.08745, v0=39.064, sigma0=1.85806, sigma_f=34.8387, k=0.0786)


def _reference(w, rho, v0, s0, sf, k, mass=None):
    p = IPMParameters(weight=w, density=rho, v0=v0, k=k, sigma0=s0, sigma_f=sf, mass=mass)
    return solve_ipm(p, rtol=1e-13, n_samples=2)


def _rel(x, ref, scale=1.0):
    return abs(x - ref) / (abs(ref) if ref != 0.0 else scale)


def _check_against_reference(res, i, ref):
    # tolerances of issue 3: a_max <= 1e-7 relative, t_max <= 1e-6 (against rtol=1e-13 solves)
    assert res.status.flat[i] == STATUS_OK
    assert _rel(res.a_max_g.flat[i], ref.a_max_g) <= 1e-7
    assert _rel(res.t_max_s.flat[i], ref.t_max_s, ref.t_f_s) <= 1e-6
    assert _rel(res.t_f_s.flat[i], ref.t_f_s) <= 1e-6
    assert _rel(res.v_f_m_s.flat[i], ref.v_f) <= 1e-6
    assert LOCATIONS[res.a_max_location_code.flat[i]] == ref.a_max_location
    assert res.a_max_location.flat[i] == ref.a_max_location
    assert res.r_p.flat[i] == pytest.approx(ref.r_p, rel=1e-12)
    assert res.z0.flat[i] == pytest.approx(ref.z0, rel=1e-12)


@pytest.mark.slow
def test_random_designs_match_single_solve():
    # random designs over the default sweep ranges, seeded; reference: solve_ipm(rtol=1e-13)
    n = 80
    d = designs(make_spec(n=n, seed=11), 0, n)
    cols = [d[c] for c in ("weight", "density", "v0", "sigma0", "sigma_f", "k")]
    res = solve_batch(*cols)
    for i in range(n):
        _check_against_reference(res, i, _reference(*(c[i] for c in cols)))


def test_wide_parameter_space_matches_single_solve():
    # designs far outside the sweep ranges (R_p ~ 1 to 1e6, Z0 ~ 0.02 to 40, area ratios 1.01
    # to 1000), against solve_ipm(rtol=1e-13)
    rng = np.random.default_rng(5)
    n = 40
    w = rng.uniform(300, 3000, n)
    rho = rng.uniform(0.4, 1.3, n)
    v0 = rng.uniform(10, 90, n)
    s0 = np.exp(rng.uniform(np.log(0.1), np.log(10), n))
    sf = s0 * np.exp(rng.uniform(np.log(1.01), np.log(1000), n))
    k = np.exp(rng.uniform(np.log(1e-3), np.log(2.0), n))
    res = solve_batch(w, rho, v0, s0, sf, k)
    for i in range(n):
        ref = _reference(w[i], rho[i], v0[i], s0[i], sf[i], k[i])
        _check_against_reference(res, i, ref)


def test_explicit_mass():
    # g = W/m different from G0 (e.g. a mass-weight mismatch); reference: solve_ipm with mass
    masses = np.array([80.0, 93.0, 110.0])
    res = solve_batch(**REF, mass=masses)
    for i, m in enumerate(masses):
        p = dict(REF)
        ref = _reference(p["weight"], p["density"], p["v0"], p["sigma0"], p["sigma_f"], p["k"], m)
        _check_against_reference(res, i, ref)


def test_peak_at_start():
    # a large Z0 and a slow spreading: the deceleration only falls, so a_max = a(0), which is
    # exactly (rho Sigma0 v0^2 / 2 - W) / W in g (Eq. 1 at t = 0), at t_max = 0
    w, rho, v0, s0, sf, k = 900.0, 1.2, 60.0, 4.0, 40.0, 0.002
    res = solve_batch(w, rho, v0, s0, sf, k)
    ref = _reference(w, rho, v0, s0, sf, k)
    assert ref.a_max_location == "start"
    _check_against_reference(res, 0, ref)
    assert res.a_max_g == pytest.approx(rho * s0 * v0**2 / (2 * w) - 1.0, rel=1e-14)
    assert res.t_max_s == 0.0


def test_peak_at_end():
    # v0 below the terminal speed under Sigma0 (Z0 < 1) and a tiny area ratio: the
    # deceleration rises all the way, so a_max = a(t_f) = (rho Sigma_f v_f^2 / 2 - W) / W
    w, rho, v0, s0, sf, k = 900.0, 1.2, 30.0, 1.5, 1.6, 0.05
    res = solve_batch(w, rho, v0, s0, sf, k)
    ref = _reference(w, rho, v0, s0, sf, k)
    assert ref.a_max_location == "end"
    _check_against_reference(res, 0, ref)
    assert res.t_max_s == res.t_f_s
    a_end = rho * sf * float(res.v_f_m_s) ** 2 / (2 * w) - 1.0
    assert res.a_max_g == pytest.approx(a_end, rel=1e-13)


@pytest.mark.parametrize(
    "change",
    [
        dict(sigma_f=REF["sigma0"] * (1 + 1e-6)),  # end event far inside the first step
        dict(sigma_f=REF["sigma0"] * (1 + 1e-9)),  # ... and a root ~1e-5 of the step
        dict(sigma_f=REF["sigma0"] * 5000),  # very long opening
        dict(k=1e-6),  # R_p ~ 0.02: slow spreading, peak at start
        dict(k=1e3),  # R_p ~ 2e7: violent spreading, peak at the end
    ],
)
def test_extreme_designs_match_single_solve(change):
    # far outside the sweep ranges; reference: solve_ipm(rtol=1e-13)
    p = dict(REF, **change)
    res = solve_batch(**p)
    ref = _reference(p["weight"], p["density"], p["v0"], p["sigma0"], p["sigma_f"], p["k"])
    _check_against_reference(res, 0, ref)


def test_similarity_of_reduced_form():
    # designs with the same R_p, Z0 and Sigma_f/Sigma0 share A_max and tau = t g / v0
    # (reduced form in chute.core.ipm); here two designs differing by a factor c on v0:
    # W ~ c^2 keeps Z0 (with Sigma0 fixed) and K ~ c^-4 keeps R_p = rho K v0^6 / (2 W g^2)
    c = 1.37
    base = dict(REF)
    other = dict(base, v0=base["v0"] * c, weight=base["weight"] * c**2, k=base["k"] / c**4)
    r1 = solve_batch(**base)
    r2 = solve_batch(**other)
    assert r2.r_p == pytest.approx(float(r1.r_p), rel=1e-13)
    assert r2.z0 == pytest.approx(float(r1.z0), rel=1e-13)
    assert r2.a_max_g == pytest.approx(float(r1.a_max_g), rel=1e-9)
    assert r2.t_max_s == pytest.approx(float(r1.t_max_s) * c, rel=1e-9)
    assert r2.t_f_s == pytest.approx(float(r1.t_f_s) * c, rel=1e-9)


def test_invalid_lanes_flagged_and_isolated():
    good = designs(make_spec(n=6, seed=3), 0, 6)
    names = ("weight", "density", "v0", "sigma0", "sigma_f", "k")
    cols = {c: list(good[c]) for c in names}
    bad = [
        dict(weight=math.nan),
        dict(density=-1.0),
        dict(v0=0.0),
        dict(sigma0=math.inf),
        dict(sigma_f=cols["sigma0"][0]),  # sigma_f <= sigma0
        dict(k=-0.1),
    ]
    for b in bad:
        row = {c: cols[c][0] for c in names}
        row.update(b)
        for c in names:
            cols[c].append(row[c])
    # interleave bad and good designs
    order = np.random.default_rng(0).permutation(12)
    arrays = [np.asarray(cols[c])[order] for c in names]
    res = solve_batch(*arrays)
    alone = solve_batch(*(np.asarray(good[c]) for c in names))
    is_bad = order >= 6
    assert np.all(res.status[is_bad] == STATUS_INVALID)
    assert np.all(res.status[~is_bad] == STATUS_OK)
    for field in ("a_max_g", "t_max_s", "t_f_s", "v_f_m_s", "r_p", "z0"):
        assert np.all(np.isnan(getattr(res, field)[is_bad]))
        # good lanes are bit-for-bit what they are without the bad ones
        np.testing.assert_array_equal(
            getattr(res, field)[~is_bad], getattr(alone, field)[order[~is_bad]]
        )
    assert np.all(res.a_max_location_code[is_bad] == -1)
    assert np.all(res.a_max_location[is_bad] == "none")


def test_k_zero_never_reaches_sigma_f():
    # with K = 0 and dSigma/dt(0) = 0 the drag area stays Sigma0 < Sigma_f (Eq. 6): flagged,
    # as solve_ipm raises; neighbours are unaffected
    k = np.array([REF["k"], 0.0, REF["k"]])
    res = solve_batch(REF["weight"], REF["density"], REF["v0"], REF["sigma0"], REF["sigma_f"], k)
    assert list(res.status) == [STATUS_OK, STATUS_NOT_REACHED, STATUS_OK]
    assert np.isnan(res.a_max_g[1]) and np.isnan(res.t_f_s[1])
    assert res.r_p[1] == 0.0 and res.z0[1] == res.z0[0]
    assert res.a_max_g[0] == res.a_max_g[2]
    with pytest.raises(ModelError):
        solve_ipm(IPMParameters(**dict(REF, k=0.0)))


def test_broadcasting():
    w = np.array([[700.0], [900.0], [1200.0]])
    k = np.array([0.03, 0.06, 0.1, 0.3])
    res = solve_batch(w, REF["density"], REF["v0"], REF["sigma0"], REF["sigma_f"], k)
    assert res.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            one = solve_batch(
                w[i, 0], REF["density"], REF["v0"], REF["sigma0"], REF["sigma_f"], k[j]
            )
            assert one.shape == ()
            assert res.a_max_g[i, j] == one.a_max_g
            assert res.t_f_s[i, j] == one.t_f_s
    with pytest.raises(InputError):
        solve_batch(np.ones(3), 1.0, np.ones(4), 1.0, 20.0, 0.1)


def test_serial_equals_parallel_and_empty():
    d = designs(make_spec(n=5000, seed=8), 0, 5000)
    cols = [d[c] for c in ("weight", "density", "v0", "sigma0", "sigma_f", "k")]
    a = solve_batch(*cols)
    b = solve_batch(*cols, parallel=False)
    for field in ("a_max_g", "t_max_s", "t_f_s", "v_f_m_s", "status", "a_max_location_code"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    empty = solve_batch(np.empty(0), 1.0, 40.0, 1.0, 20.0, 0.1)
    assert empty.shape == (0,) and empty.a_max_g.size == 0


def test_cache_dir_falls_back_to_user_cache(tmp_path, monkeypatch):
    # a read-only package folder: the numba cache goes to $XDG_CACHE_HOME/chute/numba
    import numba.core.config

    import chute.core.batch as cb

    monkeypatch.setattr(numba.core.config, "CACHE_DIR", "")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setenv("NUMBA_CACHE_DIR", "")
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    monkeypatch.setattr(cb.os, "access", lambda *a, **k: False)
    folder = cb.ensure_cache_dir()
    assert folder == str(tmp_path / "chute" / "numba")
    assert (tmp_path / "chute" / "numba").is_dir()
    assert numba.core.config.CACHE_DIR == folder


def test_generated_kernel_matches_its_template(tmp_path):
    # batch_kernel.py is generated by scripts/gen_batch_kernel.py from batch_kernel.py.in: an
    # edit of either side alone would make the shipped kernel differ from its source
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    spec = importlib.util.spec_from_file_location("gen", root / "scripts" / "gen_batch_kernel.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    target = tmp_path / "batch_kernel.py"
    gen.main(target)
    shipped = (root / "src" / "chute" / "core" / "kernels" / "batch_kernel.py").read_text()
    assert target.read_text() == shipped, "regenerate: python scripts/gen_batch_kernel.py"
    first = shipped.splitlines()[0]
    assert (
        first.startswith("# GENERATED by scripts/gen_batch_kernel.py from ")
        and "DO NOT EDIT" in first
    )


def test_distance_is_optional_and_leaves_the_other_outputs_bit_identical():
    d = designs(make_spec(n=3000, seed=21), 0, 3000)
    cols = [d[c] for c in ("weight", "density", "v0", "sigma0", "sigma_f", "k")]
    cols[5] = np.where(np.arange(3000) % 97 == 0, 0.0, cols[5])  # some K = 0: not reached
    cols[1] = np.where(np.arange(3000) % 89 == 0, -1.0, cols[1])  # some invalid
    plain = solve_batch(*cols)
    with_d = solve_batch(*cols, distance=True)
    serial = solve_batch(*cols, distance=True, parallel=False)
    assert plain.distance_m is None
    for field in (
        "a_max_g",
        "t_max_s",
        "t_f_s",
        "v_f_m_s",
        "r_p",
        "z0",
        "status",
        "a_max_location_code",
    ):
        np.testing.assert_array_equal(getattr(plain, field), getattr(with_d, field))
        np.testing.assert_array_equal(getattr(serial, field), getattr(with_d, field))
    np.testing.assert_array_equal(serial.distance_m, with_d.distance_m)
    ok = with_d.status == STATUS_OK
    assert np.isnan(with_d.distance_m[~ok]).all() and (~ok).sum() > 40
    # the speed stays between min(v0, v_T(Sigma_f)) and max(v0, v_T(Sigma0)) (the drag area only
    # grows, so the terminal speed only falls): the fall lies between those speeds times t_f
    w, rho, v0, s0, sf = (np.broadcast_to(c, ok.shape)[ok] for c in cols[:5])
    v_t0, v_tf = np.sqrt(2 * w / (rho * s0)), np.sqrt(2 * w / (rho * sf))
    t_f, z = with_d.t_f_s[ok], with_d.distance_m[ok]
    assert np.all(z >= np.minimum(v0, v_tf) * t_f * (1 - 1e-12))
    assert np.all(z <= np.maximum(v0, v_t0) * t_f * (1 + 1e-12))


def test_distance_similarity_of_reduced_form():
    # the same reduced design (R_p, Z0, Sigma_f/Sigma0) at v0 x c: Z(tau_f) is the same, so the
    # distance v0^2/g Z scales as c^2 (g = G0 for both)
    c = 1.37
    other = dict(REF, v0=REF["v0"] * c, weight=REF["weight"] * c**2, k=REF["k"] / c**4)
    r1 = solve_batch(**REF, distance=True)
    r2 = solve_batch(**other, distance=True)
    assert r2.distance_m == pytest.approx(float(r1.distance_m) * c**2, rel=1e-9)


def test_complex_input_is_refused_not_cast():
    """numpy would keep the real part of a complex array with only a ComplexWarning."""
    with pytest.raises(InputError) as e:
        solve_batch(
            weight=np.array([900 + 1j]), density=1.1, v0=40.0, k=0.08, sigma0=1.9, sigma_f=30.0
        )
    assert e.value.field == "weight" and "complex" in e.value.message


def test_batch_result_names_the_peak_location_and_has_its_json_and_frame():
    # the designs of test_peak_at_start, the reference deployment and test_peak_at_end (peaks at
    # the start, inside and at the end of slider descent), and one invalid design (no result)
    designs_ = [
        (900.0, 1.2, 60.0, 4.0, 40.0, 0.002),
        tuple(REF.values()),
        (900.0, 1.2, 30.0, 1.5, 1.6, 0.05),
        (900.0, -1.0, 30.0, 1.5, 1.6, 0.05),
    ]
    res = solve_batch(*(np.array(c) for c in zip(*designs_, strict=True)))
    expected = [_reference(*d) for d in designs_[:3]]
    names = ["start", "interior", "end", "none"]
    assert [e.a_max_location for e in expected] == names[:3]
    assert "a_max_location" not in res.__dict__  # not computed by the solver, only when read
    assert res.a_max_location.tolist() == names
    assert res.a_max_location_code.tolist() == [0, 1, 2, -1]
    d = res.to_dict()
    assert isinstance(d, dict) and d["a_max_location"] == names
    assert d["v_f_m_s"][:3] == pytest.approx([e.v_f for e in expected], rel=1e-6)
    assert math.isnan(d["v_f_m_s"][3])
    assert d["status_name"] == ["ok", "ok", "ok", "invalid_input"]
    frame = res.to_frame()
    assert len(frame) == 4 and frame["a_max_location"].tolist() == names
    assert frame["t_max_s"].iloc[:3].tolist() == pytest.approx(
        [e.t_max_s for e in expected], rel=1e-6, abs=1e-12
    )


def test_batch_result_v_f_is_a_deprecated_alias():
    res = solve_batch(911.885, 1.08745, 39.064, 1.85806, 34.8387, 0.0786)
    with pytest.warns(DeprecationWarning, match="v_f_m_s"):
        assert res.v_f == res.v_f_m_s
