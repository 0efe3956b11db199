"""Accurate single solves of the IPM slider-descent stage (dimensional and dimensionless).

The solver is SciPy's ``solve_ivp`` (DOP853, tight tolerances) on the pure right-hand sides of
:mod:`chute.core.ipm`, with two events: the terminal event ``Sigma = Sigma_f`` (end of slider
descent) and the zero crossing of ``da/dt`` from + to - (local maxima of the deceleration, located
by root-finding on the dense output, not on a grid). The peak deceleration is the largest of the
value at t = 0, at each interior local maximum and at t_f; ``a_max_location`` says which.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np

from chute.core import ipm
from chute.core.constants import G0
from chute.core.history import StageHistory
from chute.core.inputs import t_f_estimate
from chute.core.records import unit_twin
from chute.errors import InputError, ModelError, check_positive

DEFAULT_RTOL = 1e-11
#: Number of samples of the returned time series (uniform in t, plus t_max inserted).
DEFAULT_N_SAMPLES = 801


@dataclass(frozen=True)
class IPMParameters:
    """Inputs of one IPM slider-descent solve, in SI.

    Attributes
    ----------
    weight : float  Total suspended weight W (payload and parachute) [N].
    density : float  Air density rho [kg/m^3].
    v0 : float  Descent speed at the start of slider descent, positive downward [m/s].
    k : float  Spreading-rate constant K of Eq. (6) [-].
    sigma0 : float  Drag area at the start of slider descent Sigma0 [m^2].
    sigma_f : float  Drag area at the end of slider descent Sigma_f = C_D(t_f) S_f [m^2].
    mass : float or None  Total mass m [kg]; None means ``weight / G0``.
    dsigma0 : float  Initial drag-area rate dSigma/dt(0) [m^2/s] (default 0).
    """

    weight: float
    density: float
    v0: float
    k: float
    sigma0: float
    sigma_f: float
    mass: float | None = None
    dsigma0: float = 0.0

    def __post_init__(self) -> None:
        for name in ("weight", "density", "v0", "sigma0", "sigma_f"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        object.__setattr__(self, "k", check_positive("k", self.k, allow_zero=True))
        object.__setattr__(self, "dsigma0", check_positive("dsigma0", self.dsigma0, True))
        if self.mass is not None:
            object.__setattr__(self, "mass", check_positive("mass", self.mass))
        if self.sigma_f <= self.sigma0:
            raise InputError(
                "sigma_f",
                f"must be greater than sigma0 = {self.sigma0:.6g} m^2, got {self.sigma_f:.6g} m^2",
            )

    @property
    def total_mass(self) -> float:
        """Total mass [kg]: ``mass`` if given, else ``weight / G0``."""
        return self.weight / G0 if self.mass is None else self.mass

    @property
    def g(self) -> float:
        """Acceleration of gravity implied by weight and mass, W/m [m/s^2]."""
        return self.weight / self.total_mass

    @property
    def r_p(self) -> float:
        """R_p of Eq. (10) [-]."""
        return ipm.r_p(self.density, self.k, self.v0, self.weight, self.g)

    @property
    def z0(self) -> float:
        """Z0 = (v0/v_T)^2 with v_T the terminal speed under Sigma0 [-]."""
        return ipm.z0(self.v0, self.weight, self.density, self.sigma0)

    @property
    def v_t(self) -> float:
        """Terminal speed under Sigma0, sqrt(2W/(rho Sigma0)) [m/s]."""
        return ipm.terminal_speed(self.weight, self.density, self.sigma0)


@dataclass(frozen=True)
class IPMSolution(StageHistory):
    """Result of one IPM slider-descent solve: the :class:`~chute.core.history.StageHistory`
    fields (``t``, ``v``, ``a`` by Eq. 1, ``a_g``, ``sigma``; ``a_max`` ... ``v_f``, times since the
    start of slider descent, ``t_f`` the end of a time-bounded run that does not reach Sigma_f),
    and these.

    Attributes
    ----------
    params : IPMParameters  The inputs.
    status : str  ``"sigma_f_reached"`` or ``"t_end_reached"`` (time-bounded run only).
    message : str  Human-readable status.
    dsigma : ndarray  Drag-area rate [m^2/s].
    t_f_estimate : float  Closed-form t_f of the erratum note (nan when K = 0) [s].
    r_p : float  R_p, Eq. (10) [-].
    z0 : float  (v0/v_T)^2 [-].
    v_t : float  Terminal speed under Sigma0 [m/s].
    eq3_ratio : float  Left side over right side of Eq. (3), the slow-opening quick-deceleration
        condition ``(Sigma_f - Sigma0)/Sigma0 << (v0^2 - v_f^2)/v_f^2``; inf if v_f >= v0.
    n_rhs : int  Right-hand-side evaluations.
    """

    params: IPMParameters
    status: str
    message: str
    dsigma: np.ndarray = field(repr=False)
    t_f_estimate: float
    r_p: float
    z0: float
    v_t: float
    eq3_ratio: float
    n_rhs: int

    @property
    def accelerating_throughout(self) -> bool:
        """Whether the deceleration is never positive: the payload speeds up during the whole
        stage (e.g. a canopy far below its terminal speed), so there is no opening shock and
        ``a_max`` (then <= 0) is the least acceleration, not a peak load."""
        return not self.a_max > 0.0

    t_f_estimate_s = unit_twin("t_f_estimate", "s", "Closed-form t_f of the erratum note")
    v_t_m_s = unit_twin("v_t", "m/s", "Terminal speed under Sigma0")

    @property
    def reached_sigma_f(self) -> bool:
        """Whether the run ended at Sigma = Sigma_f."""
        return self.status == "sigma_f_reached"


#: Step budget of one solve (DOP853 steps); a run still going after it fails with ModelError.
MAX_STEPS = 20000


def tau_bound(r_p: float, z0: float, sigma_ratio: float, dx0: float = 0.0) -> float:
    """Generous bound on the dimensionless slider-descent time tau_f = t_f g / v0 [-].

    With ``X = rho Sigma v0^2 / (2 W)`` the reduced IPM has ``X'' = R_p V^2``, ``X(0) = Z0``,
    ``X'(0) = dx0 >= 0``. The speed V moves toward the terminal speed of the current drag area,
    which never falls below V_T(X_f) = 1/sqrt(X_f); so V >= V_min = min(1, 1/sqrt(X_f)) (the
    start V = 1 is the smaller when the canopy starts below its final terminal speed, X_f < 1),
    and X >= Z0 + dx0 tau + R_p V_min^2 tau^2 / 2. The time that lower bound takes to reach
    X_f = Z0 sigma_ratio, times 4, plus 1, bounds tau_f. Returns inf when it does not exist
    (R_p = 0 and dx0 = 0, or overflow).
    """
    x_f = z0 * sigma_ratio
    gap = x_f - z0
    v2min = min(1.0, 1.0 / x_f) if x_f > 0.0 else 0.0
    tau = math.inf
    with np.errstate(all="ignore"):
        if r_p > 0.0 and v2min > 0.0:
            tau = math.sqrt(2.0 * gap / (r_p * v2min)) if math.isfinite(gap) else math.inf
        if dx0 > 0.0:
            tau = min(tau, gap / dx0)
    return 4.0 * tau + 1.0 if math.isfinite(tau) else math.inf


def _default_time_bound(p: IPMParameters) -> float:
    """Bound on the slider-descent time [s]: :func:`tau_bound` times v0/g (inf if none)."""
    g = p.g
    with np.errstate(all="ignore"):
        dx0 = p.density * p.dsigma0 * p.v0 / (2.0 * p.weight) * (p.v0 / g) * p.v0
        tau = tau_bound(p.r_p, p.z0, p.sigma_f / p.sigma0, dx0)
    return tau * p.v0 / g


class _StepLimit(Exception):
    """Raised from the right-hand side when a run exceeds its step budget."""


class _TimeLimit(Exception):
    """Raised from the end event when a run passes its wall-clock deadline."""


#: the deadline is read every this many end-event calls (a step is ~0.1-0.5 ms)
_CLOCK_EVERY = 16


@dataclass(frozen=True)
class _StageRun:
    """What both the dimensional and the dimensionless solves need from one integration."""

    sol: object
    reached: bool
    t_f: float
    y0: np.ndarray
    y_f: np.ndarray
    a_max: float
    t_max: float
    where: str


def _run_stage(
    fun,
    y0,
    args,
    t_bound,
    x_f,
    peak_fn,
    accel_fn,
    scale,
    rtol,
    max_steps: int | None = None,
    deadline: float | None = None,
) -> _StageRun:
    """Integrate ``fun`` from y0 until ``y[1] = x_f`` or ``t_bound``; locate the peak of accel_fn.

    ``peak_fn(y)`` is a positive multiple of d(accel)/dt; its + to - zero crossings are the local
    maxima, root-found on the dense output. The peak is the largest of the start value, the
    interior maxima and the end value. ``deadline`` [s, ``time.monotonic()``]: a run still going
    then fails with :class:`ModelError` (the step budget bounds the work, this the time).
    """

    max_steps = MAX_STEPS if max_steps is None else max_steps
    # solve_ivp evaluates every event once per accepted step (and a few times more to locate a
    # crossing): counting the end event's calls counts the steps at no cost to the RHS
    budget = [max_steps + 50]
    start = time.monotonic()

    def ev_end(t, y, *a):
        budget[0] -= 1
        if budget[0] < 0:
            raise _StepLimit
        if deadline is not None and budget[0] % _CLOCK_EVERY == 0 and time.monotonic() > deadline:
            raise _TimeLimit
        return y[1] - x_f

    ev_end.terminal = True
    ev_end.direction = 1.0

    def ev_peak(t, y, *a):
        return peak_fn(y)

    ev_peak.direction = -1.0
    try:
        sol = _solve(fun, t_bound, y0, args, rtol, scale, ev_end, ev_peak)
    except _StepLimit:
        raise ModelError(
            f"step limit: no end of slider descent after {max_steps} steps (the run is too "
            "stiff or too long for these inputs; check that they are physical)"
        ) from None
    except _TimeLimit:
        steps = max_steps + 50 - budget[0]
        raise ModelError(
            f"time limit: no end of slider descent after {time.monotonic() - start:.2g} s "
            f"({steps} steps; a usual design takes ~0.01 s): these inputs are too far out "
            "(too stiff or too long a run); check that they are physical"
        ) from None
    if sol.status == -1:
        raise ModelError(f"integration failed: {sol.message}")
    return _finish(sol, y0, accel_fn)


def _solve(fun, t_bound, y0, args, rtol, scale, ev_end, ev_peak):
    # imported here: the compiled paths (FlySight fits, sweeps) never need it, and it is
    # a fifth of `chute flysight FILE`'s cold start
    from scipy.integrate import solve_ivp

    with np.errstate(all="ignore"):
        return solve_ivp(
            fun,
            (0.0, t_bound),
            y0,
            method="DOP853",
            args=(args,),
            rtol=rtol,
            atol=rtol * scale * 1e-3,
            events=(ev_end, ev_peak),
            dense_output=True,
        )


def _finish(sol, y0, accel_fn) -> _StageRun:
    reached = sol.t_events[0].size > 0
    if reached:
        t_f, y_f = float(sol.t_events[0][0]), np.array(sol.y_events[0][0], dtype=float)
    else:
        t_f, y_f = float(sol.t[-1]), sol.y[:, -1].copy()
    candidates = [(accel_fn(y0), 0.0, "start")]
    for tp, yp in zip(sol.t_events[1], sol.y_events[1], strict=True):
        if 0.0 < tp < t_f:
            candidates.append((accel_fn(yp), float(tp), "interior"))
    candidates.append((accel_fn(y_f), t_f, "end"))
    a_max, t_max, where = max(candidates, key=lambda c: c[0])
    return _StageRun(sol, reached, t_f, y0, y_f, float(a_max), t_max, where)


def _sample(run: _StageRun, n_samples: int) -> tuple[np.ndarray, np.ndarray]:
    """Uniform samples of the dense solution on [0, t_f], with the interior peak inserted."""
    t = np.linspace(0.0, run.t_f, n_samples)
    if run.where == "interior":
        t = np.insert(t, np.searchsorted(t, run.t_max), run.t_max)
    y = run.sol.sol(t)
    y[:, 0], y[:, -1] = run.y0, run.y_f
    return t, y


_H = TypeVar("_H", bound=StageHistory)


def _stage_history(
    cls: type[_H], run: _StageRun, series: tuple[np.ndarray, np.ndarray, np.ndarray], **own: Any
) -> _H:
    """A :class:`StageHistory` record ``cls`` of a stage run: its ``series`` (t, v, a [m/s^2]),
    the peak and the end of ``run``, and the record's ``own`` fields (by keyword). The drag area
    ``sigma`` is one of them (each stage computes it its own way)."""
    t, v, a = series
    return cls(
        t=t,
        v=v,
        a=a,
        a_g=a / G0,
        a_max=run.a_max,
        a_max_g=run.a_max / G0,
        t_max_s=run.t_max,
        a_max_location=run.where,
        t_f_s=run.t_f,
        v_f=float(run.y_f[0]),
        **own,
    )


def solve_ipm(
    params: IPMParameters,
    *,
    rtol: float = DEFAULT_RTOL,
    t_end: float | None = None,
    n_samples: int = DEFAULT_N_SAMPLES,
    deadline: float | None = None,
) -> IPMSolution:
    """Solve the IPM slider-descent stage from Sigma0 to Sigma_f.

    Parameters
    ----------
    params : IPMParameters  The inputs [SI].
    rtol : float  Relative tolerance of the integrator (absolute tolerances are scaled from it).
    t_end : float, optional
        Time bound [s]. Without it the run must reach Sigma_f (raises :class:`ModelError`
        otherwise, e.g. for K = 0); with it the run stops at Sigma_f or at t_end, whichever comes
        first, and ``status`` says which.
    n_samples : int  Number of uniform samples in the returned series.
    deadline : float, optional
        Wall-clock deadline [s, on ``time.monotonic()``'s clock]; a run still going then fails
        with :class:`ModelError` (see :mod:`chute.budget`, which the library's callers use).

    Raises
    ------
    ModelError
        When Sigma_f is not reached (no t_end given), the integrator fails, or the deadline
        passes.
    """
    p = params
    mass = p.total_mass
    args = (p.weight, mass, p.density, p.k)
    bounded = t_end is not None
    if bounded:
        t_bound = check_positive("t_end", t_end)
    else:
        t_bound = _default_time_bound(p)
        if not math.isfinite(t_bound):
            if p.k == 0.0 and p.dsigma0 == 0.0:
                why = "with K = 0 and dSigma/dt(0) = 0 the drag area stays at Sigma0"
            else:
                why = (
                    f"no finite end time follows from R_p = {p.r_p:.3g}, Z0 = {p.z0:.3g}, "
                    f"Sigma_f/Sigma0 = {p.sigma_f / p.sigma0:.3g} (overflow)"
                )
            raise ModelError(
                f"the canopy never reaches full drag area: {why}; Sigma0 = {p.sigma0:.6g} m^2, "
                f"Sigma_f = {p.sigma_f:.6g} m^2 (give a time bound t_end for a constant-area run)"
            )

    def peak(y):
        # da/dt divided by the positive factor rho v / (2 m): dSigma/dt v + 2 Sigma dv/dt
        v, sigma, dsigma = y
        return dsigma * v + 2.0 * sigma * (p.weight - 0.5 * p.density * sigma * v * v) / mass

    def decel(y):
        return float(ipm.deceleration(y[0], y[1], p.weight, mass, p.density))

    y0 = np.array([p.v0, p.sigma0, p.dsigma0])
    scale = np.array([p.v0, p.sigma_f, max(p.dsigma0, p.k * p.v0 * p.v0 * 1e-2, 1e-300)])
    run = _run_stage(
        ipm.rhs, y0, args, t_bound, p.sigma_f, peak, decel, scale, rtol, deadline=deadline
    )
    t_f, y_f = run.t_f, run.y_f
    if run.reached:
        status, message = "sigma_f_reached", "slider descent complete: Sigma reached Sigma_f"
    elif bounded:
        status = "t_end_reached"
        message = (
            f"time bound t_end = {t_f:.6g} s reached before Sigma_f "
            f"(Sigma = {y_f[1]:.6g} of {p.sigma_f:.6g} m^2)"
        )
    else:
        raise ModelError(
            f"end-time bound: the canopy never reaches full drag area: Sigma = {y_f[1]:.6g} m^2 < "
            f"Sigma_f = {p.sigma_f:.6g} m^2 after {t_bound:.6g} s (4 x the time a lower bound on "
            "the spreading takes, from R_p, Z0 and Sigma_f/Sigma0)"
        )
    t, y = _sample(run, n_samples)
    v, sigma, dsigma = y
    a = ipm.deceleration(v, sigma, p.weight, mass, p.density)
    v_f = float(y_f[0])
    lhs = (p.sigma_f - p.sigma0) / p.sigma0
    rhs3 = (p.v0**2 - v_f**2) / v_f**2
    eq3 = lhs / rhs3 if rhs3 > 0 else math.inf
    tfe = t_f_estimate(p.v0, p.k, p.sigma0, p.sigma_f, p.g) if p.k > 0 else math.nan
    return _stage_history(
        IPMSolution,
        run,
        (t, v, a),
        sigma=sigma,
        params=p,
        status=status,
        message=message,
        dsigma=dsigma,
        t_f_estimate=tfe,
        r_p=p.r_p,
        z0=p.z0,
        v_t=p.v_t,
        eq3_ratio=eq3,
        n_rhs=int(run.sol.nfev),
    )
