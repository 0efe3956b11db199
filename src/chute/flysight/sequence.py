"""The whole-opening model (:mod:`chute.core.opening.solve`) as the model of a FlySight fit.

``chute flysight --model sequence`` fits t_ls, t_ep and K of the two-body sequence model (payload
and canopy on elastic lines, the snatch at line stretch, early pressurization, slider descent by
Eq. 6 on the canopy's airspeed, the surge to glide) instead of the two-stage IPM. The payload's
specific force of that model, ``imu_g``, is what the IMU on the jumper reads, line-stretch spike
included; its speed ``speed_p`` is what the GNSS reads. The path angle at line stretch is the
measured one (velD over the horizontal speed at deployment) and the payload drag area the one
measured in free fall; the other sequence inputs are the model's documented defaults unless
given (docs/sequence.md).
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import cached_property
from types import SimpleNamespace

import numpy as np

from chute.core import ipm


def _of_sol(name: str, doc: str) -> property:
    """A read-only attribute: the array ``name`` of the sampled solve ``sol``."""
    return property(lambda self: getattr(self.sol, name), doc=doc)


class SequenceHistory:
    """A sequence solve seen by the fit: ``speed(t_rel)`` [m/s], ``force_g(t_rel, f_pre)`` [g]
    and the attributes the FlySight report reads (``t``, ``v``, ``a_g``, ``sigma``, ``t_end``,
    ``v_ff``, ``t_ep``, ``v0``, ``slider_descent`` with ``r_p``, ``a_max_g``, ``t_max``, ``t_f``,
    ``v_f``). Times since line stretch [s].

    ``run`` is :func:`chute.core.opening.solve.solve_segments`'s result: the fit's residuals read
    the dense output at the data's times only; the sampled :class:`OpeningSolution` (``sol``,
    with the stage peaks) is built on first use of the report's attributes.
    """

    name = "sequence"

    def __init__(self, run, p) -> None:
        self.run, self.p = run, p
        self.t_end, self.v_ff, self.t_ep = run.bounds[3], p.v_ff, p.t_ep
        self.v0 = float(self._derived(np.array([p.t_ep]))["speed_p"][0])

    def _derived(self, t: np.ndarray) -> dict:
        from chute.core.opening.solution import _derived

        return _derived(self.run.segments, t, self.run.rigid)

    @cached_property
    def sol(self):
        """The sampled :class:`OpeningSolution` of this solve."""
        from chute.core.opening.solution import _build
        from chute.core.opening.solve import DEFAULT_DT_SAMPLE

        r = self.run
        return _build(self.p, r.rigid, r.segments, r.bounds, DEFAULT_DT_SAMPLE, r.n_rhs)

    t = _of_sol("t", "Times of the sampled solve since line stretch [s].")
    v = _of_sol("speed_p", "Payload speed [m/s].")
    a_g = _of_sol("decel_g", "Payload deceleration [g].")
    sigma = _of_sol("sigma", "Drag-area state Sigma [m^2].")

    @cached_property
    def slider_descent(self) -> SimpleNamespace:
        p, sol = self.p, self.sol
        sd = sol.stage_of("slider_descent")
        w = (p.m_p + p.m_c) * p.g
        return SimpleNamespace(
            r_p=ipm.r_p(p.density, p.k, self.v0, w, p.g),
            a_max_g=sd.peak_g,
            t_max_s=sd.t_peak - p.t_ep,
            t_f_s=sol.t_full - p.t_ep,
            v_f=sol.v_f,
        )

    def _at(self, t_rel, key: str, before: float) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t_rel, float))
        out = np.full(t.shape, before)
        m = t >= 0
        if np.any(m):
            out[m] = self._derived(np.minimum(t[m], self.run.bounds[-1]))[key]
        return out

    def speed(self, t_rel) -> np.ndarray:
        """Payload speed at ``t_rel`` since line stretch [m/s] (v_ff before)."""
        return self._at(t_rel, "speed_p", self.v_ff)

    def force_g(self, t_rel, f_pre: float) -> np.ndarray:
        """Payload |f| at ``t_rel`` [g] (``f_pre`` before line stretch)."""
        return self._at(t_rel, "imu_g", f_pre)


def sequence_model(base):
    """``run(v_ff, t_ep, k) -> SequenceHistory`` on the :class:`OpeningParameters` ``base``."""
    from chute.core.opening.solve import solve_segments

    def run(v_ff: float, t_ep: float, k: float) -> SequenceHistory:
        p = replace(base, v_ff=v_ff, t_ep=t_ep, k=k)
        return SequenceHistory(solve_segments(p), p)

    return run


def path_angle(track, t: float) -> float:
    """Path angle below the horizontal at time ``t`` from the GNSS velocity [rad]."""
    vd = float(np.interp(t, track.t, track.vel_d))
    vh = float(np.interp(t, track.t, track.horizontal_speed))
    return math.atan2(max(vd, 0.0), vh)
