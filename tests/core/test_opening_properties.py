"""Properties of the whole-opening solve over random valid inputs (hypothesis).

Every valid input either solves, with the stages partitioning the run and the summary peaks the
largest of the stage peaks, or raises ModelError; no silent nonsense (nan, negative force).
"""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from chute.core.opening.model import STAGES, OpeningParameters, stiffness_from_frequency
from chute.core.opening.solve import solve_opening
from chute.errors import ModelError


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    v_ff=st.floats(20.0, 80.0),
    t_ep=st.floats(0.0, 3.0),
    k=st.floats(0.01, 0.5),
    sigma0=st.floats(0.5, 5.0),
    ratio=st.floats(3.0, 30.0),
    m_c=st.floats(0.5, 15.0),
    freq=st.one_of(st.none(), st.floats(2.0, 20.0)),
    zeta=st.floats(0.0, 0.6),
    angle=st.floats(0.0, 90.0),
    dv_frac=st.floats(0.0, 0.8),
    glide_ratio=st.floats(0.0, 4.0),
)
def test_solves_are_consistent(
    v_ff, t_ep, k, sigma0, ratio, m_c, freq, zeta, angle, dv_frac, glide_ratio
):
    m_p, rho = 85.0, 1.1
    c_a = 0.02
    kl = (
        None if freq is None else stiffness_from_frequency(freq, m_p, m_c, c_a, rho, sigma0 * ratio)
    )
    p = OpeningParameters(
        m_p=m_p, m_c=m_c, density=rho, v_ff=v_ff, t_ep=t_ep, k=k, sigma0=sigma0,
        sigma_f=sigma0 * ratio, path_angle=math.radians(angle), snatch_dv=dv_frac * v_ff,
        line_stiffness=kl, line_damping=zeta, glide_ratio=glide_ratio,
    )  # fmt: skip
    try:
        s = solve_opening(p)
    except ModelError as exc:
        assert str(exc)
        return
    assert [x.name for x in s.stages] == list(STAGES)
    for a, b in zip(s.stages, s.stages[1:], strict=False):
        assert a.t_end == b.t_start and a.t_end >= a.t_start
    live = [x for x in s.stages if x.t_end > x.t_start]
    assert s.a_max_g == max(x.peak_g for x in live)
    assert s.imu_peak_g == max(x.imu_peak_g for x in live)
    for arr in (s.imu_g, s.riser_force, s.speed_p, s.sigma):
        assert np.all(np.isfinite(arr))
    assert np.all(s.riser_force >= 0.0) and np.all(s.imu_g >= 0.0)
    assert np.max(s.imu_g) <= s.imu_peak_g + 1e-9
    assert s.sigma[-1] == np.float64(p.sigma_f) or abs(s.sigma[-1] / p.sigma_f - 1) < 1e-9
