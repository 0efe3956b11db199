"""Validation of the classical opening-load methods (chute.methods.pflanz, knacke, power_law).

References used (each test says which):
- hand-worked values of Pflanz's closed form (worked in the comments from the formulas in the
  chute.methods.pflanz docstring: A, tau*, X1);
- an independent numerical solve of Pflanz's dimensionless equation du/dtau = -tau^j u^2 / A;
- the analytic limits A -> infinity (X1 -> 1) and A -> 0 (X1 ~ A^(j/(j+1)));
- the closed-form speed of the power-law model without gravity, linear growth from zero;
- the IPM (tight solve) for the equivalent constants round trip.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from chute.core.constants import G0
from chute.methods.knacke import canopy_entry, fill_time, knacke_force, nominal_diameter
from chute.methods.pflanz import mass_ratio, opening_load_factor, pflanz_force, tau_peak
from chute.methods.power_law import solve_power_law


def test_x1_hand_worked_j1():
    # j = 1, A = 0.6: tau* = sqrt(j(j+1)A/(j+2)) = sqrt(0.4) = 0.632456 < 1,
    # X1 = tau* (3/4)^2 = 0.5625 x 0.632456 = 0.355756
    assert opening_load_factor(0.6, 1) == pytest.approx(0.355756, abs=2e-6)
    assert tau_peak(0.6, 1) == pytest.approx(0.632456, abs=1e-6)


def test_x1_hand_worked_j2():
    # j = 2, A = 0.5: tau* = (2*3*0.5/4)^(1/3) = 0.75^(1/3) = 0.908560,
    # X1 = tau*^2 (4/6)^2 = 0.825482 x 0.444444 = 0.366881
    assert opening_load_factor(0.5, 2) == pytest.approx(0.366881, abs=2e-6)


def test_x1_hand_worked_peak_at_end_of_fill():
    # j = 1, A = 2: tau* = sqrt(4/3) > 1, so the peak is at t_f: X1 = (1 + 1/(2 x 2))^-2 = 0.64
    assert opening_load_factor(2.0, 1) == pytest.approx(0.64, rel=1e-12)
    assert tau_peak(2.0, 1) == 1.0


@pytest.mark.parametrize("j", [0.5, 1.0, 2.0, 3.0, 6.0])
@pytest.mark.parametrize("a", [0.02, 0.2, 1.0, 5.0])
def test_x1_against_numerical_solve_of_pflanz_equation(a, j):
    # Independent reference: integrate du/dtau = -tau^j u^2 / A, u(0) = 1, on [0, 1] and take the
    # largest force ratio tau^j u^2 on a fine grid.
    sol = solve_ivp(
        lambda tau, u: -(tau**j) * u * u / a,
        (0, 1),
        [1.0],
        rtol=1e-12,
        atol=1e-14,
        dense_output=True,
    )
    tau = np.linspace(0, 1, 200001)
    x = tau**j * sol.sol(tau)[0] ** 2
    assert opening_load_factor(a, j) == pytest.approx(x.max(), rel=1e-7)


@pytest.mark.parametrize("j", [1.0, 2.0])
def test_x1_limits(j):
    # infinite mass: X1 -> 1 (exactly 1 for A = inf; 1 - 2/((j+1)A) to first order)
    assert opening_load_factor(math.inf, j) == 1.0
    a = 1e8
    assert opening_load_factor(a, j) == pytest.approx(1 - 2 / ((j + 1) * a), rel=1e-12)
    # A -> 0: X1 -> 0 as A^(j/(j+1))
    x_small, x_smaller = opening_load_factor(1e-6, j), opening_load_factor(1e-8, j)
    assert x_small < 1e-3
    assert x_smaller / x_small == pytest.approx(100.0 ** (-j / (j + 1)), rel=1e-9)


def test_x1_is_monotonic_in_mass_ratio():
    a = np.logspace(-4, 4, 200)
    for j in (0.5, 1, 2, 4):
        x = np.array([opening_load_factor(ai, j) for ai in a])
        assert np.all(np.diff(x) > 0) and x[-1] < 1


def test_mass_ratio_and_forces_hand_worked():
    # A = 2 m / (rho (CdS)_0 v t_f) = 2 x 100 / (1.2 x 10 x 50 x 1) = 0.333333
    assert mass_ratio(100.0, 1.2, 10.0, 50.0, 1.0) == pytest.approx(1 / 3, rel=1e-12)
    # F = C_x X1 q_s (CdS)_0 = 1.7 x 0.5 x (0.5 x 1.2 x 50^2) x 10 = 12750 N
    assert knacke_force(1.7, 0.5, 1.2, 50.0, 10.0) == pytest.approx(12750.0, rel=1e-12)
    assert pflanz_force(0.5, 1.2, 50.0, 10.0) == pytest.approx(7500.0, rel=1e-12)
    # t_f = n D_0 / v_s; D_0 of 150 ft^2 = sqrt(4 x 13.935456 / pi) = 4.21226 m; n = 8, 39 m/s
    d0 = nominal_diameter(13.935456)
    assert d0 == pytest.approx(4.212265, rel=1e-6)
    assert fill_time(8.0, d0, 39.0) == pytest.approx(8 * 4.212265 / 39.0, rel=1e-6)


def test_ram_air_uses_the_flat_circular_entry():
    e = canopy_entry("ram-air")
    assert e.name == "flat circular" and e.c_x == 1.7 and e.n_fill == 8.0


def test_power_law_without_gravity_matches_closed_form():
    # Sigma = Sigma_f t/t_f from zero, negligible weight: 1/u = 1 + tau^2/(2A) (Pflanz, j = 1),
    # and the peak force ratio is X1.
    m, rho, v_s, s_f, t_f = 100.0, 1.2, 50.0, 10.0, 1.0
    w = 1e-9  # weight -> 0 with the mass held: g = W/m ~ 1e-11 m/s^2
    sol = solve_power_law(w, rho, v_s, 0.0, s_f, t_f, 1.0, mass=m)
    a_ratio = mass_ratio(m, rho, s_f, v_s, t_f)
    tau = sol.t / t_f
    np.testing.assert_allclose(sol.v, v_s / (1 + tau**2 / (2 * a_ratio)), rtol=1e-9)
    x1_ode = m * sol.a_max / (0.5 * rho * v_s**2 * s_f)
    assert x1_ode == pytest.approx(opening_load_factor(a_ratio, 1.0), rel=1e-8)
    assert sol.t_max_s == pytest.approx(tau_peak(a_ratio, 1.0) * t_f, rel=1e-7)


@pytest.mark.parametrize("j", [0.7, 1.0, 2.0, 3.0])
def test_power_law_no_gravity_peak_equals_x1_for_any_j(j):
    m, rho, v_s, s_f, t_f = 80.0, 1.1, 45.0, 30.0, 0.8
    sol = solve_power_law(1e-9, rho, v_s, 0.0, s_f, t_f, j, mass=m)
    a_ratio = mass_ratio(m, rho, s_f, v_s, t_f)
    assert m * sol.a_max / (0.5 * rho * v_s**2 * s_f) == pytest.approx(
        opening_load_factor(a_ratio, j), rel=1e-7
    )


def test_power_law_with_gravity_conserves_momentum():
    # m (v(t_f) - v_s) = W t_f - integral of drag: check the sampled history against it.
    w, rho, v_s = 900.0, 1.1, 39.0
    sol = solve_power_law(w, rho, v_s, 1.8, 35.0, 0.9, 2.0, n_samples=20001)
    m = w / G0
    drag = 0.5 * rho * sol.sigma * sol.v**2
    lhs = m * (sol.v[-1] - v_s)
    rhs = w * sol.t_f_s - np.trapezoid(drag, sol.t)
    assert lhs == pytest.approx(rhs, rel=1e-6)
    assert sol.z[-1] == pytest.approx(np.trapezoid(sol.v, sol.t), rel=1e-8)


def test_equivalent_n_fill_reproduces_ipm_t_max(reference_params):
    # The IPM's equivalent n_fill and j, fed back into the power-law model through Knacke's
    # t_f = n D_0 / v_s, reproduce the IPM's t_max (and its fill time).
    from chute.scenario import resolve_inputs
    from chute.studies.compare import compare

    c = compare(resolve_inputs())
    ipm = c.solution
    eq = c.equivalent
    d0 = c.classical["d0_m"]
    p = c.inputs.params
    t_f = fill_time(eq.n_fill, d0, p.v0)
    assert t_f == pytest.approx(ipm.t_f_s, rel=1e-12)
    pl = solve_power_law(p.weight, p.density, p.v0, p.sigma0, p.sigma_f, t_f, eq.j, p.mass)
    assert pl.t_max_s == pytest.approx(ipm.t_max_s, rel=1e-7)
    # and Knacke's formula with the equivalent C_x gives the IPM's peak force
    x1 = opening_load_factor(mass_ratio(p.total_mass, p.density, p.sigma_f, p.v0, t_f), eq.j)
    f = knacke_force(eq.c_x, x1, p.density, p.v0, p.sigma_f)
    assert f == pytest.approx(p.total_mass * (ipm.a_max + p.g), rel=1e-10)
    # the reference canopy's IPM sits close to Knacke's flat-circular fill constant (n = 8)
    assert 6 < eq.n_fill < 10
