"""Dimensionless form (Eqs. 9-10): the dimensional and dimensionless solvers agree, and designs with
the same (R_p, Z0, Sigma_f/Sigma0) share one dimensionless solution."""

import numpy as np
import pytest

from chute.core.constants import G0
from chute.core.dimensionless import solve_dimensionless
from chute.core.solve import IPMParameters, solve_ipm


def _dimensionless_answers(s):
    p = s.params
    g = p.g
    return np.array([s.a_max * 1.0 / g, s.t_max_s * g / p.v0, s.t_f_s * g / p.v0, s.v_f / p.v0])


def test_dimensional_and_dimensionless_agree(reference_params):
    s = solve_ipm(reference_params)
    d = solve_dimensionless(s.r_p, s.z0, reference_params.sigma_f / reference_params.sigma0)
    np.testing.assert_allclose(
        _dimensionless_answers(s), [d.a_max, d.tau_max, d.tau_f, d.v_f], rtol=1e-8
    )
    # the whole curves agree too: V(tau) against v(t)/v0 on the same instants
    g, v0 = reference_params.g, reference_params.v0
    np.testing.assert_allclose(np.interp(d.tau, s.t * g / v0, s.v / v0), d.V, rtol=1e-5)


@pytest.mark.parametrize("w2, rho2, v02", [(500.0, 0.8, 25.0), (1400.0, 1.225, 60.0)])
def test_similar_designs_share_the_dimensionless_solution(reference_params, w2, rho2, v02):
    p = reference_params
    s1 = solve_ipm(p)
    # build a second design with the same R_p, Z0 and area ratio from other W, rho, v0
    sigma0_2 = s1.z0 * 2 * w2 / (rho2 * v02**2)
    k2 = s1.r_p * 2 * w2 * G0**2 / (rho2 * v02**6)
    q = IPMParameters(w2, rho2, v02, k2, sigma0_2, sigma0_2 * p.sigma_f / p.sigma0)
    s2 = solve_ipm(q)
    assert s2.r_p == pytest.approx(s1.r_p, rel=1e-12) and s2.z0 == pytest.approx(s1.z0, rel=1e-12)
    np.testing.assert_allclose(_dimensionless_answers(s2), _dimensionless_answers(s1), rtol=1e-8)


def test_paper_eq9_holds_along_the_solution(reference_params):
    # Eq. 9 (with V-triple-dot as the first term, as the derivation from Eqs. 1 and 6 gives) in the
    # paper's sign convention, where v and v0 are negative so its tau = t g / v0 runs negative:
    # tau_paper = -tau and odd derivatives change sign.
    s = solve_ipm(reference_params)
    d = solve_dimensionless(s.r_p, s.z0, reference_params.sigma_f / reference_params.sigma0)
    v, x, xp = d.V, d.X, d.dX
    # derivatives of V from the reduced ODE: V' = 1 - X V^2, X'' = R_p V^2
    v1 = 1 - x * v**2
    v2 = -xp * v**2 - 2 * x * v * v1
    v3 = -s.r_p * v**2 * v**2 - 4 * xp * v * v1 - 2 * x * v1**2 - 2 * x * v * v2
    w1, w2, w3 = -v1, v2, -v3  # derivatives with respect to the paper's tau = -tau
    lhs = s.r_p * v**6
    rhs = v**2 * w3 + 6 * w1**3 - 6 * v * w1 * w2 + 6 * w1**2 - 2 * v * w2
    np.testing.assert_allclose(rhs, lhs, rtol=1e-6, atol=1e-9 * lhs.max())
