"""Compiled kernels of the FlySight analysis: moving-window signals and the two-stage model.

Everything here is JIT-compiled by numba on first use and cached on disk (``cache=True``; see
:func:`chute.core.batch.ensure_cache_dir`, which :func:`load` calls before importing this module).

Signals
-------
:func:`smoothed_derivative` and :func:`moving_median` do, sample by sample in compiled code, what
:mod:`chute.flysight.signals` documents: the slope of a least-squares line, and the median, over
a time window about each sample. The arithmetic is the two-pass one of the NumPy originals (mean
first, then the centred sums), so a NaN in a window gives NaN for that window only, as before.

Two-stage model
---------------
:func:`two_stage_many` evaluates the model the FlySight fit compares with the data
(:mod:`chute.flysight.fit`): the speed ``v_ff`` before line stretch, early pressurization under
Sigma0 for ``t_ep`` (the closed form behind Eq. 8), the IPM slider descent (Eqs. 1 and 6) from
Eq. 8's v0 until ``Sigma = Sigma_f``, then a fall under Sigma_f (closed form), at the data's own
sample times, for several parameter sets in one call (the columns of a finite-difference
Jacobian). The slider descent is integrated by a Taylor-series method of order :data:`ORDER`
whose coefficients follow exactly from the polynomial right-hand side::

    v' = g - c Sigma v^2,   Sigma' = s,   s' = K v^2      (c = rho / (2 m), g = W / m)

(two Cauchy products: ``w = v^2`` and ``p = Sigma w``); the step is chosen from the last two
coefficients (Jorba and Zou's rule) for a local error below :data:`TOL` relative to the state,
and each step's polynomial is the dense output at the query times inside it. The end of slider
descent is the root of ``Sigma(s) = Sigma_f`` on the step's polynomial (Sigma rises
monotonically: ``s >= 0``). Verified against :func:`chute.core.solve.solve_ipm` at rtol 1e-10
(tests/flysight/test_kernels.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: Order of the Taylor polynomial of each step.
ORDER = 20
#: Local error target of a step, relative to the state (v, Sigma_f).
TOL = 1e-14
#: Step budget of one slider descent; a run still going after it fails (status 3).
MAX_STEPS = 20000
#: Time bound of one slider descent [s]; a run still going after it fails (status 1).
T_MAX = 600.0

STATUS_OK = 0
STATUS_NOT_REACHED = 1
STATUS_INVALID = 2
STATUS_FAILED = 3


@njit(cache=True)
def _smoothed_derivative(t, y, lo, hi, out):
    n = t.size
    for i in range(n):
        a = min(lo[i], max(i - 1, 0))
        b = max(hi[i], min(i + 2, n))
        m = b - a
        ti = t[i]
        st = 0.0
        sy = 0.0
        for j in range(a, b):
            st += t[j] - ti
            sy += y[j]
        tm = st / m
        ym = sy / m
        num = 0.0
        den = 0.0
        for j in range(a, b):
            d = (t[j] - ti) - tm
            den += d * d
            num += d * (y[j] - ym)
        out[i] = num / den if den > 0 else np.nan


@njit(cache=True)
def _moving_median(y, lo, hi, out):
    n = y.size
    buf = np.empty(n)
    for i in range(n):
        a, b = lo[i], hi[i]
        m = b - a
        bad = m <= 0
        for j in range(a, b):
            v = y[j]
            if v != v:
                bad = True
                break
            buf[j - a] = v
        if bad:
            out[i] = np.nan
            continue
        s = np.sort(buf[:m])
        out[i] = s[(m - 1) // 2] if m % 2 else 0.5 * (s[m // 2 - 1] + s[m // 2])


def smoothed_derivative(t: np.ndarray, y: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Slope of the least-squares line through ``[min(lo_i, i-1), max(hi_i, i+2))`` [unit/s]."""
    out = np.empty(t.size)
    _smoothed_derivative(t, y, lo, hi, out)
    return out


def moving_median(y: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Median of ``y[lo_i:hi_i]`` for each i (NaN if the window holds a NaN) [unit of y]."""
    out = np.empty(y.size)
    _moving_median(y, lo, hi, out)
    return out


# --- the two-stage model ---------------------------------------------------------------------


@njit(cache=True)
def _coefficients(v0, s0, d0, g, c, k, cv, cs, cd, w, p):
    """Taylor coefficients (orders 0..ORDER) of v, Sigma, dSigma/dt at a point."""
    cv[0], cs[0], cd[0] = v0, s0, d0
    for n in range(ORDER):
        acc = 0.0
        for j in range(n + 1):
            acc += cv[j] * cv[n - j]
        w[n] = acc
        acc = 0.0
        for j in range(n + 1):
            acc += cs[j] * w[n - j]
        p[n] = acc
        inv = 1.0 / (n + 1)
        cv[n + 1] = ((g if n == 0 else 0.0) - c * p[n]) * inv
        cs[n + 1] = cd[n] * inv
        cd[n + 1] = k * w[n] * inv


@njit(cache=True)
def _horner(cf, h):
    s = cf[ORDER]
    for n in range(ORDER - 1, -1, -1):
        s = s * h + cf[n]
    return s


@njit(cache=True)
def _horner_d(cf, h):
    """Value and derivative of the polynomial at h."""
    s = cf[ORDER]
    d = 0.0
    for n in range(ORDER - 1, -1, -1):
        d = d * h + s
        s = s * h + cf[n]
    return s, d


@njit(cache=True)
def _step_size(cv, cs, cd, v_scale, s_scale):
    """Jorba-Zou step: the last two coefficients of each series below TOL x its scale."""
    h = math.inf
    for n in (ORDER - 1, ORDER):
        a = abs(cv[n])
        if a > 0.0:
            h = min(h, (TOL * v_scale / a) ** (1.0 / n))
        a = abs(cs[n])
        if a > 0.0:
            h = min(h, (TOL * s_scale / a) ** (1.0 / n))
    return h * math.exp(-0.7 / (ORDER - 1))


@njit(cache=True)
def _ep_speed(t, v_ff, v_t, g):
    a = (v_ff - v_t) / (v_ff + v_t)
    e = math.exp(-2.0 * g * t / v_t)
    return v_t * (1.0 + a * e) / (1.0 - a * e)


@njit(cache=True)
def _segment(v, sg, ds, g, c, k, sigma_stop, duration, tq, q, t0, s_scale, out_v, out_s, work):
    """Integrate (v, Sigma, dSigma/dt) from query-clock time ``t0`` until Sigma reaches
    ``sigma_stop`` (``duration < 0``) or for ``duration`` [s], writing the dense output at the
    queries ``tq[q:]`` inside. Returns ``(v, Sigma, dSigma/dt, elapsed, q, steps, status)``."""
    cv, cs, cd, w, p = work[0], work[1], work[2], work[3, :ORDER], work[4, :ORDER]
    nq = tq.size
    tau = 0.0
    steps = 0
    done = duration == 0.0
    while not done:
        if steps >= MAX_STEPS:
            return v, sg, ds, tau, q, steps, STATUS_FAILED
        if tau > T_MAX:
            return v, sg, ds, tau, q, steps, STATUS_NOT_REACHED
        steps += 1
        _coefficients(v, sg, ds, g, c, k, cv, cs, cd, w, p)
        h = _step_size(cv, cs, cd, abs(v), s_scale)
        if not (h > 0.0):
            return v, sg, ds, tau, q, steps, STATUS_FAILED
        h = min(h, T_MAX)
        if duration > 0.0:
            if tau + h >= duration:
                h = duration - tau
                done = True
        else:
            s_end = _horner(cs, h)
            if s_end >= sigma_stop:
                # root of Sigma(s) = sigma_stop in (0, h]: bracketed Newton (Sigma rises
                # monotonically)
                lo_, hi_ = 0.0, h
                x = h * (sigma_stop - sg) / (s_end - sg) if s_end > sg else h
                for _ in range(60):
                    f, df = _horner_d(cs, x)
                    f -= sigma_stop
                    if f > 0.0:
                        hi_ = x
                    else:
                        lo_ = x
                    xn = x - f / df if df > 0.0 else 0.5 * (lo_ + hi_)
                    if not (lo_ <= xn <= hi_):
                        xn = 0.5 * (lo_ + hi_)
                    if abs(xn - x) <= 1e-15 * max(xn, 1e-300):
                        x = xn
                        break
                    x = xn
                h = x
                done = True
        # dense output at the queries inside this step
        while q < nq and (tq[q] - t0) - tau <= h:
            x = (tq[q] - t0) - tau
            if x < 0.0:
                x = 0.0
            out_v[q] = _horner(cv, x)
            out_s[q] = _horner(cs, x)
            q += 1
        v_new = _horner(cv, h)
        s_new = sigma_stop if (done and duration < 0.0) else _horner(cs, h)
        d_new = _horner(cd, h)
        v, sg, ds = v_new, s_new, d_new
        tau += h
    return v, sg, ds, tau, q, steps, STATUS_OK


@njit(cache=True)
def _two_stage(
    tq, t_ls, t_ep, k, v_ff, weight, mass, rho, sigma0, sigma_f, sigma_sd, sigma_ls, out_v, out_s,
    info,
):  # fmt: skip
    """One model history at the sorted times ``tq - t_ls``; returns a status code.

    Early pressurization is at ``sigma0`` (closed form, Eq. 8) when ``sigma_ls <= 0``, else its
    drag area grows linearly from ``sigma_ls`` at line stretch to ``sigma_sd`` at its end
    (integrated); slider descent starts from ``sigma_sd``, at rest after a constant Sigma0 (the
    paper's IPM) or growing at the ramp's rate (the drag area's rate continuous; at rest after a
    shrinking ramp).

    ``info`` receives (v0, t_f, v_f, steps): the speed at the start of slider descent, its
    duration [s], the speed at its end [m/s] and the number of Taylor steps.
    """
    nq = tq.size
    g = weight / mass
    c = rho / (2.0 * mass)
    ramp = sigma_ls > 0.0
    if not (
        v_ff > 0.0 and t_ep >= 0.0 and k >= 0.0 and sigma0 > 0.0 and sigma_sd > 0.0
        and sigma_f > sigma_sd and (not ramp or sigma_ls < sigma_f)
        and weight > 0.0 and mass > 0.0 and rho > 0.0 and math.isfinite(t_ls + t_ep + k + v_ff)
    ):  # fmt: skip
        return STATUS_INVALID
    work = np.empty((5, ORDER + 1))
    q = 0
    steps = 0
    rate = 0.0
    if ramp:
        while q < nq and tq[q] - t_ls < 0.0:
            out_v[q] = v_ff
            out_s[q] = sigma_ls
            q += 1
        rate = (sigma_sd - sigma_ls) / t_ep if t_ep > 0.0 else 0.0
        v0, _, _, _, q, steps, status = _segment(
            v_ff, sigma_ls, rate, g, c, 0.0, -1.0, t_ep, tq, q, t_ls, sigma_f, out_v, out_s, work
        )
        if status != STATUS_OK:
            info[3] = steps
            return status
    else:
        v_t0 = math.sqrt(2.0 * weight / (rho * sigma0))
        v0 = _ep_speed(t_ep, v_ff, v_t0, g)
        # before line stretch, and early pressurization
        while q < nq and tq[q] - t_ls < t_ep:
            tr = tq[q] - t_ls
            out_v[q] = v_ff if tr < 0.0 else _ep_speed(tr, v_ff, v_t0, g)
            out_s[q] = sigma0
            q += 1
    info[0] = v0
    t_sd = t_ls + t_ep  # start of slider descent on the query clock
    v, _, _, tau, q, n_sd, status = _segment(
        v0,
        sigma_sd,
        max(rate, 0.0),
        g,
        c,
        k,
        sigma_f,
        -1.0,
        tq,
        q,
        t_sd,
        sigma_f,
        out_v,
        out_s,
        work,
    )
    steps += n_sd
    info[3] = steps
    if status != STATUS_OK:
        return status
    info[1] = tau
    info[2] = v
    # after slider descent: a fall under Sigma_f from v_f
    v_tf = math.sqrt(2.0 * weight / (rho * sigma_f))
    t_end = t_sd + tau
    while q < nq:
        out_v[q] = _ep_speed(max(tq[q] - t_end, 0.0), v, v_tf, g)
        out_s[q] = sigma_f
        q += 1
    return STATUS_OK


@njit(cache=True)
def _two_stage_many(
    tq, t_ls, t_ep, k, v_ff, weight, mass, rho, sigma0, sigma_f, sigma_sd, sigma_ls, out_v, out_s,
    info, status,
):  # fmt: skip
    for j in range(t_ls.size):
        status[j] = _two_stage(
            tq, t_ls[j], t_ep[j], k[j], v_ff, weight, mass, rho, sigma0, sigma_f, sigma_sd,
            sigma_ls, out_v[j], out_s[j], info[j],
        )  # fmt: skip


def two_stage_many(
    tq, t_ls, t_ep, k, v_ff, weight, mass, rho, sigma0, sigma_f, sigma_sd=None, sigma_ls=None
):
    """The two-stage model at the sorted times ``tq`` for each parameter set.

    Parameters
    ----------
    tq : ndarray  Sorted query times (e.g. UTC POSIX) [s].
    t_ls, t_ep, k : ndarray  Per parameter set: line stretch on the clock of ``tq`` [s], the
        early-pressurization time [s] and K [-].
    v_ff, weight, mass, rho, sigma0, sigma_f : float  Speed at line stretch [m/s], W [N],
        m [kg], density [kg/m^3], Sigma0 and Sigma_f [m^2].
    sigma_sd : float, optional  Drag area at the start of slider descent [m^2] (default
        Sigma0: the paper's IPM; a measured plateau's drag area at its end otherwise).
    sigma_ls : float, optional  Drag area at line stretch [m^2]: early pressurization's drag
        area then grows linearly to ``sigma_sd`` (integrated); default None, a constant Sigma0
        (Eq. 8's closed form).

    Returns
    -------
    v, sigma : ndarray (n_sets, n_q)  Speed [m/s] and drag area [m^2] (Sigma0 before t_ls).
    info : ndarray (n_sets, 4)  v0 [m/s], slider-descent time t_f [s], v_f [m/s], steps.
    status : ndarray of int8 (n_sets,)  0 ok, 1 Sigma_f not reached, 2 invalid, 3 failure.
    """
    tq = np.ascontiguousarray(tq, dtype=np.float64)
    t_ls = np.atleast_1d(np.asarray(t_ls, dtype=np.float64))
    n = t_ls.size
    t_ep = np.broadcast_to(np.asarray(t_ep, dtype=np.float64), (n,)).copy()
    k = np.broadcast_to(np.asarray(k, dtype=np.float64), (n,)).copy()
    out_v = np.full((n, tq.size), np.nan)
    out_s = np.full((n, tq.size), np.nan)
    info = np.full((n, 4), np.nan)
    status = np.empty(n, dtype=np.int8)
    _two_stage_many(
        tq, t_ls, t_ep, k, float(v_ff), float(weight), float(mass), float(rho), float(sigma0),
        float(sigma_f), float(sigma0 if sigma_sd is None else sigma_sd),
        -1.0 if sigma_ls is None else float(sigma_ls), out_v, out_s, info, status,
    )  # fmt: skip
    return out_v, out_s, info, status
