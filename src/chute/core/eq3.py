"""What Eq. 3's approximation does to a_max: the IPM with Sigma(t) kept in the slider equation.

The paper's slider equation (Eq. 2) has line forces "directly correlated to total drag", i.e.
proportional to Sigma(t) v(t)^2. The slow-opening, quick-deceleration approximation (Eq. 3)
lets Eq. 4 replace that Sigma(t) by a constant of order (Sigma0 + Sigma_f)/2, which gives Eq. 6,
``d2Sigma/dt2 = K v^2``. When Eq. 3's ratio is not small, Sigma(t) changes by as much as v^2 does
during slider descent and the replacement is no longer a small correction.

:func:`eq3_sensitivity` measures it: the same opening solved with the slider's driving force
kept proportional to Sigma(t) v^2 (the case where the drag-proportional line forces dominate
the slider's own drag and push it down; K unchanged at Sigma = (Sigma0 + Sigma_f)/2), i.e.
``d2Sigma/dt2 = K v^2 Sigma(t) / Sigma_mean``, against Eq. 6, both by the same integrator. The
slider then starts slower (Sigma0 < Sigma_mean) and ends faster: the peak comes later, at a lower
speed. Where the slider's own drag is comparable, the truth lies between the two (nearer Eq. 6);
the paper does not give the split, and if the net line force resisted the slider instead, the
error would have the other sign (not measured: the model then has no bound).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chute.core.constants import G0


@dataclass(frozen=True)
class Eq3Sensitivity:
    """a_max of Eq. 6 and of the variant that keeps Sigma(t) in the slider equation.

    Attributes
    ----------
    a_max_eq6_g : float  a_max with Eq. 6 (the IPM as printed) [g].
    a_max_kept_g : float  a_max with ``d2Sigma/dt2 = K v^2 Sigma / Sigma_mean`` [g] (the line
        forces alone drive the slider).
    a_max_half_g : float  a_max with ``K v^2 (1 + Sigma / Sigma_mean) / 2`` [g] (the slider's own
        drag equal to the line forces at Sigma_mean).
    """

    a_max_eq6_g: float
    a_max_kept_g: float
    a_max_half_g: float

    @property
    def relative(self) -> float:
        """(kept - Eq. 6) / Eq. 6 [-]: the limiting error of Eq. 6's a_max on this side."""
        return self.a_max_kept_g / self.a_max_eq6_g - 1.0

    @property
    def relative_half(self) -> float:
        """(half - Eq. 6) / Eq. 6 [-]."""
        return self.a_max_half_g / self.a_max_eq6_g - 1.0

    def to_dict(self) -> dict:
        """JSON-ready (``eq3_sensitivity`` of ``chute simulate --json``) [g]."""
        return {
            "a_max_eq6_g": self.a_max_eq6_g,
            "a_max_sigma_kept_g": self.a_max_kept_g,
            "a_max_half_kept_g": self.a_max_half_g,
        }

    def sentence(self, sigma0: float, sigma_f: float) -> str:
        """What the violated ratio means for the printed a_max, in words."""
        return (
            "Eq. 4 holds the slider's drag-proportional line forces at Sigma = (Sigma0 + "
            f"Sigma_f)/2 while Sigma grows {sigma_f / sigma0:.3g}x during slider descent; kept "
            f"proportional to Sigma(t) (same K) they give a_max {self.a_max_kept_g:.3g} g "
            f"({100 * self.relative:+.0f}%; {100 * self.relative_half:+.0f}% if the slider's own "
            f"drag equals them): the printed {self.a_max_eq6_g:.3g} g is then an upper "
            "estimate if these forces pull the slider down, by up to that much; if they hold it "
            "back the error has the other sign and no bound is known"
        )


def _a_max_g(params, g: float | None) -> float:
    """a_max [g] with the slider's force ~ (1 + g Sigma / Sigma_mean) / (1 + g) (g None: the
    line forces alone, Sigma / Sigma_mean; g = 0: Eq. 6)."""
    from scipy.integrate import solve_ivp

    w, rho, m = params.weight, params.density, params.total_mass
    s0, sf, k = params.sigma0, params.sigma_f, params.k
    s_mean = 0.5 * (s0 + sf)

    def rhs(_t, y):
        s, ds, v = y
        x = max(s, 0.0) / s_mean
        f = x if g is None else (1.0 + g * x) / (1.0 + g)
        return [ds, k * v * v * f, (w - 0.5 * rho * s * v * v) / m]

    def full(_t, y):
        return y[0] - sf

    full.terminal = True
    full.direction = 1.0
    t_end = 100.0 * max(1.0, (sf / max(k, 1e-12)) ** 0.5 / max(params.v0, 1e-9))
    sol = solve_ivp(
        rhs,
        (0.0, t_end),
        [s0, params.dsigma0, params.v0],
        method="DOP853",
        rtol=1e-9,
        atol=1e-12,
        events=full,
        dense_output=True,
    )
    t_stop = sol.t_events[0][0] if sol.t_events[0].size else sol.t[-1]
    t = np.linspace(0.0, t_stop, 4001)
    s, _, v = sol.sol(t)
    a = (0.5 * rho * s * v * v - w) / m
    return float(np.max(a) / G0)


def eq3_sensitivity(params, a_max_eq6_g: float | None = None) -> Eq3Sensitivity:
    """a_max by Eq. 6 and with Sigma(t) kept in the slider equation, for ``params``
    (:class:`chute.core.solve.IPMParameters`) [g]. ``a_max_eq6_g``: Eq. 6's a_max when the
    caller has it from its own solve (the same equations; the variant integrator reproduces it
    to 1e-6, a test checks), saving one of the three solves."""
    eq6 = _a_max_g(params, 0.0) if a_max_eq6_g is None else float(a_max_eq6_g)
    return Eq3Sensitivity(eq6, _a_max_g(params, None), _a_max_g(params, 1.0))
