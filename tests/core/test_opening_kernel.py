"""The compiled RK45 of the whole-opening model against SciPy's solve_ivp (same method)."""

import numpy as np
import pytest

from chute.core.opening import solve as opening_solve
from chute.core.opening.model import OpeningParameters, stiffness_from_frequency


def _params(**kw):
    kl = stiffness_from_frequency(6.0, 90.0, 3.0, 0.02, 1.087, 32.5)
    base = dict(m_p=90.0, m_c=3.0, density=1.087, v_ff=53.6, t_ep=1.18, k=0.0786, sigma0=1.86)
    base.update(sigma_f=32.5, line_stiffness=kl, path_angle=0.3)
    base.update(kw)
    return OpeningParameters(**base)


@pytest.mark.parametrize(
    "kw", [{}, {"line_stiffness": None}, {"t_fill": 0.3}, {"k": 0.005, "t_ep": 0.2}]
)
def test_compiled_stages_follow_scipy_rk45(monkeypatch, kw):
    p = _params(**kw)
    new = opening_solve.solve_opening(p)
    monkeypatch.setattr(opening_solve, "_COMPILED", False)
    old = opening_solve.solve_opening(p)
    # the same steps: agreement to round-off, far inside the fit's errors
    assert new.t_full == pytest.approx(old.t_full, rel=1e-9)
    for a, b in zip(new.stages, old.stages, strict=True):
        assert a.t_end == pytest.approx(b.t_end, rel=1e-9, abs=1e-12)
        assert a.peak_g == pytest.approx(b.peak_g, rel=1e-7, nan_ok=True)
        assert a.imu_peak_g == pytest.approx(b.imu_peak_g, rel=1e-7, nan_ok=True)
    np.testing.assert_allclose(new.speed_p, old.speed_p, rtol=1e-8)
    np.testing.assert_allclose(new.imu_g, old.imu_g, rtol=1e-6, atol=1e-9)
    t = np.linspace(0.0, new.t[-1], 97)
    np.testing.assert_allclose(new.state(t), old.state(t), rtol=1e-8, atol=1e-9)
    assert abs(new.n_rhs - old.n_rhs) <= 8


def test_compiled_step_limit_is_a_model_error():
    from chute.errors import ModelError

    with pytest.raises(ModelError, match="step limit reached"):
        opening_solve.solve_opening(_params(), max_evals=50)
