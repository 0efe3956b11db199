"""Validation of chute.studies.dispersion.vmath's vectorizable exp and log against NumPy's.

Reference: numpy.exp and numpy.log (correctly rounded to within 1 ulp on this platform);
chute's versions are promised within 1 ulp (exp) and 2 ulp (log), with the edge values of
IEEE-754 (inf, 0, NaN, subnormals) as the module docstring states.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest

from chute.studies.dispersion.vmath import exp_v, log_v


@numba.njit
def _exp_all(x):
    out = np.empty_like(x)
    for i in range(x.size):
        out[i] = exp_v(x[i])
    return out


@numba.njit
def _log_all(x):
    out = np.empty_like(x)
    for i in range(x.size):
        out[i] = log_v(x[i])
    return out


def _ulps(got, ref):
    return np.abs(got - ref) / np.spacing(np.abs(ref))


def test_exp_within_one_ulp_over_the_normal_range():
    rng = np.random.default_rng(0)
    x = np.concatenate(
        [
            rng.uniform(-708.3, 709.7, 200_000),
            rng.uniform(-1, 1, 200_000),
            rng.uniform(-1e-8, 1e-8, 10_000),
            np.arange(-700, 700) * np.log(2.0),  # on the reduction's boundaries
            [0.0, -0.0, 1.0, -1.0, 709.78, -708.39],
        ]
    )
    assert _ulps(_exp_all(x), np.exp(x)).max() <= 1.0


def test_exp_edges():
    x = np.array([np.nan, np.inf, -np.inf, 710.0, 1e300, -709.0, -1e300])
    got = _exp_all(x)
    assert np.isnan(got[0])
    assert got[1] == np.inf and got[2] == 0.0 and got[3] == np.inf and got[4] == np.inf
    assert got[5] == 0.0 and got[6] == 0.0  # flushed: numpy gives a subnormal below 2.3e-308


def test_log_within_two_ulp_over_the_whole_range():
    rng = np.random.default_rng(1)
    x = np.concatenate(
        [
            np.exp(rng.uniform(-708, 709, 200_000)),
            rng.uniform(0.5, 2.0, 200_000),
            1.0 + rng.uniform(-1e-6, 1e-6, 10_000),
            np.sqrt(2.0) * (1.0 + rng.uniform(-1e-12, 1e-12, 1000)),  # the reduction's seam
            np.ldexp(1.0, np.arange(-1074, 1024)),  # every power of two, subnormals included
            rng.uniform(1e-320, 1e-310, 1000),  # subnormals
        ]
    )
    ref = np.log(x)
    nonzero = ref != 0.0
    assert _ulps(_log_all(x)[nonzero], ref[nonzero]).max() <= 2.0
    assert _log_all(np.array([1.0]))[0] == 0.0


def test_log_edges():
    got = _log_all(np.array([0.0, -0.0, -1.0, np.nan, np.inf, -np.inf]))
    assert got[0] == -np.inf and got[1] == -np.inf
    assert np.isnan(got[2]) and np.isnan(got[3]) and got[4] == np.inf and np.isnan(got[5])


@pytest.mark.parametrize("x", [1e-300, 0.3, 1.0 - 2.0**-53, 1.5, 1e300])
def test_log_inverts_exp(x):
    # exp turns the rounding of ln x (half an ulp of |ln x|) into a relative error of about
    # |ln x| * 2^-53, plus the few ulp of each function
    tol = abs(np.log(x)) * 2.0**-52 + 4 * 2.0**-52
    assert _exp_all(_log_all(np.array([x])))[0] == pytest.approx(x, rel=tol)
