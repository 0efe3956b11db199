"""Validation of the IPM solver against analytic limits and independent integrations."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from chute.core import ipm
from chute.core.constants import G0
from chute.core.inputs import t_ep_from_v0, v0_from_early_pressurization
from chute.core.solve import IPMParameters, solve_ipm
from chute.core.two_stage import early_pressurization_speed


def test_constant_drag_area_matches_closed_form_behind_eq8(reference_params):
    # K = 0, dSigma/dt(0) = 0: Sigma stays Sigma0 and Eq. 1 has the closed-form solution
    # v(t) = v_T (1 + A e)/(1 - A e), e = exp(-2 g t / v_T) (the formula behind Eq. 8).
    p = reference_params
    q = IPMParameters(p.weight, p.density, 53.6448, 0.0, p.sigma0, p.sigma_f)
    sol = solve_ipm(q, t_end=3.0)
    assert sol.status == "t_end_reached"
    assert np.all(sol.sigma == pytest.approx(p.sigma0, rel=1e-14))
    exact = early_pressurization_speed(sol.t, 53.6448, p.sigma0, p.weight, p.density)
    np.testing.assert_allclose(sol.v, exact, rtol=1e-9)
    # with Sigma constant and v falling, the deceleration peaks at t = 0
    assert sol.a_max_location == "start"
    assert sol.a_max == pytest.approx(
        ipm.deceleration(53.6448, p.sigma0, p.weight, p.weight / G0, p.density), rel=1e-14
    )


@pytest.mark.parametrize("v_ff", [53.6448, 20.0])  # above and below v_T = 30.04 m/s
def test_eq8_against_direct_integration(reference_params, v_ff):
    # Eq. 8 is the closed form of m dv/dt = W - rho Sigma0 v^2 / 2 from v_ff over t_ep; compare
    # with an independent Radau integration of that ODE.
    p = reference_params
    m = p.weight / G0
    for t_ep in (0.0, 0.3, 1.18, 4.0):
        num = solve_ivp(
            lambda t, v: [(p.weight - 0.5 * p.density * p.sigma0 * v[0] ** 2) / m],
            (0.0, max(t_ep, 1e-9)),
            [v_ff],
            method="Radau",
            rtol=1e-12,
            atol=1e-12,
        )
        v0 = v0_from_early_pressurization(v_ff, t_ep, p.sigma0, p.weight, p.density)
        assert v0 == pytest.approx(num.y[0, -1], rel=1e-9)


def test_eq8_inverse_round_trip(reference_params):
    p = reference_params
    for t_ep in (0.05, 0.5, 1.18, 3.0):
        v0 = v0_from_early_pressurization(53.6448, t_ep, p.sigma0, p.weight, p.density)
        assert t_ep_from_v0(v0, 53.6448, p.sigma0, p.weight, p.density) == pytest.approx(
            t_ep, rel=1e-10
        )
    with pytest.raises(ValueError):
        t_ep_from_v0(25.0, 53.6448, p.sigma0, p.weight, p.density)  # below v_T: unreachable


def test_convergence_with_tolerance(reference_params):
    # results stable to <= 1e-8 relative as the solver tolerance tightens
    prev = None
    for rtol in (1e-10, 1e-11, 1e-12, 1e-13):
        s = solve_ipm(reference_params, rtol=rtol)
        cur = np.array([s.a_max_g, s.t_max_s, s.t_f_s, s.v_f])
        if prev is not None:
            np.testing.assert_allclose(cur, prev, rtol=1e-8)
        prev = cur


def _independent_reference(p: IPMParameters):
    """A separate implementation: Radau (implicit, a different method family) at rtol 1e-12, the
    end found by brentq on the dense output, the peak by brentq on da/dt between sign changes."""
    m = p.weight / G0

    def f(t, y):
        v, s, ds = y
        return [(p.weight - 0.5 * p.density * s * v * v) / m, ds, p.k * v * v]

    sol = solve_ivp(
        f,
        (0.0, 10.0),
        [p.v0, p.sigma0, 0.0],
        method="Radau",
        rtol=1e-12,
        atol=[1e-12, 1e-12, 1e-12],
        dense_output=True,
    )
    t_f = brentq(lambda t: sol.sol(t)[1] - p.sigma_f, 0.0, 10.0, xtol=1e-15, rtol=1e-15)

    def dadt(t):
        v, s, ds = sol.sol(t)
        return ds * v * v + 2 * s * v * f(t, [v, s, ds])[0]

    grid = np.linspace(0.0, t_f, 2001)
    vals = np.array([dadt(t) for t in grid])
    idx = np.nonzero((vals[:-1] > 0) & (vals[1:] <= 0))[0]
    t_max = brentq(dadt, grid[idx[0]], grid[idx[0] + 1], xtol=1e-15, rtol=1e-15)
    v, s, _ = sol.sol(t_max)
    return (0.5 * p.density * s * v * v - p.weight) / m / G0, t_max, t_f


@pytest.mark.parametrize("scale", [(1.0, 1.0), (0.7, 2.5), (1.3, 0.4)])
def test_against_independent_reference_solve(reference_params, scale):
    # the default-tolerance answer matches an independent tight solve to <= 1e-6 relative
    p = reference_params
    q = IPMParameters(p.weight, p.density, p.v0 * scale[0], p.k * scale[1], p.sigma0, p.sigma_f)
    s = solve_ipm(q)
    a_ref, t_ref, tf_ref = _independent_reference(q)
    assert s.a_max_location == "interior"
    assert s.a_max_g == pytest.approx(a_ref, rel=1e-6)
    assert s.t_max_s == pytest.approx(t_ref, rel=1e-6)
    assert s.t_f_s == pytest.approx(tf_ref, rel=1e-6)


def test_peak_at_start_and_at_end(reference_params):
    p = reference_params
    # very fast v0: a(0) = (Z0 - 1) g dominates (drag falls faster than the area grows)
    fast = IPMParameters(p.weight, p.density, 150.0, 1e-4, p.sigma0, p.sigma_f)
    s = solve_ipm(fast)
    assert s.a_max_location == "start"
    assert s.a_max_g == pytest.approx(s.z0 - 1.0, rel=1e-12)
    # Sigma_f barely above Sigma0 with a rising deceleration: the peak is at t_f
    short = IPMParameters(p.weight, p.density, p.v0, p.k, p.sigma0, 1.05 * p.sigma0)
    s = solve_ipm(short)
    assert s.a_max_location == "end"
    assert s.t_max_s == s.t_f_s
    assert s.a_max == pytest.approx(s.a[-1], rel=1e-12)


def test_sigma_f_never_reached_is_an_error(reference_params):
    from chute.errors import ModelError

    p = reference_params
    with pytest.raises(ModelError, match="never reaches full drag area"):
        solve_ipm(IPMParameters(p.weight, p.density, p.v0, 0.0, p.sigma0, p.sigma_f))


def test_paper_fits_are_in_the_neighbourhood(reference_params):
    # Eqs. 11-12 are the paper's fits over thousands of designs; at the reference design the exact
    # solution should lie near them (the fits' scatter in Fig. 9 is of order 10%).
    s = solve_ipm(reference_params)
    assert s.a_max_g == pytest.approx(0.360 * s.r_p**0.332, rel=0.15)
    g = reference_params.g
    assert s.t_max_s * g / reference_params.v0 == pytest.approx(1.532 * s.r_p**-0.354, rel=0.15)
    assert math.isfinite(s.t_f_estimate)
