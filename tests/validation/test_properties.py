"""Property tests (hypothesis) of the IPM over a wide range of designs.

Physical expectations from Eqs. 1 and 6: a_max grows with v0 and with K, t_max shrinks with K,
the deceleration never falls below -1 g (drag is never negative), Sigma grows monotonically
(d^2 Sigma/dt^2 = K v^2 >= 0 from dSigma/dt(0) = 0).
"""

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from chute.core.solve import IPMParameters, solve_ipm

designs = st.fixed_dictionaries(  # ranges of manned sport canopies, SI
    {
        "weight": st.floats(500.0, 1400.0),
        "density": st.floats(0.7, 1.25),
        "v0": st.floats(15.0, 70.0),
        "k": st.floats(0.01, 0.5),
        "sigma0": st.floats(0.5, 4.0),
        "ratio": st.floats(5.0, 40.0),
    }
)
SETTINGS = settings(max_examples=40, deadline=None, derandomize=True)


def _solve(d, **change):
    d = {**d, **change}
    return solve_ipm(
        IPMParameters(
            d["weight"], d["density"], d["v0"], d["k"], d["sigma0"], d["sigma0"] * d["ratio"]
        ),
        rtol=1e-10,
    )


@SETTINGS
@given(designs, st.floats(1.05, 1.5))
def test_a_max_rises_with_v0(d, factor):
    assert _solve(d, v0=d["v0"] * factor).a_max_g > _solve(d).a_max_g


@SETTINGS
@given(designs, st.floats(1.05, 2.0))
def test_a_max_rises_and_t_max_falls_with_k(d, factor):
    lo, hi = _solve(d), _solve(d, k=d["k"] * factor)
    # The claim is about the slider-descent peak. Where the peak sits at t_f instead (payload still
    # accelerating, Z0 < 1, Sigma_f reached before the drag overtakes the weight) a larger K ends the
    # stage sooner at a lower speed, so a_max may fall: those designs are outside the claim.
    assume(lo.a_max_location == "interior" and hi.a_max_location == "interior")
    assert hi.a_max_g > lo.a_max_g
    assert hi.t_max_s < lo.t_max_s


@SETTINGS
@given(designs)
def test_deceleration_bounded_below_and_sigma_monotone(d):
    s = _solve(d)
    assert np.all(s.a_g >= -1.0 - 1e-12)
    assert np.all(np.diff(s.sigma) > 0)
    assert np.all(np.diff(s.v) < 0) or s.z0 < 1  # decelerating whenever drag exceeds weight
