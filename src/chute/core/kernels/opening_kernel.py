"""Compiled integrator of the whole-opening model (:mod:`chute.core.opening.model`), one stage.

:func:`integrate_stage` does in compiled code what ``scipy.integrate.solve_ivp(method="RK45",
dense_output=True, events=...)`` did for :func:`chute.core.opening.solve.solve_opening`: the
same Dormand-Prince 5(4) pair with SciPy's step-size control (safety 0.9, factors 0.2..10, the
RMS error norm on ``atol + max(|y|, |y_new|) rtol``) and SciPy's initial step, the same
right-hand side (:func:`chute.core.opening.model._elastic` / ``_rigid``, transcribed here on a
flat parameter array), the quartic dense output of each step, and the stage-ending events
located on that dense output (bisection to a few ulps, as ``brentq`` at ``4 eps``). It returns
the arrays SciPy's ``OdeSolution`` is built from, so the dense output is evaluated in NumPy
(:class:`chute.core.opening.solve._Dense`). JIT-compiled by numba on first use and cached on
disk (``cache=True``; :func:`chute.core.batch.ensure_cache_dir` runs before this module loads).

Parameter array ``a``: ``(m_p, m_c, rho, K, Sigma_p, c_a, k_l, c_l, L0, g, Sigma_g, Sigma_L,
tau_g, t_full, t_fill)`` [SI], from :func:`chute.core.opening.model.stage_args`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

LS, EP, SD, GLIDE = 0, 1, 2, 3
#: Events: none, the line's first maximum stretch (dL/dt from + to -), Sigma = Sigma_f (up).
EV_NONE, EV_MAX_STRETCH, EV_FULL = 0, 1, 2
#: Status: reached t1, a terminal event, the step limit, the step became too small.
ST_DONE, ST_EVENT, ST_EVAL_LIMIT, ST_SMALL_STEP = 0, 1, 2, 3

_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    ]
)
_B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
#: Dense-output coefficients of SciPy's RK45 (7 stages x powers 1..4 of the step fraction).
P = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0


@njit(cache=True)
def _areas(stage, t, s, a):
    sig_g, sig_l, tau, t_full, t_fill = a[10], a[11], a[12], a[13], a[14]
    if stage == GLIDE:
        e = math.exp(-(t - t_full) / tau)
        return sig_g + (s - sig_g) * e, sig_l * (1.0 - e)
    if stage != SD and t_fill > 0.0:
        return s * min(1.0, t / t_fill), 0.0
    return s, 0.0


@njit(cache=True)
def _ldot(y):
    dx, dz = y[4], y[5]
    ll = math.sqrt(dx * dx + dz * dz)
    return ((y[6] - y[2]) * dx + (y[7] - y[3]) * dz) / ll


@njit(cache=True)
def rhs(rigid, stage, t, y, a, out):
    """Derivatives of the state ``y`` into ``out`` (as ``_elastic`` / ``_rigid``)."""
    mp, mc, rho, kk, sp, ca, kl, cl, l0, g = (
        a[0],
        a[1],
        a[2],
        a[3],
        a[4],
        a[5],
        a[6],
        a[7],
        a[8],
        a[9],
    )
    if rigid:
        u, w, s, ds = y[2], y[3], y[4], y[5]
        v2 = u * u + w * w
        h = 0.5 * rho * math.sqrt(v2)
        sd, sl = _areas(stage, t, s, a)
        m_tot = mp + mc + ca * rho * abs(s) ** 1.5
        dm = 1.5 * ca * rho * math.sqrt(abs(s)) * ds
        out[0] = u
        out[1] = w
        out[2] = (-h * ((sd + sp) * u - sl * w) - dm * u) / m_tot
        out[3] = ((mp + mc) * g - h * ((sd + sp) * w + sl * u) - dm * w) / m_tot
        out[4] = ds
        out[5] = kk * v2 if stage == SD else 0.0
        return
    up, wp, dx, dz, uc, wc, s, ds = y[2], y[3], y[4], y[5], y[6], y[7], y[8], y[9]
    ll = math.sqrt(dx * dx + dz * dz)
    ex, ez = dx / ll, dz / ll
    ldot = (uc - up) * ex + (wc - wp) * ez
    stretch = ll - l0
    tension = 0.0
    if stretch >= 0.0:
        tension = max(kl * stretch + cl * ldot, 0.0)
    hp = 0.5 * rho * sp * math.sqrt(up * up + wp * wp)
    vc2 = uc * uc + wc * wc
    sd, sl = _areas(stage, t, s, a)
    hc = 0.5 * rho * math.sqrt(vc2)
    m_tot = mc + ca * rho * abs(s) ** 1.5
    dm = 1.5 * ca * rho * math.sqrt(abs(s)) * ds
    out[0] = up
    out[1] = wp
    out[2] = (tension * ex - hp * up) / mp
    out[3] = (tension * ez - hp * wp) / mp + g
    out[4] = uc - up
    out[5] = wc - wp
    out[6] = (-tension * ex - hc * (sd * uc - sl * wc) - dm * uc) / m_tot
    out[7] = (mc * g - tension * ez - hc * (sd * wc + sl * uc) - dm * wc) / m_tot
    out[8] = ds
    out[9] = kk * vc2 if stage == SD else 0.0


@njit(cache=True)
def _norm(x):
    return math.sqrt(np.mean(x * x))


@njit(cache=True)
def _event(kind, y, sigma_f):
    if kind == EV_MAX_STRETCH:
        return _ldot(y)
    return y[y.size - 2] - sigma_f


@njit(cache=True)
def _dense(y_old, q, h, x, out):
    # y = y_old + h Q [x, x^2, x^3, x^4]
    p1, p2, p3, p4 = x, x * x, x * x * x, x * x * x * x
    for i in range(y_old.size):
        out[i] = y_old[i] + h * (q[i, 0] * p1 + q[i, 1] * p2 + q[i, 2] * p3 + q[i, 3] * p4)


@njit(cache=True)
def _initial_step(rigid, stage, a, y, f, t0, t1, rtol, atol, ytmp, k1):
    """SciPy's initial step (order 4) from ``(t0, y)`` with slope ``f``: ``k1`` and ``ytmp``
    are scratch."""
    span = t1 - t0
    scale = atol + np.abs(y) * rtol
    d0, d1 = _norm(y / scale), _norm(f / scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, span)
    for i in range(y.size):
        ytmp[i] = y[i] + h0 * f[i]
    rhs(rigid, stage, t0 + h0, ytmp, a, k1)
    d2 = _norm((k1 - f) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 5.0)
    return min(100 * h0, h1, span)


@njit(cache=True)
def _dopri_step(rigid, stage, a, t, y, h, k, ytmp, y_new):
    """One Dormand-Prince step of size ``h``: the stages into ``k`` (``k[0]`` is the slope at
    ``(t, y)`` on entry, ``k[6]`` the slope at the new point on return), the 5th-order state
    into ``y_new``."""
    n = y.size
    for s in range(1, 6):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += _A[s, j] * k[j, i]
            ytmp[i] = y[i] + h * acc
        rhs(rigid, stage, t + _C[s] * h, ytmp, a, k[s])
    for i in range(n):
        acc = 0.0
        for j in range(6):
            acc += _B[j] * k[j, i]
        y_new[i] = y[i] + h * acc
    rhs(rigid, stage, t + h, y_new, a, k[6])


@njit(cache=True)
def _error_norm(k, h, y, y_new, rtol, atol, err):
    """RMS of the embedded error estimate on ``atol + max(|y|, |y_new|) rtol``."""
    for i in range(y.size):
        acc = 0.0
        for j in range(7):
            acc += _E[j] * k[j, i]
        sc = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
        err[i] = acc * h / sc
    return _norm(err)


@njit(cache=True)
def _step_factor(en, rejected):
    """Factor on the step after an accepted step of error norm ``en`` < 1 (never > 1 right
    after a rejection)."""
    if en == 0.0:
        factor = _MAX_FACTOR
    else:
        factor = min(_MAX_FACTOR, _SAFETY * en**-0.2)
    if rejected:
        factor = min(1.0, factor)
    return factor


@njit(cache=True)
def _grown(ts, ys, qs, n_steps, cap):
    """``ts``, ``ys``, ``qs`` copied into arrays for ``cap`` steps (the first ``n_steps``)."""
    n = ys.shape[1]
    ts2 = np.empty(cap + 1)
    ts2[: n_steps + 1] = ts[: n_steps + 1]
    ys2 = np.empty((cap + 1, n))
    ys2[: n_steps + 1] = ys[: n_steps + 1]
    qs2 = np.empty((cap, n, 4))
    qs2[:n_steps] = qs[:n_steps]
    return ts2, ys2, qs2


@njit(cache=True)
def _dense_matrix(k, q):
    """The step's dense-output matrix ``q = K^T P`` (``n x 4``)."""
    for i in range(q.shape[0]):
        for m in range(4):
            acc = 0.0
            for j in range(7):
                acc += k[j, i] * P[j, m]
            q[i, m] = acc


@njit(cache=True)
def _crossed(event, g_old, g_new):
    """Whether the event function crossed zero in its direction over the step."""
    if event == EV_MAX_STRETCH:
        return g_old >= 0.0 and g_new <= 0.0
    return g_old <= 0.0 and g_new >= 0.0


@njit(cache=True)
def _locate_event(event, sigma_f, t_old, y_old, q, h, g_old, ytmp, y_ev):
    """Time of the event inside the step from ``t_old``, by bisection on its dense output
    (to ``4 eps``, as ``brentq``); the state there into ``y_ev``."""
    lo, hi = 0.0, 1.0
    g_lo = g_old  # g_lo has the sign of g_old
    for _ in range(200):
        if (hi - lo) * h <= 4.0 * 2.220446049250313e-16 * abs(t_old + lo * h):
            break
        mid = 0.5 * (lo + hi)
        _dense(y_old, q, h, mid, ytmp)
        gm = _event(event, ytmp, sigma_f)
        if (gm > 0.0) == (g_lo > 0.0) and gm != 0.0:
            lo, g_lo = mid, gm
        else:
            hi = mid
    _dense(y_old, q, h, hi, y_ev)
    return t_old + hi * h


@njit(cache=True)
def integrate_stage(rigid, stage, a, y0, t0, t1, rtol, atol, event, sigma_f, max_evals):
    """Integrate one stage from ``t0`` to ``t1`` or a terminal ``event``.

    Returns ``(status, n_steps, ts, ys, qs, t_event, y_event, nfev)``: step boundaries ``ts``
    (``n_steps + 1``), states there ``ys``, each step's dense-output matrix ``qs`` (``K^T P``,
    ``n x 4``), the event's time and state (inside the last step, which the solution ends at),
    and the right-hand-side evaluations.
    """
    n = y0.size
    cap = 64
    ts = np.empty(cap + 1)
    ys = np.empty((cap + 1, n))
    qs = np.empty((cap, n, 4))
    k = np.empty((7, n))
    ytmp = np.empty(n)
    y = y0.copy()
    y_new = np.empty(n)
    f = np.empty(n)
    ts[0] = t0
    ys[0] = y
    rhs(rigid, stage, t0, y, a, f)
    h_abs = _initial_step(rigid, stage, a, y, f, t0, t1, rtol, atol, ytmp, k[1])
    nfev = 2
    t = t0
    g_old = _event(event, y, sigma_f) if event != EV_NONE else 0.0
    n_steps = 0
    t_ev = math.nan
    y_ev = np.full(n, math.nan)
    err = np.empty(n)
    while t < t1:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        rejected = False
        while True:
            if h_abs < min_step:
                return ST_SMALL_STEP, n_steps, ts, ys, qs, t_ev, y_ev, nfev
            t_new = t + h_abs
            if t_new > t1:
                t_new = t1
            h = t_new - t
            h_abs = abs(h)
            k[0] = f
            _dopri_step(rigid, stage, a, t, y, h, k, ytmp, y_new)
            nfev += 6
            if nfev > max_evals:
                return ST_EVAL_LIMIT, n_steps, ts, ys, qs, t_ev, y_ev, nfev
            en = _error_norm(k, h, y, y_new, rtol, atol, err)
            if en < 1.0:
                h_abs *= _step_factor(en, rejected)
                break
            h_abs *= max(_MIN_FACTOR, _SAFETY * en**-0.2)
            rejected = True
        if n_steps == cap:
            cap *= 2
            ts, ys, qs = _grown(ts, ys, qs, n_steps, cap)
        q = qs[n_steps]
        _dense_matrix(k, q)
        y_old = y.copy()
        t_old = t
        t = t_new
        y[:] = y_new
        f[:] = k[6]
        n_steps += 1
        ts[n_steps] = t
        ys[n_steps] = y
        if event != EV_NONE:
            g_new = _event(event, y, sigma_f)
            if _crossed(event, g_old, g_new):
                t_ev = _locate_event(event, sigma_f, t_old, y_old, q, h, g_old, ytmp, y_ev)
                return ST_EVENT, n_steps, ts, ys, qs, t_ev, y_ev, nfev
            g_old = g_new
    return ST_DONE, n_steps, ts, ys, qs, t_ev, y_ev, nfev
