"""The classical power-law inflation, solved with gravity as an ODE.

Drag-area growth law (the "generic" inflation models the paper contrasts with the IPM, its
Refs. 10-16; Knacke 1992's opening-force chapter; Pflanz 1942 with Sigma_start = 0):

    Sigma(t) = Sigma_s + (Sigma_f - Sigma_s) (t / t_f)^j,    0 <= t <= t_f,

from the drag area at the start of inflation Sigma_s (for a slider-reefed canopy: the IPM's
Sigma0) to the full drag area Sigma_f at the fill time t_f (Knacke: ``t_f = n D_0 / v_s``).
Payload equation (vertical descent, speed positive downward, no added mass, as the IPM's Eq. 1):

    m dv/dt = W - 1/2 rho Sigma(t) v^2,    a = 1/2 rho Sigma v^2 / m - W/m,

solved with SciPy's DOP853 through the same stage integrator and events as the IPM solve
(:func:`chute.core.solve._run_stage`): the terminal event at t = t_f and the + to - zero
crossings of da/dt for interior maxima of the deceleration. The distance fallen is integrated too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from chute.core.constants import G0
from chute.core.history import StageHistory
from chute.core.solve import DEFAULT_N_SAMPLES, DEFAULT_RTOL, _run_stage, _sample, _stage_history
from chute.errors import InputError, check_positive


@dataclass(frozen=True)
class PowerLawSolution(StageHistory):
    """One power-law inflation: the :class:`~chute.core.history.StageHistory` fields (times
    from the start of inflation, ``t_f`` the fill time) and these.

    Attributes
    ----------
    z : ndarray  Distance fallen since the start [m].
    j : float  Growth exponent [-].
    """

    z: np.ndarray = field(repr=False)
    j: float


def drag_area(t, sigma_s: float, sigma_f: float, t_f: float, j: float):
    """Sigma(t) = Sigma_s + (Sigma_f - Sigma_s) (t/t_f)^j, clipped to [0, t_f] [m^2]."""
    x = np.clip(np.asarray(t, dtype=float) / t_f, 0.0, 1.0)
    return sigma_s + (sigma_f - sigma_s) * x**j


def solve_power_law(
    weight: float,
    density: float,
    v_s: float,
    sigma_s: float,
    sigma_f: float,
    t_f: float,
    j: float,
    mass: float | None = None,
    *,
    rtol: float = DEFAULT_RTOL,
    n_samples: int = DEFAULT_N_SAMPLES,
) -> PowerLawSolution:
    """Solve the power-law inflation with gravity from v_s to t = t_f.

    Parameters
    ----------
    weight : float  Total weight W [N].
    density : float  Air density rho [kg/m^3].
    v_s : float  Speed at the start of inflation [m/s].
    sigma_s : float  Drag area at the start of inflation [m^2] (>= 0).
    sigma_f : float  Full drag area at t_f [m^2] (> sigma_s).
    t_f : float  Fill time [s].
    j : float  Growth exponent (> 0).
    mass : float, optional  Total mass [kg]; default W / G0.
    """
    weight = check_positive("weight", weight)
    density = check_positive("density", density)
    v_s = check_positive("v_s", v_s)
    sigma_s = check_positive("sigma_s", sigma_s, allow_zero=True)
    sigma_f = check_positive("sigma_f", sigma_f)
    t_f = check_positive("t_f", t_f)
    j = check_positive("j", j)
    if sigma_f <= sigma_s:
        raise InputError("sigma_f", f"must be greater than the start drag area {sigma_s:.6g} m^2")
    m = weight / G0 if mass is None else check_positive("mass", mass)
    g = weight / m
    ds = sigma_f - sigma_s

    def sig(t):
        return sigma_s + ds * min(max(t / t_f, 0.0), 1.0) ** j

    def dsig(t):
        x = t / t_f
        if x <= 0.0:
            return math.inf if j < 1.0 else (ds / t_f if j == 1.0 else 0.0)
        return ds * j * min(x, 1.0) ** (j - 1.0) / t_f

    def rhs(t, y, _p):
        v = y[0]
        return np.array([g - 0.5 * density * sig(y[1]) * v * v / m, 1.0, v])

    def peak(y):  # da/dt divided by rho v / (2 m) > 0
        v, t = y[0], y[1]
        s = sig(t)
        return dsig(t) * v + 2.0 * s * (g - 0.5 * density * s * v * v / m)

    def decel(y):
        return 0.5 * density * sig(y[1]) * y[0] ** 2 / m - g

    y0 = np.array([v_s, 0.0, 0.0])
    scale = np.array([v_s, t_f, v_s * t_f])
    run = _run_stage(rhs, y0, None, 2.0 * t_f + 1.0, t_f, peak, decel, scale, rtol)
    if not run.reached:  # cannot happen: y[1] is time itself
        raise InputError("t_f", "the power-law run did not reach t_f")
    t, y = _sample(run, n_samples)
    v, tt, z = y
    sigma = drag_area(tt, sigma_s, sigma_f, t_f, j)
    return _stage_history(
        PowerLawSolution,
        run,
        (t, v, 0.5 * density * sigma * v * v / m - g),
        sigma=sigma,
        z=z,
        j=j,
    )
