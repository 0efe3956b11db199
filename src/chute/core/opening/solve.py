"""Solve the whole opening (line stretch to glide) as one model: :func:`solve_opening`.

The model (state, right-hand sides, parameters) is in :mod:`chute.core.opening.model`; this module
integrates it stage by stage with events, by SciPy's RK45 step for step in compiled code at
fit-level tolerances (:mod:`chute.core.kernels.opening_kernel`) and ``solve_ivp``'s DOP853 below
rtol 1e-8; the result, :class:`OpeningSolution`, and its stage peaks and dense output are in
:mod:`chute.core.opening.solution` (re-exported here).

>>> from chute.core.opening.solve import OpeningParameters, solve_opening, stiffness_from_frequency
>>> p = OpeningParameters(m_p=90.0, m_c=3.0, density=1.087, v_ff=53.6, t_ep=1.18, k=0.0786,
...                       sigma0=1.86, sigma_f=32.5,
...                       line_stiffness=stiffness_from_frequency(6.0, 90.0, 3.0, 0.02, 1.087, 32.5))
>>> sol = solve_opening(p)
>>> [s.name for s in sol.stages]
['line_stretch', 'early_pressurization', 'slider_descent', 'glide']

For a fit: ``sol.t`` [s since line stretch], ``sol.imu_g`` (payload specific force |f| [g], what
an IMU on the jumper reads), ``sol.riser_force`` [N], ``sol.speed_p`` [m/s]; ``sol.at(t)`` gives
the same quantities at arbitrary times from the solver's dense output.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
from scipy.integrate import solve_ivp

from chute.core.opening.model import (
    EP,
    GLIDE,
    LS,
    SD,
    STAGES,
    OpeningParameters,
    _elastic,
    _rigid,
    apparent_mass,
    stage_args,
)
from chute.core.opening.solution import OpeningSolution, _build, _Segment
from chute.errors import ModelError

DEFAULT_RTOL = 1e-6
#: Right-hand-side evaluations allowed per stage (the step limit).
DEFAULT_MAX_EVALS = 100_000
#: Output sampling interval [s].
DEFAULT_DT_SAMPLE = 2e-3
#: Absolute tolerance of the canopy's relative position, as a fraction of L0 times rtol.
_LINE_ATOL_FRACTION = 1e-2
#: RK45 stages run in compiled code (:mod:`chute.core.kernels.opening_kernel`); False: SciPy's
#: solve_ivp, the same method step for step (tests compare the two).
_COMPILED = True


class _EvalLimit(Exception):
    pass


def _method(rtol: float) -> str:
    """RK45 at fit-level tolerances (fewest evaluations at rtol ~1e-6), DOP853 below 1e-8."""
    return "DOP853" if rtol < 1e-8 else "RK45"


def _integrate(fn, y0, t0, t1, args, events, rtol, scale, max_evals, stage):
    """One stage: solve_ivp (dense output) with a right-hand-side evaluation limit."""
    count = [0]

    def fun(t, y):
        count[0] += 1
        if count[0] > max_evals:
            raise _EvalLimit
        return np.array(fn(t, y.tolist(), args)[0])

    try:
        sol = solve_ivp(
            fun,
            (t0, t1),
            y0,
            method=_method(rtol),
            rtol=rtol,
            atol=rtol * scale,
            events=events,
            dense_output=True,
        )
    except _EvalLimit:
        raise _step_limit(stage, max_evals, t1) from None
    if sol.status == -1:
        raise ModelError(f"{STAGES[stage]}: integration failed: {sol.message}")
    return sol, count[0]


def _step_limit(stage: int, max_evals: int, t1: float) -> ModelError:
    return ModelError(
        f"{STAGES[stage]}: step limit reached ({max_evals} right-hand-side evaluations "
        f"before t = {t1:.6g} s)"
    )


class _Dense:
    """Dense output of a compiled stage: each step's quartic ``y_old + h Q [x, .., x^4]``.

    Called as SciPy's ``OdeSolution``: ``sol(t)`` is ``(n,)`` for a scalar ``t``, ``(n, m)``
    for ``m`` times.
    """

    def __init__(self, ts, ys, qs) -> None:
        self.ts, self.ys, self.qs = ts, ys, qs

    def __call__(self, t):
        t = np.asarray(t, float)
        tt = np.atleast_1d(t)
        ts = self.ts
        i = np.clip(np.searchsorted(ts, tt, side="right") - 1, 0, ts.size - 2)
        h = ts[i + 1] - ts[i]
        x = (tt - ts[i]) / h
        pw = np.stack([x, x * x, x * x * x, x * x * x * x], axis=1)  # (m, 4)
        y = self.ys[i] + h[:, None] * np.einsum("mnk,mk->mn", self.qs[i], pw)
        return y[0] if t.ndim == 0 else y.T


def _integrate_compiled(rigid, y0, t0, t1, args, event, sigma_f, rtol, scale, max_evals, stage):
    """One stage by the compiled RK45 (:mod:`chute.core.kernels.opening_kernel`): an object
    with the ``t``, ``y``, ``t_events``, ``y_events`` and ``sol`` of solve_ivp's result."""
    from chute.core.kernels import opening_kernel as ok

    a = _flat_args(args)
    status, n, ts, ys, qs, t_ev, y_ev, nfev = ok.integrate_stage(
        rigid, stage, a, np.asarray(y0, float), float(t0), float(t1), float(rtol),
        np.asarray(rtol * scale, float), event, float(sigma_f), int(max_evals),
    )  # fmt: skip
    if status == ok.ST_EVAL_LIMIT:
        raise _step_limit(stage, max_evals, t1)
    if status == ok.ST_SMALL_STEP:
        raise ModelError(f"{STAGES[stage]}: integration failed: required step size is too small")
    ts, ys, qs = ts[: n + 1], ys[: n + 1], qs[:n]
    hit = status == ok.ST_EVENT
    sol = SimpleNamespace(
        t=np.append(ts[:-1], t_ev) if hit else ts,
        y=(np.vstack([ys[:-1], y_ev]) if hit else ys).T,
        t_events=[np.array([t_ev]) if hit else np.empty(0)],
        y_events=[y_ev[None, :] if hit else np.empty((0, y0.size))],
        sol=_Dense(ts, ys, qs),
    )
    return sol, nfev


def _flat_args(args: tuple) -> np.ndarray:
    """:func:`stage_args`'s tuple as the kernel's flat parameter array."""
    return np.array([*args[1:11], *args[11]], float)


def _sd_time_bound(p: OpeningParameters) -> float:
    """Bound on the slider-descent time [s], as in :func:`chute.core.solve._default_time_bound`.

    Under Sigma >= Sigma0 the airspeed stays near or above the terminal speed under Sigma_f, so
    Sigma grows at least like ``K v_Tf^2 t^2 / 2``; 4x the time of that bound, plus 1 s.
    """
    v_tf = math.sqrt(2.0 * p.weight / (p.density * p.sigma_f))
    return 4.0 * math.sqrt(2.0 * (p.sigma_f - p.sigma0) / (p.k * v_tf * v_tf)) + 1.0


def _initial_state(p: OpeningParameters, rigid: bool) -> np.ndarray:
    cg, sg = math.cos(p.path_angle), math.sin(p.path_angle)
    v_c = p.v_ff - p.snatch_dv
    if rigid:
        # inelastic snatch: momentum of payload and canopy (with its apparent mass) shared
        mc = p.m_c + apparent_mass(p.apparent_mass_coeff, p.density, p.sigma0)
        v = (p.m_p * p.v_ff + mc * v_c) / (p.m_p + mc)
        return np.array([0.0, 0.0, v * cg, v * sg, p.sigma0, 0.0])
    ll = p.line_length
    return np.array(
        [0.0, 0.0, p.v_ff * cg, p.v_ff * sg, -ll * cg, -ll * sg, v_c * cg, v_c * sg, p.sigma0, 0.0]
    )


def solve_opening(
    params: OpeningParameters,
    *,
    rtol: float = DEFAULT_RTOL,
    dt_sample: float = DEFAULT_DT_SAMPLE,
    max_evals: int = DEFAULT_MAX_EVALS,
) -> OpeningSolution:
    """Solve line stretch, early pressurization, slider descent and glide in sequence.

    Parameters
    ----------
    params : OpeningParameters  The inputs [SI].
    rtol : float  Relative tolerance of the integrator (absolute tolerances scaled from it);
        RK45 at rtol >= 1e-8, DOP853 below.
    dt_sample : float  Sampling interval of the returned series [s].
    max_evals : int  Right-hand-side evaluations allowed per stage.

    Raises
    ------
    ModelError  Sigma_f not reached within the slider-descent time bound, the step limit
        reached, or the integrator failed; the message names the stage and the bound.
    """
    run = solve_segments(params, rtol=rtol, max_evals=max_evals)
    return _build(params, run.rigid, run.segments, run.bounds, dt_sample, run.n_rhs)


def solve_segments(
    params: OpeningParameters,
    *,
    rtol: float = DEFAULT_RTOL,
    max_evals: int = DEFAULT_MAX_EVALS,
) -> SimpleNamespace:
    """The integration of :func:`solve_opening` without the sampled series and stage peaks.

    Returns a namespace with ``rigid`` (bool), ``segments`` (one per stage, with the dense
    output), ``bounds`` (stage boundaries ``(0, t_ls, t_ep, t_full, t_end)`` [s]) and ``n_rhs``;
    ``chute.core.opening.solution._derived(segments, t, rigid)`` gives the derived quantities at
    times ``t`` [s] from it, and ``_build`` the :class:`OpeningSolution`. Parameters and errors
    as :func:`solve_opening`.
    """
    p = params
    rigid = p.line_stiffness is None
    fn = _rigid if rigid else _elastic
    y = _initial_state(p, rigid)
    vs, ll = p.v_ff, p.line_length
    sig_rate = max(p.k * vs * vs, 1e-12)
    if rigid:
        scale = np.array([ll, ll, vs, vs, p.sigma_f, sig_rate])
    else:
        rs = ll * _LINE_ATOL_FRACTION
        scale = np.array([ll, ll, vs, vs, rs, rs, vs, vs, p.sigma_f, sig_rate])
    segments: list[_Segment] = []
    n_rhs = 0

    compiled = _COMPILED and _method(rtol) == "RK45"
    if compiled:
        from chute.core.batch import ensure_cache_dir

        ensure_cache_dir()

    def run(stage, t0, t1, y0, events=None, t_full=0.0, event=0):
        nonlocal n_rhs
        args = stage_args(p, stage, t_full)
        if t1 <= t0:
            segments.append(_Segment(stage, t0, t0, None, args, y0.copy()))
            return None, t0, y0
        if compiled:
            sol, n = _integrate_compiled(
                rigid, y0, t0, t1, args, event, p.sigma_f, rtol, scale, max_evals, stage
            )
        else:
            sol, n = _integrate(fn, y0, t0, t1, args, events, rtol, scale, max_evals, stage)
        n_rhs += n
        hit = events is not None and sol.t_events[0].size > 0
        t_end = float(sol.t_events[0][0]) if hit else float(sol.t[-1])
        y_end = np.array(sol.y_events[0][0]) if hit else sol.y[:, -1].copy()
        segments.append(_Segment(stage, t0, t_end, sol.sol, args, y_end))
        return sol, t_end, y_end

    # line stretch: the snatch pulse, to the first maximum of the line stretch (dL/dt = 0, a
    # terminal event) and as long again after it; Sigma = Sigma0 from t = 0 (Eq. 8's assumption)
    t_pk = 0.0
    if rigid:
        run(LS, 0.0, 0.0, y)
    else:
        args_ls = stage_args(p, LS)

        def max_stretch(t, yy):
            return _elastic(t, yy.tolist(), args_ls)[2]

        max_stretch.terminal = True
        max_stretch.direction = -1.0
        _, t_pk, y = run(LS, 0.0, p.t_ep, y, events=(max_stretch,), event=1)
    _, _, y = run(EP, t_pk, p.t_ep, y)
    t_sd_bound = p.t_ep + _sd_time_bound(p)

    def full(t, yy):
        return yy[-2] - p.sigma_f

    full.terminal = True
    full.direction = 1.0
    sol_sd, t_full, y_full = run(SD, p.t_ep, t_sd_bound, y.copy(), events=(full,), event=2)
    if sol_sd is None or sol_sd.t_events[0].size == 0:
        raise ModelError(
            f"slider_descent: Sigma did not reach Sigma_f = {p.sigma_f:.6g} m^2 within the time "
            f"bound {t_sd_bound - p.t_ep:.6g} s (Sigma = {y_full[-2]:.6g} m^2)"
        )
    y_gl = y_full.copy()
    y_gl[-1] = 0.0  # fully open: the drag-area state stops growing
    run(GLIDE, t_full, t_full + p.glide_duration, y_gl, t_full=t_full)
    t_ls = min(2.0 * t_pk, p.t_ep)
    bounds = (0.0, t_ls, p.t_ep, t_full, t_full + p.glide_duration)
    return SimpleNamespace(rigid=rigid, segments=tuple(segments), bounds=bounds, n_rhs=n_rhs)
