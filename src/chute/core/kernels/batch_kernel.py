"""Numba kernel of the batch IPM solver: a Taylor-series integrator of the reduced IPM.

The reduced dimensionless IPM (see :mod:`chute.core.ipm`)::

    V' = 1 - X V^2,    X' = D,    D' = R_p V^2,    A = X V^2 - 1 = a/g,

from ``V = 1, X = Z0, D = 0`` until ``X = X_f = Z0 Sigma_f / Sigma0``, is polynomial, so its
Taylor coefficients at any point follow exactly from two Cauchy products (``W = V^2`` and
``P = X W``)::

    v[k+1] = (delta_k0 - p[k]) / (k+1),  x[k+1] = d[k] / (k+1),  d[k+1] = R_p w[k] / (k+1).

Each step computes the coefficients up to order :data:`ORDER` and takes the step
``h = STEP_FACTOR * rho``, with ``rho`` the radius of convergence estimated from the 8th and
16th coefficients of V (``|v_k / V|^(-1/k)``, the smaller of the two; the roots are square roots
so that the step selection vectorizes), then shrunk if the last three terms of V's series at h
exceed :data:`TOL` relative to V (consecutive coefficients cannot all be small when complex
singularities make them oscillate, which fooled the two-coefficient estimate for some Z0).
Events are located on the step's polynomial by safeguarded Halley iterations, not on a grid:

- the end of slider descent, ``X(s) = X_f`` (the step is cut there);
- the local maxima of the deceleration: ``A = P - 1``, so ``dA/dtau`` is the series ``P'``,
  whose + to - sign changes are root-found.

The peak is, as in :func:`chute.core.solve.solve_ipm`, the largest of ``A(0) = Z0 - 1``, every
interior local maximum and ``A(tau_f)``.

The distance fallen, ``Z = int_0^tau V dtau`` (``Z' = V``, ``Z(0) = 0``), is carried as one
more Taylor series, ``z[k+1] = v[k] / (k+1)``: it feeds nothing back, so it is the integral of
V's polynomial over each step (one Horner evaluation), and at the end event the integral up to
the root. The dimensional distance of slider descent is ``v0^2 / g * Z(tau_f)`` [m]
(``t = tau v0 / g``, ``v = V v0``). Its truncation error is below V's (the dropped term is
``v[16] h^17 / 17``), so it has the relative accuracy of the solve, not of a second integrator.

Layout for speed: a worker integrates :data:`LANES` designs at once. Everything lives in one
1-D buffer of rows of LANES values (row offsets are compile-time constants, so the compiler
sees that rows never overlap), and the step is the recurrence unrolled on scalars (generated
code, orders 0..16), so the loop over lanes vectorizes (SIMD across designs). A lane that
finishes is refilled at once with the next design of its chunk, so lanes never wait for the
slowest design of a group. Chunks run in parallel threads (``prange``).

The kernel is compiled with ``cache=True`` (machine code stored on disk; see
:func:`chute.core.batch.ensure_cache_dir`). Floating point: FMA contraction only, no
reassociation, so the arithmetic of a design is fixed by the source order and the results are
bit-identical whatever the entry point (parallel, serial, a Dask worker) on a given CPU; the
long sums of the recurrence are written as four interleaved multiply-add chains to keep the
dependency chains short without reassociation. The body of :func:`_step_all` is that
recurrence written out mechanically for orders 0..16 (then the step size, the guard, the
Horner evaluations at h and the event flags).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from chute.core.constants import G0

#: Order of the Taylor polynomial of each step (16: the 1/16 root is four square roots).
ORDER = 16
#: Local error target of a step, relative to V.
TOL = 1e-10
#: Step as a fraction of the estimated radius of convergence: TOL**(1/ORDER).
STEP_FACTOR = TOL ** (1.0 / ORDER)
#: Designs integrated together by one worker (the length of the vectorized loop).
LANES = 16
#: Step budget per design; a design still running after it is flagged STATUS_FAILED.
MAX_STEPS = 20000
#: Designs per parallel task.
CHUNK = 4096

STATUS_OK = 0
STATUS_NOT_REACHED = 1
STATUS_INVALID = 2
STATUS_FAILED = 3

LOC_START = 0
LOC_INTERIOR = 1
LOC_END = 2

# FMA contraction only: deterministic results (no reassociation), NaN/inf semantics kept
_FM = {"contract"}

# offsets of the rows of the work buffer (each row holds LANES values)
_V, _X, _D, _R, _TAU, _TB, _H, _VN, _XN, _DN, _GN = (n * LANES for n in range(11))
_XF, _POS, _AMAX, _TMAX, _NS, _EV = (n * LANES for n in range(11, 17))
_Z, _ZN = 17 * LANES, 18 * LANES  # distance Z = int V dtau at the step start and end
_CV = 19 * LANES  # ORDER + 1 rows of Taylor coefficients of V
_CX = _CV + (ORDER + 1) * LANES  # ... of X
_CP = _CX + (ORDER + 1) * LANES  # ... of P = X V^2
_BUF = _CP + (ORDER + 1) * LANES


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _poly(b, off, lane, h):
    """Value at h of the polynomial whose coefficients are rows off.. of the buffer (Horner)."""
    s = b[off + ORDER * LANES + lane]
    for k in range(ORDER - 1, -1, -1):
        s = s * h + b[off + k * LANES + lane]
    return s


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _integral(b, off, lane, h):
    """Integral over [0, h] of the polynomial of rows off.. of the buffer (Horner)."""
    s = b[off + ORDER * LANES + lane] * (1.0 / (ORDER + 1))
    for k in range(ORDER - 1, -1, -1):
        s = s * h + b[off + k * LANES + lane] * (1.0 / (k + 1))
    return s * h


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _derivs(b, off, lane, s):
    """Value and first three derivatives at s of the polynomial of rows off.. of the buffer.

    The four Horner recurrences are independent within an iteration (they use the previous
    values), so they run in parallel in the pipeline.
    """
    f = b[off + ORDER * LANES + lane]
    d1 = 0.0
    d2 = 0.0
    d3 = 0.0
    for k in range(ORDER - 1, -1, -1):
        d3 = d3 * s + d2
        d2 = d2 * s + d1
        d1 = d1 * s + f
        f = f * s + b[off + k * LANES + lane]
    return f, d1, 2.0 * d2, 6.0 * d3


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _first_guess(c0, c1, c2, h, fallback):
    """Smallest root in (0, h) of c0 + c1 s + c2 s^2 (the function's first Taylor terms), or
    ``fallback`` if there is none: a good start even for a root much smaller than the step."""
    if c2 == 0.0:
        s = -c0 / c1 if c1 != 0.0 else fallback
        return s if 0.0 < s < h else fallback
    disc = c1 * c1 - 4.0 * c2 * c0
    if disc < 0.0:
        return fallback
    q = -0.5 * (c1 + math.copysign(math.sqrt(disc), c1))
    best = fallback
    for s in (q / c2, c0 / q if q != 0.0 else -1.0):
        if 0.0 < s < h and (best == fallback or s < best):
            best = s
    return best


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _root(b, off, lane, deriv, target, f_lo, f_hi, h):
    """Root in [0, h] of ``F(s) - target`` where F(0) - target = f_lo and F(h) - target = f_hi
    have opposite signs; F is the polynomial of rows off.. (deriv=0) or its derivative (deriv=1).

    Halley iterations (cubic convergence) from the root of the local quadratic (else the
    secant), kept inside the shrinking bracket (bisection otherwise); stops when the update is
    below 1e-5 of the root, the remaining error being of the order of its cube. Returns the root
    and the value of the polynomial itself there (to second order in the last update).
    """
    lo, hi = 0.0, h
    rising = f_hi > f_lo
    c = off + deriv * LANES + lane  # the Taylor coefficients of F are k!/(k-deriv)! times rows
    c0 = f_lo
    c1 = (1.0 + deriv) * b[c + LANES]
    c2 = (1.0 + 2.0 * deriv) * b[c + 2 * LANES]
    s = _first_guess(c0, c1, c2, h, h * f_lo / (f_lo - f_hi))
    for _ in range(100):
        p0, p1, p2, p3 = _derivs(b, off, lane, s)
        if deriv == 0:
            f, df, ddf = p0 - target, p1, p2
        else:
            f, df, ddf = p1 - target, p2, p3
        if f == 0.0:
            return s, p0
        if (f < 0.0) == rising:
            lo = s
        else:
            hi = s
        den = 2.0 * df * df - f * ddf
        s_new = s - 2.0 * f * df / den if den != 0.0 else 0.5 * (lo + hi)
        if not (lo <= s_new <= hi):
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) <= 1e-5 * s_new or hi - lo <= 1e-15 * hi:
            return s_new, p0 + p1 * (s_new - s)
        s = s_new
    return s, _poly(b, off, lane, s)


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _peak(b, lane, h, g_end):
    """Interior local maximum of A in [0, h] of this step as (found, s, A(s))."""
    if b[_POS + lane] <= 0.0:  # P' was not positive at the step start
        return False, 0.0, 0.0
    if b[_CP + LANES + lane] <= 0.0:  # the + to - crossing fell on the step boundary
        return True, 0.0, b[_CP + lane] - 1.0
    if g_end <= 0.0:
        s, p = _root(b, _CP, lane, 1, 0.0, b[_CP + LANES + lane], g_end, h)
        return True, s, p - 1.0
    return False, 0.0, 0.0


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _step_all(b):
    """One Taylor step for every lane: coefficients, step size, state at the step end.

    Reads rows V, X, D, R, TAU, TB; writes the coefficient rows and H, VN, XN, DN and GN
    (dA/dtau at the step end). The body is the recurrence unrolled on scalars (generated).
    """
    for j in range(LANES):
        v0 = b[_V + j]
        x0 = b[_X + j]
        d0 = b[_D + j]
        r = b[_R + j]
        # fmt: off
        w0 = v0 * v0
        p0 = x0 * w0
        v1 = 1.0 - p0
        x1 = d0
        d1 = r * w0
        tv0 = 2.0 * v0
        w1 = tv0 * v1
        p1 = x0 * w1 + (x1 * w0)
        v2 = -p1 * 0.5
        x2 = d1 * 0.5
        d2 = r * w1 * 0.5
        w2 = tv0 * v2 + v1 * v1
        p2 = x0 * w2 + (x2 * w0 + x1 * w1)
        v3 = -p2 * 0.3333333333333333
        x3 = d2 * 0.3333333333333333
        d3 = r * w2 * 0.3333333333333333
        w3 = tv0 * v3 + 2.0 * v1 * v2
        p3 = x0 * w3 + (x3 * w0 + (x2 * w1 + x1 * w2))
        v4 = -p3 * 0.25
        x4 = d3 * 0.25
        d4 = r * w3 * 0.25
        w4 = tv0 * v4 + (2.0 * v1 * v3 + v2 * v2)
        p4 = x0 * w4 + (x4 * w0 + ((x3 * w1 + x2 * w2) + x1 * w3))
        v5 = -p4 * 0.2
        x5 = d4 * 0.2
        d5 = r * w4 * 0.2
        w5 = tv0 * v5 + 2.0 * (v2 * v3 + v1 * v4)
        p5 = x0 * w5 + (x5 * w0 + ((x3 * w2 + x4 * w1) + (x2 * w3 + x1 * w4)))
        v6 = -p5 * 0.16666666666666666
        x6 = d5 * 0.16666666666666666
        d6 = r * w5 * 0.16666666666666666
        w6 = tv0 * v6 + (2.0 * (v2 * v4 + v1 * v5) + v3 * v3)
        p6 = x0 * w6 + (x6 * w0 + (((x4 * w2 + x1 * w5) + x3 * w3) + (x5 * w1 + x2 * w4)))
        v7 = -p6 * 0.14285714285714285
        x7 = d6 * 0.14285714285714285
        d7 = r * w6 * 0.14285714285714285
        w7 = tv0 * v7 + 2.0 * ((v3 * v4 + v2 * v5) + v1 * v6)
        p7 = x0 * w7 + (x7 * w0 + (((x4 * w3 + x2 * w5) + (x5 * w2 + x1 * w6)) + (x3 * w4 + x6 * w1)))
        v8 = -p7 * 0.125
        x8 = d7 * 0.125
        d8 = r * w7 * 0.125
        w8 = tv0 * v8 + (2.0 * ((v3 * v5 + v2 * v6) + v1 * v7) + v4 * v4)
        p8 = x0 * w8 + (x8 * w0 + (((x5 * w3 + x7 * w1) + (x4 * w4 + x2 * w6)) + ((x6 * w2 + x1 * w7) + x3 * w5)))
        v9 = -p8 * 0.1111111111111111
        x9 = d8 * 0.1111111111111111
        d9 = r * w8 * 0.1111111111111111
        w9 = tv0 * v9 + 2.0 * ((v4 * v5 + v3 * v6) + (v2 * v7 + v1 * v8))
        p9 = x0 * w9 + (x9 * w0 + (((x5 * w4 + x3 * w6) + (x6 * w3 + x8 * w1)) + ((x4 * w5 + x2 * w7) + (x7 * w2 + x1 * w8))))
        v10 = -p9 * 0.1
        x10 = d9 * 0.1
        d10 = r * w9 * 0.1
        w10 = tv0 * v10 + (2.0 * ((v4 * v6 + v3 * v7) + (v2 * v8 + v1 * v9)) + v5 * v5)
        p10 = x0 * w10 + (x10 * w0 + ((((x6 * w4 + x8 * w2) + x1 * w9) + (x5 * w5 + x3 * w7)) + ((x7 * w3 + x9 * w1) + (x4 * w6 + x2 * w8))))
        v11 = -p10 * 0.09090909090909091
        x11 = d10 * 0.09090909090909091
        d11 = r * w10 * 0.09090909090909091
        w11 = tv0 * v11 + 2.0 * (((v5 * v6 + v1 * v10) + v4 * v7) + (v3 * v8 + v2 * v9))
        p11 = x0 * w11 + (x11 * w0 + ((((x6 * w5 + x4 * w7) + x2 * w9) + ((x7 * w4 + x9 * w2) + x1 * w10)) + ((x5 * w6 + x3 * w8) + (x8 * w3 + x10 * w1))))
        v12 = -p11 * 0.08333333333333333
        x12 = d11 * 0.08333333333333333
        d12 = r * w11 * 0.08333333333333333
        w12 = tv0 * v12 + (2.0 * (((v5 * v7 + v1 * v11) + v4 * v8) + (v3 * v9 + v2 * v10)) + v6 * v6)
        p12 = x0 * w12 + (x12 * w0 + ((((x7 * w5 + x9 * w3) + x11 * w1) + ((x6 * w6 + x4 * w8) + x2 * w10)) + (((x8 * w4 + x10 * w2) + x1 * w11) + (x5 * w7 + x3 * w9))))
        v13 = -p12 * 0.07692307692307693
        x13 = d12 * 0.07692307692307693
        d13 = r * w12 * 0.07692307692307693
        w13 = tv0 * v13 + 2.0 * (((v6 * v7 + v2 * v11) + (v5 * v8 + v1 * v12)) + (v4 * v9 + v3 * v10))
        p13 = x0 * w13 + (x13 * w0 + ((((x7 * w6 + x5 * w8) + x3 * w10) + ((x8 * w5 + x10 * w3) + x12 * w1)) + (((x6 * w7 + x4 * w9) + x2 * w11) + ((x9 * w4 + x11 * w2) + x1 * w12))))
        v14 = -p13 * 0.07142857142857142
        x14 = d13 * 0.07142857142857142
        d14 = r * w13 * 0.07142857142857142
        w14 = tv0 * v14 + (2.0 * (((v6 * v8 + v2 * v12) + (v5 * v9 + v1 * v13)) + (v4 * v10 + v3 * v11)) + v7 * v7)
        p14 = x0 * w14 + (x14 * w0 + (((((x8 * w6 + x10 * w4) + x12 * w2) + x1 * w13) + ((x7 * w7 + x5 * w9) + x3 * w11)) + (((x9 * w5 + x11 * w3) + x13 * w1) + ((x6 * w8 + x4 * w10) + x2 * w12))))
        v15 = -p14 * 0.06666666666666667
        x15 = d14 * 0.06666666666666667
        d15 = r * w14 * 0.06666666666666667
        w15 = tv0 * v15 + 2.0 * (((v7 * v8 + v3 * v12) + (v6 * v9 + v2 * v13)) + ((v5 * v10 + v1 * v14) + v4 * v11))
        p15 = x0 * w15 + (x15 * w0 + (((((x8 * w7 + x6 * w9) + x4 * w11) + x2 * w13) + (((x9 * w6 + x11 * w4) + x13 * w2) + x1 * w14)) + (((x7 * w8 + x5 * w10) + x3 * w12) + ((x10 * w5 + x12 * w3) + x14 * w1))))
        v16 = -p15 * 0.0625
        x16 = d15 * 0.0625
        d16 = r * w15 * 0.0625
        w16 = tv0 * v16 + (2.0 * (((v7 * v9 + v3 * v13) + (v6 * v10 + v2 * v14)) + ((v5 * v11 + v1 * v15) + v4 * v12)) + v8 * v8)
        p16 = x0 * w16 + (x16 * w0 + (((((x9 * w7 + x11 * w5) + x13 * w3) + x15 * w1) + (((x8 * w8 + x6 * w10) + x4 * w12) + x2 * w14)) + ((((x10 * w6 + x12 * w4) + x14 * w2) + x1 * w15) + ((x7 * w9 + x5 * w11) + x3 * w13))))
        b[_CV + j], b[_CX + j], b[_CP + j] = v0, x0, p0
        b[_CV + 1 * LANES + j], b[_CX + 1 * LANES + j], b[_CP + 1 * LANES + j] = v1, x1, p1
        b[_CV + 2 * LANES + j], b[_CX + 2 * LANES + j], b[_CP + 2 * LANES + j] = v2, x2, p2
        b[_CV + 3 * LANES + j], b[_CX + 3 * LANES + j], b[_CP + 3 * LANES + j] = v3, x3, p3
        b[_CV + 4 * LANES + j], b[_CX + 4 * LANES + j], b[_CP + 4 * LANES + j] = v4, x4, p4
        b[_CV + 5 * LANES + j], b[_CX + 5 * LANES + j], b[_CP + 5 * LANES + j] = v5, x5, p5
        b[_CV + 6 * LANES + j], b[_CX + 6 * LANES + j], b[_CP + 6 * LANES + j] = v6, x6, p6
        b[_CV + 7 * LANES + j], b[_CX + 7 * LANES + j], b[_CP + 7 * LANES + j] = v7, x7, p7
        b[_CV + 8 * LANES + j], b[_CX + 8 * LANES + j], b[_CP + 8 * LANES + j] = v8, x8, p8
        b[_CV + 9 * LANES + j], b[_CX + 9 * LANES + j], b[_CP + 9 * LANES + j] = v9, x9, p9
        b[_CV + 10 * LANES + j], b[_CX + 10 * LANES + j], b[_CP + 10 * LANES + j] = v10, x10, p10
        b[_CV + 11 * LANES + j], b[_CX + 11 * LANES + j], b[_CP + 11 * LANES + j] = v11, x11, p11
        b[_CV + 12 * LANES + j], b[_CX + 12 * LANES + j], b[_CP + 12 * LANES + j] = v12, x12, p12
        b[_CV + 13 * LANES + j], b[_CX + 13 * LANES + j], b[_CP + 13 * LANES + j] = v13, x13, p13
        b[_CV + 14 * LANES + j], b[_CX + 14 * LANES + j], b[_CP + 14 * LANES + j] = v14, x14, p14
        b[_CV + 15 * LANES + j], b[_CX + 15 * LANES + j], b[_CP + 15 * LANES + j] = v15, x15, p15
        b[_CV + 16 * LANES + j], b[_CX + 16 * LANES + j], b[_CP + 16 * LANES + j] = v16, x16, p16
        # fmt: on
        # step: STEP_FACTOR times the radius of convergence estimated from |v8/V|, |v16/V|
        iv = 1.0 / v0
        q16 = math.sqrt(math.sqrt(math.sqrt(math.sqrt(abs(v16) * iv))))
        q8 = math.sqrt(math.sqrt(math.sqrt(abs(v8) * iv)))
        h = STEP_FACTOR / max(q16, q8, 1e-300)
        # guard: the last three terms at that step, which cannot all be small when the coefficients
        # oscillate (complex singularities), must stay below TOL; else shrink h accordingly
        h2 = h * h
        h4 = h2 * h2
        h8 = h4 * h4
        h14 = h8 * h4 * h2
        err = (abs(v14) + (abs(v15) + abs(v16) * h) * h) * h14 * iv
        shrink = math.sqrt(math.sqrt(math.sqrt(math.sqrt(TOL / err)))) if err > TOL else 1.0
        h = h * shrink
        h = min(h, b[_TB + j] - b[_TAU + j])
        # fmt: off
        vn = (((((((((((((((v16 * h + v15) * h + v14) * h + v13) * h + v12) * h + v11) * h + v10) * h + v9) * h + v8) * h + v7) * h + v6) * h + v5) * h + v4) * h + v3) * h + v2) * h + v1) * h + v0
        xn = (((((((((((((((x16 * h + x15) * h + x14) * h + x13) * h + x12) * h + x11) * h + x10) * h + x9) * h + x8) * h + x7) * h + x6) * h + x5) * h + x4) * h + x3) * h + x2) * h + x1) * h + x0
        dn = (((((((((((((((d16 * h + d15) * h + d14) * h + d13) * h + d12) * h + d11) * h + d10) * h + d9) * h + d8) * h + d7) * h + d6) * h + d5) * h + d4) * h + d3) * h + d2) * h + d1) * h + d0
        b[_VN + j] = vn
        b[_XN + j] = xn
        b[_DN + j] = dn
        gn = ((((((((((((((16.0 * p16 * h + 15.0 * p15) * h + 14.0 * p14) * h + 13.0 * p13) * h + 12.0 * p12) * h + 11.0 * p11) * h + 10.0 * p10) * h + 9.0 * p9) * h + 8.0 * p8) * h + 7.0 * p7) * h + 6.0 * p6) * h + 5.0 * p5) * h + 4.0 * p4) * h + 3.0 * p3) * h + 2.0 * p2) * h + 1.0 * p1
        # fmt: on
        b[_H + j] = h
        b[_GN + j] = gn
        tau = b[_TAU + j]
        pos = b[_POS + j]
        n_steps = b[_NS + j] + 1.0
        b[_NS + j] = n_steps
        # a lane with an event (end, local maximum, time bound, step budget) is finished by the
        # scalar loop; the others advance here
        event = (xn >= b[_XF + j]) | ((pos > 0.0) & ((gn <= 0.0) | (p1 <= 0.0)))
        event = event | (tau + h >= b[_TB + j]) | (n_steps >= MAX_STEPS)
        b[_EV + j] = 1.0 if event else 0.0
        b[_V + j] = v0 if event else vn
        b[_X + j] = x0 if event else xn
        b[_D + j] = d0 if event else dn
        b[_TAU + j] = tau if event else tau + h
        b[_POS + j] = pos if event else (1.0 if gn > 0.0 else 0.0)


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _step_all_z(b):
    """:func:`_step_all` plus the distance: also reads row Z and writes ZN (and Z).

    A separate function, not a flag, so that the solve without the distance keeps its
    vectorized body (and its speed) unchanged.
    """
    for j in range(LANES):
        v0 = b[_V + j]
        x0 = b[_X + j]
        d0 = b[_D + j]
        r = b[_R + j]
        # fmt: off
        w0 = v0 * v0
        p0 = x0 * w0
        v1 = 1.0 - p0
        x1 = d0
        d1 = r * w0
        tv0 = 2.0 * v0
        w1 = tv0 * v1
        p1 = x0 * w1 + (x1 * w0)
        v2 = -p1 * 0.5
        x2 = d1 * 0.5
        d2 = r * w1 * 0.5
        w2 = tv0 * v2 + v1 * v1
        p2 = x0 * w2 + (x2 * w0 + x1 * w1)
        v3 = -p2 * 0.3333333333333333
        x3 = d2 * 0.3333333333333333
        d3 = r * w2 * 0.3333333333333333
        w3 = tv0 * v3 + 2.0 * v1 * v2
        p3 = x0 * w3 + (x3 * w0 + (x2 * w1 + x1 * w2))
        v4 = -p3 * 0.25
        x4 = d3 * 0.25
        d4 = r * w3 * 0.25
        w4 = tv0 * v4 + (2.0 * v1 * v3 + v2 * v2)
        p4 = x0 * w4 + (x4 * w0 + ((x3 * w1 + x2 * w2) + x1 * w3))
        v5 = -p4 * 0.2
        x5 = d4 * 0.2
        d5 = r * w4 * 0.2
        w5 = tv0 * v5 + 2.0 * (v2 * v3 + v1 * v4)
        p5 = x0 * w5 + (x5 * w0 + ((x3 * w2 + x4 * w1) + (x2 * w3 + x1 * w4)))
        v6 = -p5 * 0.16666666666666666
        x6 = d5 * 0.16666666666666666
        d6 = r * w5 * 0.16666666666666666
        w6 = tv0 * v6 + (2.0 * (v2 * v4 + v1 * v5) + v3 * v3)
        p6 = x0 * w6 + (x6 * w0 + (((x4 * w2 + x1 * w5) + x3 * w3) + (x5 * w1 + x2 * w4)))
        v7 = -p6 * 0.14285714285714285
        x7 = d6 * 0.14285714285714285
        d7 = r * w6 * 0.14285714285714285
        w7 = tv0 * v7 + 2.0 * ((v3 * v4 + v2 * v5) + v1 * v6)
        p7 = x0 * w7 + (x7 * w0 + (((x4 * w3 + x2 * w5) + (x5 * w2 + x1 * w6)) + (x3 * w4 + x6 * w1)))
        v8 = -p7 * 0.125
        x8 = d7 * 0.125
        d8 = r * w7 * 0.125
        w8 = tv0 * v8 + (2.0 * ((v3 * v5 + v2 * v6) + v1 * v7) + v4 * v4)
        p8 = x0 * w8 + (x8 * w0 + (((x5 * w3 + x7 * w1) + (x4 * w4 + x2 * w6)) + ((x6 * w2 + x1 * w7) + x3 * w5)))
        v9 = -p8 * 0.1111111111111111
        x9 = d8 * 0.1111111111111111
        d9 = r * w8 * 0.1111111111111111
        w9 = tv0 * v9 + 2.0 * ((v4 * v5 + v3 * v6) + (v2 * v7 + v1 * v8))
        p9 = x0 * w9 + (x9 * w0 + (((x5 * w4 + x3 * w6) + (x6 * w3 + x8 * w1)) + ((x4 * w5 + x2 * w7) + (x7 * w2 + x1 * w8))))
        v10 = -p9 * 0.1
        x10 = d9 * 0.1
        d10 = r * w9 * 0.1
        w10 = tv0 * v10 + (2.0 * ((v4 * v6 + v3 * v7) + (v2 * v8 + v1 * v9)) + v5 * v5)
        p10 = x0 * w10 + (x10 * w0 + ((((x6 * w4 + x8 * w2) + x1 * w9) + (x5 * w5 + x3 * w7)) + ((x7 * w3 + x9 * w1) + (x4 * w6 + x2 * w8))))
        v11 = -p10 * 0.09090909090909091
        x11 = d10 * 0.09090909090909091
        d11 = r * w10 * 0.09090909090909091
        w11 = tv0 * v11 + 2.0 * (((v5 * v6 + v1 * v10) + v4 * v7) + (v3 * v8 + v2 * v9))
        p11 = x0 * w11 + (x11 * w0 + ((((x6 * w5 + x4 * w7) + x2 * w9) + ((x7 * w4 + x9 * w2) + x1 * w10)) + ((x5 * w6 + x3 * w8) + (x8 * w3 + x10 * w1))))
        v12 = -p11 * 0.08333333333333333
        x12 = d11 * 0.08333333333333333
        d12 = r * w11 * 0.08333333333333333
        w12 = tv0 * v12 + (2.0 * (((v5 * v7 + v1 * v11) + v4 * v8) + (v3 * v9 + v2 * v10)) + v6 * v6)
        p12 = x0 * w12 + (x12 * w0 + ((((x7 * w5 + x9 * w3) + x11 * w1) + ((x6 * w6 + x4 * w8) + x2 * w10)) + (((x8 * w4 + x10 * w2) + x1 * w11) + (x5 * w7 + x3 * w9))))
        v13 = -p12 * 0.07692307692307693
        x13 = d12 * 0.07692307692307693
        d13 = r * w12 * 0.07692307692307693
        w13 = tv0 * v13 + 2.0 * (((v6 * v7 + v2 * v11) + (v5 * v8 + v1 * v12)) + (v4 * v9 + v3 * v10))
        p13 = x0 * w13 + (x13 * w0 + ((((x7 * w6 + x5 * w8) + x3 * w10) + ((x8 * w5 + x10 * w3) + x12 * w1)) + (((x6 * w7 + x4 * w9) + x2 * w11) + ((x9 * w4 + x11 * w2) + x1 * w12))))
        v14 = -p13 * 0.07142857142857142
        x14 = d13 * 0.07142857142857142
        d14 = r * w13 * 0.07142857142857142
        w14 = tv0 * v14 + (2.0 * (((v6 * v8 + v2 * v12) + (v5 * v9 + v1 * v13)) + (v4 * v10 + v3 * v11)) + v7 * v7)
        p14 = x0 * w14 + (x14 * w0 + (((((x8 * w6 + x10 * w4) + x12 * w2) + x1 * w13) + ((x7 * w7 + x5 * w9) + x3 * w11)) + (((x9 * w5 + x11 * w3) + x13 * w1) + ((x6 * w8 + x4 * w10) + x2 * w12))))
        v15 = -p14 * 0.06666666666666667
        x15 = d14 * 0.06666666666666667
        d15 = r * w14 * 0.06666666666666667
        w15 = tv0 * v15 + 2.0 * (((v7 * v8 + v3 * v12) + (v6 * v9 + v2 * v13)) + ((v5 * v10 + v1 * v14) + v4 * v11))
        p15 = x0 * w15 + (x15 * w0 + (((((x8 * w7 + x6 * w9) + x4 * w11) + x2 * w13) + (((x9 * w6 + x11 * w4) + x13 * w2) + x1 * w14)) + (((x7 * w8 + x5 * w10) + x3 * w12) + ((x10 * w5 + x12 * w3) + x14 * w1))))
        v16 = -p15 * 0.0625
        x16 = d15 * 0.0625
        d16 = r * w15 * 0.0625
        w16 = tv0 * v16 + (2.0 * (((v7 * v9 + v3 * v13) + (v6 * v10 + v2 * v14)) + ((v5 * v11 + v1 * v15) + v4 * v12)) + v8 * v8)
        p16 = x0 * w16 + (x16 * w0 + (((((x9 * w7 + x11 * w5) + x13 * w3) + x15 * w1) + (((x8 * w8 + x6 * w10) + x4 * w12) + x2 * w14)) + ((((x10 * w6 + x12 * w4) + x14 * w2) + x1 * w15) + ((x7 * w9 + x5 * w11) + x3 * w13))))
        b[_CV + j], b[_CX + j], b[_CP + j] = v0, x0, p0
        b[_CV + 1 * LANES + j], b[_CX + 1 * LANES + j], b[_CP + 1 * LANES + j] = v1, x1, p1
        b[_CV + 2 * LANES + j], b[_CX + 2 * LANES + j], b[_CP + 2 * LANES + j] = v2, x2, p2
        b[_CV + 3 * LANES + j], b[_CX + 3 * LANES + j], b[_CP + 3 * LANES + j] = v3, x3, p3
        b[_CV + 4 * LANES + j], b[_CX + 4 * LANES + j], b[_CP + 4 * LANES + j] = v4, x4, p4
        b[_CV + 5 * LANES + j], b[_CX + 5 * LANES + j], b[_CP + 5 * LANES + j] = v5, x5, p5
        b[_CV + 6 * LANES + j], b[_CX + 6 * LANES + j], b[_CP + 6 * LANES + j] = v6, x6, p6
        b[_CV + 7 * LANES + j], b[_CX + 7 * LANES + j], b[_CP + 7 * LANES + j] = v7, x7, p7
        b[_CV + 8 * LANES + j], b[_CX + 8 * LANES + j], b[_CP + 8 * LANES + j] = v8, x8, p8
        b[_CV + 9 * LANES + j], b[_CX + 9 * LANES + j], b[_CP + 9 * LANES + j] = v9, x9, p9
        b[_CV + 10 * LANES + j], b[_CX + 10 * LANES + j], b[_CP + 10 * LANES + j] = v10, x10, p10
        b[_CV + 11 * LANES + j], b[_CX + 11 * LANES + j], b[_CP + 11 * LANES + j] = v11, x11, p11
        b[_CV + 12 * LANES + j], b[_CX + 12 * LANES + j], b[_CP + 12 * LANES + j] = v12, x12, p12
        b[_CV + 13 * LANES + j], b[_CX + 13 * LANES + j], b[_CP + 13 * LANES + j] = v13, x13, p13
        b[_CV + 14 * LANES + j], b[_CX + 14 * LANES + j], b[_CP + 14 * LANES + j] = v14, x14, p14
        b[_CV + 15 * LANES + j], b[_CX + 15 * LANES + j], b[_CP + 15 * LANES + j] = v15, x15, p15
        b[_CV + 16 * LANES + j], b[_CX + 16 * LANES + j], b[_CP + 16 * LANES + j] = v16, x16, p16
        # fmt: on
        # step: STEP_FACTOR times the radius of convergence estimated from |v8/V|, |v16/V|
        iv = 1.0 / v0
        q16 = math.sqrt(math.sqrt(math.sqrt(math.sqrt(abs(v16) * iv))))
        q8 = math.sqrt(math.sqrt(math.sqrt(abs(v8) * iv)))
        h = STEP_FACTOR / max(q16, q8, 1e-300)
        # guard: the last three terms at that step, which cannot all be small when the coefficients
        # oscillate (complex singularities), must stay below TOL; else shrink h accordingly
        h2 = h * h
        h4 = h2 * h2
        h8 = h4 * h4
        h14 = h8 * h4 * h2
        err = (abs(v14) + (abs(v15) + abs(v16) * h) * h) * h14 * iv
        shrink = math.sqrt(math.sqrt(math.sqrt(math.sqrt(TOL / err)))) if err > TOL else 1.0
        h = h * shrink
        h = min(h, b[_TB + j] - b[_TAU + j])
        # fmt: off
        vn = (((((((((((((((v16 * h + v15) * h + v14) * h + v13) * h + v12) * h + v11) * h + v10) * h + v9) * h + v8) * h + v7) * h + v6) * h + v5) * h + v4) * h + v3) * h + v2) * h + v1) * h + v0
        xn = (((((((((((((((x16 * h + x15) * h + x14) * h + x13) * h + x12) * h + x11) * h + x10) * h + x9) * h + x8) * h + x7) * h + x6) * h + x5) * h + x4) * h + x3) * h + x2) * h + x1) * h + x0
        dn = (((((((((((((((d16 * h + d15) * h + d14) * h + d13) * h + d12) * h + d11) * h + d10) * h + d9) * h + d8) * h + d7) * h + d6) * h + d5) * h + d4) * h + d3) * h + d2) * h + d1) * h + d0
        b[_VN + j] = vn
        b[_XN + j] = xn
        b[_DN + j] = dn
        b[_ZN + j] = b[_Z + j] + ((((((((((((((((v16 * 0.058823529411764705 * h + v15 * 0.0625) * h + v14 * 0.06666666666666667) * h + v13 * 0.07142857142857142) * h + v12 * 0.07692307692307693) * h + v11 * 0.08333333333333333) * h + v10 * 0.09090909090909091) * h + v9 * 0.1) * h + v8 * 0.1111111111111111) * h + v7 * 0.125) * h + v6 * 0.14285714285714285) * h + v5 * 0.16666666666666666) * h + v4 * 0.2) * h + v3 * 0.25) * h + v2 * 0.3333333333333333) * h + v1 * 0.5) * h + v0) * h
        gn = ((((((((((((((16.0 * p16 * h + 15.0 * p15) * h + 14.0 * p14) * h + 13.0 * p13) * h + 12.0 * p12) * h + 11.0 * p11) * h + 10.0 * p10) * h + 9.0 * p9) * h + 8.0 * p8) * h + 7.0 * p7) * h + 6.0 * p6) * h + 5.0 * p5) * h + 4.0 * p4) * h + 3.0 * p3) * h + 2.0 * p2) * h + 1.0 * p1
        # fmt: on
        b[_H + j] = h
        b[_GN + j] = gn
        tau = b[_TAU + j]
        pos = b[_POS + j]
        n_steps = b[_NS + j] + 1.0
        b[_NS + j] = n_steps
        # a lane with an event (end, local maximum, time bound, step budget) is finished by the
        # scalar loop; the others advance here
        event = (xn >= b[_XF + j]) | ((pos > 0.0) & ((gn <= 0.0) | (p1 <= 0.0)))
        event = event | (tau + h >= b[_TB + j]) | (n_steps >= MAX_STEPS)
        b[_EV + j] = 1.0 if event else 0.0
        b[_V + j] = v0 if event else vn
        b[_X + j] = x0 if event else xn
        b[_D + j] = d0 if event else dn
        b[_TAU + j] = tau if event else tau + h
        b[_POS + j] = pos if event else (1.0 if gn > 0.0 else 0.0)
        b[_Z + j] = b[_Z + j] if event else b[_ZN + j]


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _load(b, lane, i, r_p, z0, x_f, t_bound):
    """Put design i into a lane (i < 0: an idle lane with a harmless design and a zero step)."""
    b[_V + lane] = 1.0
    b[_D + lane] = 0.0
    b[_Z + lane] = 0.0
    b[_TAU + lane] = 0.0
    b[_TMAX + lane] = 0.0
    b[_NS + lane] = 0.0
    if i >= 0:
        x0 = z0[i]
        b[_X + lane] = x0
        b[_R + lane] = r_p[i]
        b[_XF + lane] = x_f[i]
        b[_TB + lane] = t_bound[i]
        b[_AMAX + lane] = x0 - 1.0
        # P'(0) = 2 Z0 (1 - Z0): positive when the deceleration starts by rising
        b[_POS + lane] = 1.0 if x0 < 1.0 else 0.0
    else:
        b[_X + lane] = 1.0
        b[_R + lane] = 1.0
        b[_XF + lane] = 2.0
        b[_TB + lane] = 0.0
        b[_AMAX + lane] = 0.0
        b[_POS + lane] = 0.0


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _next_valid(nxt, stop, valid):
    while nxt < stop and not valid[nxt]:
        nxt += 1
    return nxt


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _solve_chunk(start, stop, r_p, z0, x_f, t_bound, valid, out, status, loc, with_z):
    """Integrate the valid designs of start..stop-1 on LANES refilled lanes; returns steps.

    ``with_z``: also integrate the distance (:func:`_step_all_z`) into ``out[:, 4]``.
    """
    b = np.zeros(_BUF)
    where = np.zeros(LANES, dtype=np.int8)
    idx = np.full(LANES, -1, dtype=np.int64)
    nxt = _next_valid(start, stop, valid)
    active = 0
    for lane in range(LANES):
        i = nxt if nxt < stop else -1
        nxt = _next_valid(nxt + 1, stop, valid)
        active += i >= 0
        _load(b, lane, i, r_p, z0, x_f, t_bound)
        idx[lane] = i
    total = 0
    while active > 0:
        total += 1
        if with_z:
            _step_all_z(b)
        else:
            _step_all(b)
        for lane in range(LANES):
            if b[_EV + lane] == 0.0:
                continue
            i = idx[lane]
            if i < 0:
                continue
            h = b[_H + lane]
            tau = b[_TAU + lane]
            finished = True
            if b[_XN + lane] >= b[_XF + lane]:  # end of slider descent within this step
                xf = b[_XF + lane]
                h, _x = _root(b, _CX, lane, 0, xf, b[_X + lane] - xf, b[_XN + lane] - xf, h)
                if b[_POS + lane] > 0.0:  # a local maximum may lie before the end
                    _p, g_end, _d2, _d3 = _derivs(b, _CP, lane, h)
                    found, s, a = _peak(b, lane, h, g_end)
                    if found and a > b[_AMAX + lane]:
                        b[_AMAX + lane], b[_TMAX + lane], where[lane] = a, tau + s, LOC_INTERIOR
                v_f = _poly(b, _CV, lane, h)
                a = xf * v_f * v_f - 1.0
                if a > b[_AMAX + lane]:
                    b[_AMAX + lane], b[_TMAX + lane], where[lane] = a, tau + h, LOC_END
                out[i, 0] = b[_AMAX + lane]
                out[i, 1] = b[_TMAX + lane]
                out[i, 2] = tau + h
                out[i, 3] = v_f
                if with_z:
                    out[i, 4] = b[_Z + lane] + _integral(b, _CV, lane, h)
                status[i] = STATUS_OK
                loc[i] = where[lane]
            else:
                g_end = b[_GN + lane]
                found, s, a = _peak(b, lane, h, g_end)
                if found and a > b[_AMAX + lane]:
                    b[_AMAX + lane], b[_TMAX + lane], where[lane] = a, tau + s, LOC_INTERIOR
                if tau + h >= b[_TB + lane]:
                    status[i] = STATUS_NOT_REACHED
                elif b[_NS + lane] >= MAX_STEPS:
                    status[i] = STATUS_FAILED
                else:
                    finished = False
                    b[_POS + lane] = 1.0 if g_end > 0.0 else 0.0
                    b[_V + lane] = b[_VN + lane]
                    b[_X + lane] = b[_XN + lane]
                    b[_D + lane] = b[_DN + lane]
                    b[_Z + lane] = b[_ZN + lane]
                    b[_TAU + lane] = tau + h
            if finished:
                i = nxt if nxt < stop else -1
                nxt = _next_valid(nxt + 1, stop, valid)
                active -= i < 0
                _load(b, lane, i, r_p, z0, x_f, t_bound)
                idx[lane] = i
                where[lane] = LOC_START
    return total


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _ok(value):
    """True for a finite float (explicit test: the kernel is compiled without 'nnan')."""
    return value == value and abs(value) < math.inf


@njit(cache=True, error_model="numpy")
def _solve_range(
    start, stop, weight, density, v0, sigma0, sigma_f, k, mass, has_mass, res, status, loc
):
    """Designs start..stop-1 of :func:`solve_designs`: reduce, integrate, scale back."""
    m = stop - start
    rp, z0, xf, tb = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    valid = np.zeros(m, dtype=np.bool_)
    red = np.full((m, 5), np.nan)
    for j in range(m):
        i = start + j
        w = weight[i if weight.size > 1 else 0]
        rho = density[i if density.size > 1 else 0]
        u0 = v0[i if v0.size > 1 else 0]
        s0 = sigma0[i if sigma0.size > 1 else 0]
        sf = sigma_f[i if sigma_f.size > 1 else 0]
        kk = k[i if k.size > 1 else 0]
        g = w / mass[i if mass.size > 1 else 0] if has_mass else G0
        good = _ok(w) and _ok(rho) and _ok(u0) and _ok(s0) and _ok(sf) and _ok(kk) and _ok(g)
        good = good and w > 0.0 and rho > 0.0 and u0 > 0.0 and s0 > 0.0 and g > 0.0
        good = good and sf > s0 and kk >= 0.0
        r = rho * kk * u0**6 / (2.0 * w * g * g)
        z = rho * s0 * u0 * u0 / (2.0 * w)
        x = z * (sf / s0)
        good = good and _ok(r) and _ok(x) and z > 0.0 and x > z
        rp[j], z0[j], xf[j] = r, z, x
        loc[i] = -1
        if not good:
            status[i] = STATUS_INVALID
            rp[j], z0[j] = np.nan, np.nan
        elif r > 0.0:
            # the speed never falls below min(v0, terminal speed under Sigma_f), so X grows at
            # least as R_p tau^2 / (2 max(X_f, 1)): 4 times that lower bound is a safe bound
            # (chute.core.solve.tau_bound)
            tb[j] = 4.0 * math.sqrt(2.0 * (x - z) * max(x, 1.0) / r) + 1.0
            valid[j] = _ok(tb[j])
            status[i] = STATUS_OK if valid[j] else STATUS_FAILED
        else:  # K = 0: the drag area never grows
            status[i] = STATUS_NOT_REACHED
    sub_status = status[start : start + m]
    sub_loc = loc[start : start + m]
    with_z = res.shape[0] > 6
    steps = _solve_chunk(0, m, rp, z0, xf, tb, valid, red, sub_status, sub_loc, with_z)
    for j in range(m):
        i = start + j
        u0 = v0[i if v0.size > 1 else 0]
        g = (
            weight[i if weight.size > 1 else 0] / mass[i if mass.size > 1 else 0]
            if has_mass
            else G0
        )
        ok = status[i] == STATUS_OK
        nan = np.nan
        res[0, i] = red[j, 0] * (g / G0) if ok else nan
        res[1, i] = red[j, 1] * u0 / g if ok else nan
        res[2, i] = red[j, 2] * u0 / g if ok else nan
        res[3, i] = red[j, 3] * u0 if ok else nan
        if with_z:
            res[6, i] = red[j, 4] * u0 * u0 / g if ok else nan
        res[4, i] = rp[j]
        res[5, i] = z0[j]
        if not ok:
            loc[i] = -1
    return steps


@njit(cache=True, parallel=True, nogil=True, error_model="numpy")
def solve_designs(weight, density, v0, sigma0, sigma_f, k, mass, has_mass, res, status, loc):
    """Solve dimensional designs in parallel chunks (the body of :func:`chute.solve_batch`).

    Parameters
    ----------
    weight, density, v0, sigma0, sigma_f, k, mass : 1-D float arrays of size n or 1
        [N], [kg/m^3], [m/s], [m^2], [m^2], [-], [kg] (size 1: the same for every design).
    has_mass : bool  Whether ``mass`` is given (else m = W / G0, so g = G0).
    res : (6, n) or (7, n) float array  Receives a_max_g, t_max [s], t_f [s], v_f [m/s], r_p,
        z0 and, in a 7th row if there is one, the distance fallen in slider descent [m].
    status, loc : 1-D int8 arrays of size n  Receive the status and peak-location codes.

    Returns
    -------
    int  Number of lane-group steps (diagnostics).
    """
    n = status.size
    total = 0
    for c in prange((n + CHUNK - 1) // CHUNK):
        start = c * CHUNK
        stop = min(start + CHUNK, n)
        args = (weight, density, v0, sigma0, sigma_f, k, mass, has_mass, res, status, loc)
        total += _solve_range(start, stop, *args)
    return total


@njit(cache=True, nogil=True, error_model="numpy")
def solve_designs_serial(weight, density, v0, sigma0, sigma_f, k, mass, has_mass, res, status, loc):
    """:func:`solve_designs` on the calling thread only (for callers that parallelize)."""
    n = status.size
    total = 0
    for start in range(0, n, CHUNK):
        stop = min(start + CHUNK, n)
        args = (weight, density, v0, sigma0, sigma_f, k, mass, has_mass, res, status, loc)
        total += _solve_range(start, stop, *args)
    return total
