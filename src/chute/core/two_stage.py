"""The opening from the start of early pressurization to the end of slider descent.

Two stages, as the paper models them: early pressurization at a constant drag area Sigma0 for
t_ep (the closed form behind Eq. 8), then the IPM slider-descent stage from v0 (Eqs. 1 and 6).
Time zero is the start of early pressurization (the snatch peak on a riser-load record, line
stretch on a FlySight log). Speeds positive downward.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from chute.core import ipm, scaling
from chute.core.constants import G0
from chute.core.history import SpeedHistory
from chute.core.inputs import v0_from_early_pressurization
from chute.core.solve import DEFAULT_RTOL, IPMParameters, IPMSolution, solve_ipm


def early_pressurization_speed(
    t, v_ff: float, sigma0: float, weight: float, density: float, mass: float | None = None
):
    """Speed during early pressurization under constant Sigma0 [m/s] (closed form of Eq. 8).

    ``v(t) = v_T (1 + A e(t)) / (1 - A e(t))``, ``e(t) = exp(-2 (W/m) t / v_T)``,
    ``A = (v_ff - v_T)/(v_ff + v_T)``; ``v(t_ep)`` is Eq. (8)'s v0.

    Parameters
    ----------
    t : float or array  Time since the start of early pressurization [s], >= 0.
    v_ff : float  Speed at the start of early pressurization [m/s].
    sigma0 : float  Drag area [m^2].
    weight : float  Total weight [N].
    density : float  Air density [kg/m^3].
    mass : float, optional  Total mass [kg]; default weight / G0.
    """
    mass = weight / G0 if mass is None else mass
    v_t = ipm.terminal_speed(weight, density, sigma0)
    a = (v_ff - v_t) / (v_ff + v_t)
    e = np.exp(-2.0 * (weight / mass) * np.asarray(t, dtype=float) / v_t)
    return v_t * (1.0 + a * e) / (1.0 - a * e)


@dataclass(frozen=True)
class OpeningHistory(SpeedHistory):
    """Early pressurization followed by IPM slider descent, on one time axis: the
    :class:`~chute.core.history.SpeedHistory` arrays (``t`` since the start of early
    pressurization) and these.

    Attributes
    ----------
    in_slider_descent : ndarray of bool  True from t_ep on.
    v_ff : float  Speed at the start of early pressurization [m/s].
    t_ep : float  Early-pressurization time [s].
    v0 : float  Speed at the start of slider descent, Eq. (8) [m/s].
    slider_descent : IPMSolution  The IPM solve (its times are relative to t_ep).
    """

    in_slider_descent: np.ndarray = field(repr=False)
    v_ff: float
    t_ep: float
    v0: float
    slider_descent: IPMSolution

    @property
    def t_end(self) -> float:
        """End of slider descent since the start of early pressurization [s]."""
        return self.t_ep + self.slider_descent.t_f_s


def opening_history(
    v_ff: float,
    t_ep: float,
    weight: float,
    density: float,
    k: float,
    sigma0: float,
    sigma_f: float,
    mass: float | None = None,
    *,
    n_ep: int = 200,
    rtol: float = DEFAULT_RTOL,
    n_samples: int = 801,
    sigma_sd: float | None = None,
    sigma_ls: float | None = None,
) -> OpeningHistory:
    """Compute the two-stage opening: constant Sigma0 for t_ep, then the IPM to Sigma_f.

    Parameters
    ----------
    v_ff : float  Speed at the start of early pressurization [m/s].
    t_ep : float  Early-pressurization time [s], >= 0.
    weight : float  Total weight [N].
    density : float  Air density [kg/m^3].
    k : float  Spreading-rate constant [-].
    sigma0, sigma_f : float  Initial and final drag areas [m^2].
    mass : float, optional  Total mass [kg]; default weight / G0.
    n_ep : int  Samples in the early-pressurization stage.
    sigma_sd : float, optional  Drag area at the start of slider descent [m^2]; default Sigma0
        (the paper's IPM, one drag area before slider descent). A measured early-pressurization
        stage whose drag area grows (a FlySight plateau) starts slider descent at its end value.
    sigma_ls : float, optional  Drag area at line stretch [m^2]: early pressurization's drag area
        then grows linearly from it to the start of slider descent's (``sigma_sd``, or Sigma0),
        integrated (rtol 1e-11) instead of Eq. 8's constant Sigma0; v0 is where it ends, and
        slider descent starts growing at the ramp's rate (dSigma/dt continuous; at rest after a
        shrinking ramp).
    """
    s_sd = sigma0 if sigma_sd is None else sigma_sd
    m = weight / G0 if mass is None else mass
    t_ep_grid = np.linspace(0.0, t_ep, n_ep, endpoint=False) if t_ep > 0 else np.empty(0)
    if sigma_ls is None:
        v0 = v0_from_early_pressurization(v_ff, t_ep, sigma0, weight, density, mass)
        v_ep = early_pressurization_speed(t_ep_grid, v_ff, sigma0, weight, density, m)
        s_ep = np.full_like(t_ep_grid, sigma0)
    else:
        v0, v_ep = ramp_speed(t_ep_grid, t_ep, v_ff, sigma_ls, s_sd, weight, density, m)
        s_ep = sigma_ls + (s_sd - sigma_ls) * t_ep_grid / t_ep if t_ep > 0 else t_ep_grid
    rate = max((s_sd - sigma_ls) / t_ep, 0.0) if sigma_ls is not None and t_ep > 0 else 0.0
    params = IPMParameters(weight, density, v0, k, s_sd, sigma_f, mass=mass, dsigma0=rate)
    sol = solve_ipm(params, rtol=rtol, n_samples=n_samples)
    a_ep = ipm.deceleration(v_ep, s_ep, weight, m, density)
    t = np.concatenate([t_ep_grid, t_ep + sol.t])
    a = np.concatenate([a_ep, sol.a])
    return OpeningHistory(
        t=t,
        v=np.concatenate([v_ep, sol.v]),
        a=a,
        a_g=a / G0,
        sigma=np.concatenate([s_ep, sol.sigma]),
        in_slider_descent=np.concatenate(
            [np.zeros(t_ep_grid.size, bool), np.ones(sol.t.size, bool)]
        ),
        v_ff=float(v_ff),
        t_ep=float(t_ep),
        v0=float(v0),
        slider_descent=sol,
    )


def ramp_speed(
    t: np.ndarray,
    t_ep: float,
    v_ff: float,
    sigma_ls: float,
    sigma_sd: float,
    weight: float,
    density: float,
    mass: float,
) -> tuple[float, np.ndarray]:
    """Speed under a drag area growing linearly from ``sigma_ls`` to ``sigma_sd`` over ``t_ep``:
    ``m dv/dt = W - 1/2 rho Sigma(t) v^2`` from ``v(0) = v_ff`` (DOP853, rtol 1e-11).

    Returns ``(v(t_ep) [m/s], v(t) [m/s])`` at the times ``t`` in [0, t_ep] [s].
    """
    from scipy.integrate import solve_ivp

    t = np.asarray(t, float)
    if t_ep <= 0:
        return float(v_ff), np.full_like(t, v_ff)
    rate = (sigma_sd - sigma_ls) / t_ep
    g, c = weight / mass, 0.5 * density / mass

    def rhs(tt, y):
        return [g - c * (sigma_ls + rate * tt) * y[0] ** 2]

    sol = solve_ivp(rhs, (0.0, t_ep), [v_ff], method="DOP853", rtol=1e-11, atol=1e-12,
                    dense_output=True)  # fmt: skip
    return float(sol.y[0, -1]), sol.sol(t)[0] if t.size else np.empty(0)


@dataclass(frozen=True)
class ReferenceDeployment:
    """A deployment described from free fall: Eq. (8) inputs plus the IPM's inputs, in SI (what
    the size laws scale, and the truth of a synthetic riser record).

    Attributes
    ----------
    weight : float  Total suspended weight W [N].
    density : float  Air density rho [kg/m^3].
    v_ff : float  Free-fall speed at the start of early pressurization [m/s].
    t_ep : float  Early-pressurization time [s].
    k : float  Spreading-rate constant K [-].
    sigma0 : float  Drag area before slider descent [m^2].
    sigma_f : float  Drag area at the end of slider descent [m^2].
    mass : float or None  Total mass [kg] (None: W / G0).
    """

    weight: float
    density: float
    v_ff: float
    t_ep: float
    k: float
    sigma0: float
    sigma_f: float
    mass: float | None = None

    def v0(self, opening: str = "nominal") -> float:
        """Speed at the start of slider descent [m/s]: Eq. (8), or v_ff for an instant opening."""
        if opening == "instant":
            return self.v_ff
        return v0_from_early_pressurization(
            self.v_ff, self.t_ep, self.sigma0, self.weight, self.density, self.mass
        )

    @property
    def v_t(self) -> float:
        """Terminal speed under Sigma0 [m/s]."""
        return ipm.terminal_speed(self.weight, self.density, self.sigma0)

    def parameters(self, opening: str = "nominal") -> IPMParameters:
        """The IPM inputs of this deployment."""
        return IPMParameters(
            self.weight,
            self.density,
            self.v0(opening),
            self.k,
            self.sigma0,
            self.sigma_f,
            mass=self.mass,
        )

    def scaled(self, sigma: float) -> ReferenceDeployment:
        """The same design with all lengths times sigma (Sigma ~ sigma^2, t_ep ~ sigma, K ~ sigma^3)."""
        sigma = scaling.check_scale_factor(sigma)
        return replace(
            self,
            t_ep=self.t_ep * sigma,
            k=float(scaling.k_size_scaled(self.k, sigma)),
            sigma0=self.sigma0 * sigma**2,
            sigma_f=self.sigma_f * sigma**2,
        )
