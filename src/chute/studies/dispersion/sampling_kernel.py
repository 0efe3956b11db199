"""numba kernels that turn uniform numbers into dispersion inputs: normal quantiles, ISA density.

- :func:`ndtri` / :func:`ndtri_many`: the standard normal quantile by Wichura's algorithm AS 241
  (PPND16, Applied Statistics 37 (1988) 477-484; relative accuracy about 1e-16), with the
  coefficients of CPython's ``statistics.NormalDist.inv_cdf``; the tests compare it with
  SciPy's ``ndtri``. Many values are done in two passes (the central rational function for
  all, a loop that vectorizes, then the 15 % in the tails), about twice as fast as SciPy's.
- :func:`ppf_many`: the inverse CDF of a (truncated) distribution: normal, lognormal, uniform,
  triangular, or an empirical sample; one loop per kind, so that it vectorizes.
- :func:`isa_fill`: ISA (+ dT) density from a uniform altitude table of ln p and T (linear
  interpolation), the table coming from the caller (``ambiance``, outside the core); the
  exponential of the interpolated ln p is ``p_j exp(y)`` with ``|y| < 2e-4`` on a 1 m table,
  a fifth-order Taylor series (no call to ``exp``, so that the loop vectorizes).

:func:`ndtri_many` runs large arrays in parallel chunks (``prange``: the rank-correlated
uniforms of a whole dispersion chunk), small ones on the calling thread; each value is computed
by the same scalar code either way, so the results do not depend on the path. The other
functions run on the calling thread: in a dispersion they run per block inside
:func:`chute.studies.dispersion.kernel.disperse`, which spreads the blocks over the cores.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from chute.studies.dispersion.vmath import exp_v

#: values per parallel task; fewer values than PARALLEL_MIN run on the calling thread (also the
#: dispersion's rule)
CHUNK = 4096
PARALLEL_MIN = 8192


# AS 241's coefficients (CPython's statistics module), lowest order first
_A = (3.3871328727963666080, 133.14166789178437745, 1971.5909503065514427,
      13731.693765509461125, 45921.953931549871457, 67265.770927008700853,
      33430.575583588128105, 2509.0809287301226727)  # fmt: skip
_B = (1.0, 42.313330701600911252, 687.18700749205790830, 5394.1960214247511077,
      21213.794301586595867, 39307.895800092710610, 28729.085735721942674,
      5226.4952788528545610)  # fmt: skip
_C = (1.42343711074968357734, 4.63033784615654529590, 5.76949722146069140550,
      3.64784832476320460504, 1.27045825245236838258, 2.41780725177450611770e-1,
      2.27238449892691845833e-2, 7.74545014278341407640e-4)  # fmt: skip
_D = (1.0, 2.05319162663775882187, 1.67638483018380384940, 6.89767334985100004550e-1,
      1.48103976427480074590e-1, 1.51986665636164571966e-2, 5.47593808499534494600e-4,
      1.05075007164441684324e-9)  # fmt: skip
_E = (6.65790464350110377720, 5.46378491116411436990, 1.78482653991729133580,
      2.96560571828504891230e-1, 2.65321895265761230930e-2, 1.24266094738807843860e-3,
      2.71155556874348757815e-5, 2.01033439929228813265e-7)  # fmt: skip
_F = (1.0, 5.99832206555887937690e-1, 1.36929880922735805310e-1, 1.48753612908506148525e-2,
      7.86869131145613259100e-4, 1.84631831751005468180e-5, 1.42151175831644588870e-7,
      2.04426310338993978564e-15)  # fmt: skip


@numba.njit(cache=True, nogil=True)
def _rational(r, a, b):
    """(a0 + a1 r + ... + a7 r^7) / (b0 + ... + b7 r^7), both by Horner."""
    num = ((((((a[7] * r + a[6]) * r + a[5]) * r + a[4]) * r + a[3]) * r + a[2]) * r + a[1]) * r
    den = ((((((b[7] * r + b[6]) * r + b[5]) * r + b[4]) * r + b[3]) * r + b[2]) * r + b[1]) * r
    return (num + a[0]) / (den + b[0])


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _central(q):
    """AS 241 for |q| = |p - 1/2| <= 0.425 (no branch, so that a loop over values vectorizes)."""
    return q * _rational(0.180625 - q * q, _A, _B)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _tail(p, q):
    """AS 241 for |q| = |p - 1/2| > 0.425 (p in [0, 1])."""
    r = p if q <= 0.0 else 1.0 - p
    if r <= 0.0:
        return -math.inf if q < 0.0 else math.inf
    r = math.sqrt(-math.log(r))
    x = _rational(r - 1.6, _C, _D) if r <= 5.0 else _rational(r - 5.0, _E, _F)
    return -x if q < 0.0 else x


@numba.njit(cache=True, nogil=True, error_model="numpy")
def ndtri(p):
    """Standard normal quantile of ``p`` in (0, 1) (AS 241; -inf at 0, inf at 1, NaN outside)."""
    if not (0.0 <= p <= 1.0):
        return math.nan
    q = p - 0.5
    return _central(q) if abs(q) <= 0.425 else _tail(p, q)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _ndtri_range(start, stop, u, out):
    """ndtri of u[start:stop] in two passes: the central formula for every value (a loop that
    vectorizes), then the tails (15 % of uniform numbers) and NaN outside [0, 1]."""
    for i in range(start, stop):
        out[i] = _central(u[i] - 0.5)
    for i in range(start, stop):
        p = u[i]
        q = p - 0.5
        if not abs(q) <= 0.425:
            out[i] = _tail(p, q) if 0.0 <= p <= 1.0 else math.nan


@numba.njit(cache=True, nogil=True, parallel=True, error_model="numpy")
def _ndtri_parallel(u, out):
    n = u.size
    for c in numba.prange((n + CHUNK - 1) // CHUNK):
        _ndtri_range(c * CHUNK, min(n, (c + 1) * CHUNK), u, out)


def ndtri_many(u, parallel: bool = True) -> np.ndarray:
    """Standard normal quantiles of many numbers in (0, 1) (:func:`ndtri`, AS 241).

    Parameters
    ----------
    u : array_like  Probabilities (0 gives -inf, 1 gives inf, NaN or values outside [0, 1]
        give NaN).
    parallel : bool  Use all numba threads for large arrays (else the calling thread only).

    Returns
    -------
    ndarray  Quantiles, of the shape of ``u``.
    """
    arr = np.asarray(u, dtype=np.float64)
    flat = np.ascontiguousarray(arr).reshape(-1)
    out = np.empty(flat.size)
    if parallel and flat.size >= PARALLEL_MIN:
        _ndtri_parallel(flat, out)
    else:
        _ndtri_range(0, flat.size, flat, out)
    return out.reshape(arr.shape)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _isa_one(a, dt, h0, step, h_max, pres, lnp, temp, r_gas):
    """ISA (+ dT) density at altitude ``a`` from the table (NaN outside it or for T <= 0)."""
    pos = (min(max(a, h0), h_max) - h0) / step
    j = min(int(pos), lnp.size - 2)
    f = pos - j
    t = temp[j] + f * (temp[j + 1] - temp[j]) + dt
    # exp(lnp_j + f (lnp_j+1 - lnp_j)) = p_j exp(y), |y| < 2e-4 for a 1 m table: the Taylor
    # series to y^5 is exact to 1e-23 (no call to exp: a loop over values vectorizes)
    y = f * (lnp[j + 1] - lnp[j])
    e = 1.0 + y * (1.0 + y * (0.5 + y * (1.0 / 6.0 + y * (1.0 / 24.0 + y * (1.0 / 120.0)))))
    rho = pres[j] * e / (r_gas * t)
    return rho if (h0 <= a <= h_max) and t > 0.0 else math.nan  # False for NaN


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _isa_range(start, stop, alt, d_t, h0, step, pres, lnp, temp, r_gas, out):
    h_max = h0 + step * (lnp.size - 1)
    sa, sd = alt.size > 1, d_t.size > 1  # size 1: the same for every value
    for i in range(start, stop):
        out[i] = _isa_one(alt[i * sa], d_t[i * sd], h0, step, h_max, pres, lnp, temp, r_gas)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _isa_block(alt, dt, h0, step, pres, lnp, temp, r_gas, out):
    """:func:`_isa_range` for a block of altitudes and one temperature offset (contiguous
    reads: the loop vectorizes)."""
    h_max = h0 + step * (lnp.size - 1)
    for i in range(alt.size):
        out[i] = _isa_one(alt[i], dt, h0, step, h_max, pres, lnp, temp, r_gas)


def isa_fill(
    altitude: np.ndarray,
    temperature_offset: np.ndarray,
    h0: float,
    step: float,
    pressure: np.ndarray,
    ln_pressure: np.ndarray,
    temperature: np.ndarray,
    r_gas: float,
) -> np.ndarray:
    """ISA (+ dT) density [kg/m^3] of many altitudes [m] from a uniform table.

    Parameters
    ----------
    altitude, temperature_offset : ndarray  Altitudes [m] and temperature offsets [K] (size n
        or 1).
    h0, step : float  First altitude and spacing of the table [m].
    pressure, ln_pressure, temperature : ndarray  p [Pa], ln p and T [K] at the table's
        altitudes (ln p and T are interpolated linearly).
    r_gas : float  Specific gas constant of air [J/(kg K)].

    Returns
    -------
    ndarray  Density; NaN outside the table or where T + dT <= 0.
    """
    alt = np.ascontiguousarray(np.asarray(altitude, dtype=np.float64).reshape(-1))
    d_t = np.ascontiguousarray(np.asarray(temperature_offset, dtype=np.float64).reshape(-1))
    n = max(alt.size, d_t.size)
    out = np.empty(n)
    args = (alt, d_t, float(h0), float(step), pressure, ln_pressure, temperature, float(r_gas), out)
    _isa_range(0, n, *args)
    return out


#: distribution kind -> code
DIST_CODES = {"normal": 0, "lognormal": 1, "uniform": 2, "triangular": 3, "empirical": 4}


@numba.njit(cache=True, nogil=True)
def _open_unit(u):
    """u kept inside (0, 1): a generator's 0.0 (or a copula's rounded 1.0) has no quantile."""
    return min(max(u, 1e-300), 1.0 - 2.0**-53)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _ppf_block(code, dist, emp, u, out):
    """Inverse CDF of one distribution over a block (one loop per kind, so that it vectorizes).

    ``dist`` = (p0, p1, p2, F(lo), F(hi), lo, hi); ``emp`` the sorted empirical sample.
    """
    p0, p1, p2, f_lo, f_hi, lo, hi = dist[0], dist[1], dist[2], dist[3], dist[4], dist[5], dist[6]
    n = u.size
    if code == 4:
        m = emp.size
        for i in range(n):
            out[i] = emp[min(int(_open_unit(u[i]) * m), m - 1)]
        return
    span = f_hi - f_lo
    if code == 0 or code == 1:
        for i in range(n):
            out[i] = _central(f_lo + _open_unit(u[i]) * span - 0.5)
        for i in range(n):  # the tails, 15 % of uniform numbers
            p = f_lo + _open_unit(u[i]) * span
            q = p - 0.5
            if not abs(q) <= 0.425:
                out[i] = _tail(p, q)
        if code == 0:
            for i in range(n):
                out[i] = min(max(p0 + p1 * out[i], lo), hi)
        else:
            for i in range(n):
                out[i] = min(max(p0 * exp_v(p1 * out[i]), lo), hi)
    elif code == 2:
        for i in range(n):
            out[i] = min(max(p0 + (f_lo + _open_unit(u[i]) * span) * (p1 - p0), lo), hi)
    else:  # triangular (lo, mode, hi)
        c = (p1 - p0) / (p2 - p0)
        for i in range(n):
            v = f_lo + _open_unit(u[i]) * span
            if v < c:
                x = p0 + math.sqrt(v * (p2 - p0) * (p1 - p0))
            else:
                x = p2 - math.sqrt((1.0 - v) * (p2 - p0) * (p2 - p1))
            out[i] = min(max(x, lo), hi)


def ppf_many(
    kind: str,
    params: tuple[float, ...],
    u,
    *,
    f_lo: float = 0.0,
    f_hi: float = 1.0,
    lo: float = -math.inf,
    hi: float = math.inf,
    sample: np.ndarray | None = None,
) -> np.ndarray:
    """Inverse CDF of one distribution at numbers ``u`` in (0, 1).

    Parameters
    ----------
    kind : str  One of :data:`DIST_CODES`: normal (mean, sd), lognormal (median, log_sd:
        ``median exp(log_sd z)``), uniform (lo, hi), triangular (lo, mode, hi), empirical
        (bootstrap of ``sample``: the order statistic ``floor(u n)``).
    params : tuple of float  The parameters [SI].
    u : array_like  Numbers in (0, 1).
    f_lo, f_hi : float  CDF at the truncation bounds (0, 1 when untruncated): ``u`` is mapped
        onto [f_lo, f_hi] first (not for an empirical sample).
    lo, hi : float  Truncation bounds [SI]: values are clipped to them.
    sample : ndarray, optional  Sorted empirical sample [SI].

    Returns
    -------
    ndarray  Values [SI], of the shape of ``u``.
    """
    row = dist_row(params, f_lo, f_hi, lo, hi)
    return ppf_row(DIST_CODES[kind], row, sample_array(sample), u)


def ppf_row(code: int, row: np.ndarray, sample: np.ndarray, u) -> np.ndarray:
    """:func:`ppf_many` for a distribution already encoded as the kernels read it (its
    :data:`DIST_CODES` code, :func:`dist_row` and :func:`sample_array`)."""
    arr = np.asarray(u, dtype=np.float64)
    flat = np.ascontiguousarray(arr).reshape(-1)
    out = np.empty(flat.size)
    _ppf_block(code, row, sample, flat, out)
    return out.reshape(arr.shape)


def dist_row(params, f_lo=0.0, f_hi=1.0, lo=-math.inf, hi=math.inf) -> np.ndarray:
    """(p0, p1, p2, F(lo), F(hi), lo, hi) of a distribution, as :func:`_ppf_block` reads it."""
    p = [float(x) for x in params] + [0.0] * (3 - len(params))
    return np.array(p + [float(f_lo), float(f_hi), float(lo), float(hi)])


def sample_array(sample) -> np.ndarray:
    """An empirical sample as the kernels read it (a placeholder when there is none)."""
    return np.zeros(1) if sample is None else np.ascontiguousarray(sample, dtype=np.float64)
