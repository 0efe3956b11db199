"""numba kernel of a dispersion chunk: inputs, solve and statistics in one pass over blocks.

:func:`disperse` takes a chunk's uniform numbers and, block by block of :data:`_CHUNK` samples,
on one thread per core (each takes the next task of :data:`_TASK` samples when it is done; the
kernel releases the GIL), while a block is in cache:

1. draws the inputs and applies the scenario rules
   (:func:`chute.studies.dispersion.scenario_kernel._derive_block`: inverse CDFs, ISA density, Eq. 8 with the
   early pressurization's fall and load at line stretch);
2. solves the block with the batch solver's own :func:`chute.core.kernels.batch_kernel._solve_range`,
   so every design's numbers are those :func:`chute.core.batch.solve_batch` gives;
3. counts statuses, exceedances and early-pressurization peaks, and adds each output to its
   histogram (or keeps the values, for exact percentiles).

No per-sample array of inputs or outputs is written to memory (unless the values are kept),
which is what makes the dispersion nearly as fast as the bare solve.

Histogram bins are the leading bits of a value's IEEE-754 representation (the exponent and the
first :data:`MANTISSA_BITS` bits of the mantissa): for positive doubles the bit pattern grows
with the value, so a value's bin is one right shift away, with no logarithm, and a bin's
relative width is at most ``2**-MANTISSA_BITS`` (1.22e-4). Each thread has its own
histograms; counts are integers, so their sums do not depend on which thread took which block,
nor on the chunking.

:func:`early_pressurization` applies step 1's early-pressurization formulas to arrays.

Plain threads rather than a numba ``prange``: the same speed, and one compiled entry point
instead of two (compiling the kernel with the batch solver inside takes seconds).

Developer note: numba's on-disk cache of :func:`_disperse_range` is keyed on this file only;
after editing a kernel it calls in another module (chute.studies.dispersion.scenario_kernel,
sampling_kernel, vmath, batch_kernel), delete ``chute/core/__pycache__/*.nb[ic]`` (or touch this
file) so that it is compiled again.
"""

from __future__ import annotations

import itertools
import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np

from chute.core.batch import ensure_cache_dir
from chute.studies.dispersion.sampling_kernel import PARALLEL_MIN
from chute.studies.dispersion.scenario_kernel import _derive_block, _ep_block
from chute.studies.dispersion.vmath import _float_to_bits

ensure_cache_dir()  # before the batch kernel is imported (numba's cache folder)
from chute.core.kernels.batch_kernel import _solve_range  # noqa: E402

#: mantissa bits kept in a histogram bin (relative bin width <= 2**-13)
MANTISSA_BITS = 13
_SHIFT = 52 - MANTISSA_BITS
_CHUNK = 2048


def bin_key(exponent: int) -> int:
    """The bin key (leading bits) of the power of two ``2**exponent``."""
    return (1023 + int(exponent)) << MANTISSA_BITS


def bin_edges(e_lo: int, e_hi: int) -> np.ndarray:
    """Edges ``2**e_lo .. 2**e_hi`` of the histogram bins of :func:`disperse` (nbins + 1)."""
    keys = np.arange(bin_key(e_lo), bin_key(e_hi) + 1, dtype=np.int64)
    return (keys << _SHIFT).view(np.float64)


def bin_index(value: float, e_lo: int, nbins: int) -> int:
    """The bin of ``value`` in the counts of :func:`disperse` whose bins start at ``2**e_lo``
    (0: below, including values <= 0; nbins + 1: at or above the top)."""
    bits = int(np.array(float(value)).view(np.int64)) >> _SHIFT
    return min(max(bits - bin_key(e_lo) + 1, 0), nbins + 1)


def _vec(x) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    return np.ascontiguousarray(a.reshape(-1) if a.ndim else a.reshape(1))


def early_pressurization(
    v_ff, t_ep, sigma0, weight, density, mass, g0: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Early pressurization of many samples (arrays of size n or 1; ``mass`` None: W / g0),
    by the kernel the dispersion uses (:func:`chute.studies.dispersion.scenario_kernel._ep_block`).

    Parameters
    ----------
    v_ff : array  Speed at line stretch [m/s].
    t_ep : array  Duration of early pressurization [s].
    sigma0 : array  Drag area during early pressurization [m^2].
    weight : array  Total weight W [N].
    density : array  Air density [kg/m^3].
    mass : array or None  Total mass [kg].
    g0 : float  Standard gravity [m/s^2] (mass = W / g0 when ``mass`` is None).

    Returns
    -------
    v0 : ndarray  Speed at the end of early pressurization, Eq. (8) [m/s].
    distance : ndarray  Height fallen during early pressurization [m].
    load_g : ndarray  Load at line stretch, (rho Sigma0 v_ff^2 / 2 - W) / (m g0) [g].
    """
    w = _vec(weight)
    m = w / g0 if mass is None else _vec(mass)
    arrays = np.broadcast_arrays(_vec(v_ff), _vec(t_ep), _vec(sigma0), w, _vec(density), m)
    vf, te, s0, w, rho, m = (np.ascontiguousarray(a) for a in arrays)
    v0, d_ep, ep_g = np.empty(vf.size), np.empty(vf.size), np.empty(vf.size)
    _ep_block(w, m, rho, s0, vf, te, float(g0), v0, d_ep, ep_g)
    return v0, d_ep, ep_g


#: rows of the per-sample values of :func:`disperse` (chute.studies.dispersion.stats.OUTPUTS)
N_OUTPUTS = 5


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _disperse_block(start, stop, tid, u, codes, dists, emp, emp_at, slots, nominal, reps, flags,
                    isa, pres, lnp, temp, g0, with_z, limits, key_lo, nbins, hist, ext, cnt,
                    keep, values, status_all):  # fmt: skip
    nb = stop - start
    x = np.empty((11, nb))
    _derive_block(start, stop, u, codes, dists, emp, emp_at, slots, nominal, reps, flags, isa,
                  pres, lnp, temp, g0, x)  # fmt: skip
    res = np.empty((7 if with_z else 6, nb))
    st = np.empty(nb, dtype=np.int8)
    loc = np.empty(nb, dtype=np.int8)
    has_mass = flags[1] != 0.0
    _solve_range(0, nb, x[0], x[2], x[3], x[4], x[5], x[6], x[1], has_mass, res, st, loc)
    n_lim = limits.size
    out = np.empty(N_OUTPUTS)
    # this block's counts and extremes, added to the thread's row once at the end
    c = np.zeros(cnt.shape[1], dtype=np.int64)
    lo = np.full(N_OUTPUTS, math.inf)
    hi = np.full(N_OUTPUTS, -math.inf)
    for i in range(nb):
        s = st[i]
        c[s] += 1
        if keep:
            status_all[start + i] = s
        t_f = res[2, i]
        out[0] = res[0, i]
        out[1] = res[1, i]
        out[2] = t_f
        out[3] = x[8, i] + t_f  # opening time t_ep + t_f
        out[4] = res[6, i] + x[9, i] if with_z else math.nan  # altitude loss from line stretch
        if keep:
            for j in range(N_OUTPUTS):
                values[j, start + i] = out[j]
        if s != 0:
            continue
        a = out[0]
        for k in range(n_lim):
            c[4 + k] += a > limits[k]
        e = x[10, i]
        if math.isfinite(e):
            c[5 + n_lim] += 1
            c[4 + n_lim] += e > a
        if keep:
            continue
        for j in range(N_OUTPUTS):
            v = out[j]
            if not math.isfinite(v):
                continue
            lo[j] = min(lo[j], v)
            hi[j] = max(hi[j], v)
            b = (_float_to_bits(v) >> _SHIFT) - key_lo[j] + 1
            b = 0 if b < 1 else (nbins[j] + 1 if b > nbins[j] else b)
            hist[tid, j, b] += 1
    for k in range(c.size):
        cnt[tid, k] += c[k]
    for j in range(N_OUTPUTS):
        ext[tid, j, 0] = min(ext[tid, j, 0], lo[j])
        ext[tid, j, 1] = max(ext[tid, j, 1], hi[j])


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _disperse_range(start, stop, tid, u, *args):
    """Samples start..stop-1, block by block, into row ``tid`` of the counts (releases the GIL,
    so that threads run ranges side by side)."""
    for b in range(start, stop, _CHUNK):
        _disperse_block(b, min(stop, b + _CHUNK), tid, u, *args)


#: samples per task handed to a worker thread (a few ms of work; tasks are taken in turn)
_TASK = 8 * _CHUNK


@lru_cache(maxsize=1)
def _workers() -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=_n_workers(), thread_name_prefix="chute-disperse")


def _n_workers() -> int:
    return max(1, min(os.cpu_count() or 1, numba.config.NUMBA_NUM_THREADS))


@dataclass
class ChunkCounts:
    """What :func:`disperse` returns for one chunk of samples.

    status_counts : int64[4]  Samples per status code (ok, not reached, invalid, failed).
    exceed : int64 per limit  Solved samples with a_max_g > limit.
    ep_peak, ep_known : int  Solved samples whose load at line stretch exceeds a_max_g, and
        those where it is known (v_ff given).
    hist : list of 5 (offset, int64 counts) or None  Each output's histogram
        (the bins of :func:`bin_edges` from its ``e_lo``), only the bins from ``offset`` that
        its values reach (from the bin of its minimum to that of its maximum); None when
        ``keep_values``.
    extremes : (5, 2) or None  [min, max] of each output over the solved samples.
    values : (5, n) or None  Per-sample outputs (``keep_values``), NaN where not solved.
    status : int8 (n,) or None  Per-sample status (``keep_values``).
    """

    status_counts: np.ndarray
    exceed: np.ndarray
    ep_peak: int
    ep_known: int
    hist: list | None
    extremes: np.ndarray | None
    values: np.ndarray | None
    status: np.ndarray | None


def disperse(
    u: np.ndarray,
    kernel_args: tuple,
    *,
    with_distance: bool,
    limits_g: tuple[float, ...],
    exponents: tuple[tuple[int, int], ...],
    keep_values: bool,
    parallel: bool = True,
) -> ChunkCounts:
    """Inputs, solve and statistics of a chunk of samples in one pass over blocks.

    Parameters
    ----------
    u : ndarray (d, n)  Uniform numbers of the dispersed inputs.
    kernel_args : tuple  The scenario as :func:`chute.studies.dispersion.scenario_kernel.derive_inputs`
        takes it after ``u`` (codes ... g0).
    with_distance : bool  Integrate the distance fallen (the altitude loss; else NaN).
    limits_g : tuple of float  Exceedance limits on a_max [g].
    exponents : 5 x (e_lo, e_hi)  Binned range of each output, powers of two (``bin_edges``).
    keep_values : bool  Return the per-sample outputs instead of histograms.
    parallel : bool  Blocks on one thread per core when there are at least 8192 samples
        (threads take tasks of :data:`_TASK` samples in turn), else on the calling thread.

    The outputs per sample, in order: a_max [g], t_max [s], t_f [s], t_ep + t_f [s], altitude
    lost from line stretch to t_f [m] (the early pressurization's closed-form fall plus the
    batch solver's distance series). Counts are integers, so their sum over the threads does
    not depend on which thread took which block.
    """
    n = u.shape[1]
    workers = _n_workers() if parallel and n >= PARALLEL_MIN else 1
    key_lo = np.array([bin_key(lo) for lo, _ in exponents], dtype=np.int64)
    nbins = np.array([bin_key(hi) - bin_key(lo) for lo, hi in exponents], dtype=np.int64)
    limits = np.asarray(limits_g, dtype=np.float64).reshape(-1)
    n_tasks = -(-n // _TASK)
    # a row of counts per worker thread (summed at the end: integers, so in any order)
    hist = np.zeros((workers, N_OUTPUTS, 1 if keep_values else int(nbins.max()) + 2), np.int64)
    ext = np.empty((workers, N_OUTPUTS, 2))
    ext[..., 0], ext[..., 1] = math.inf, -math.inf
    cnt = np.zeros((workers, 6 + limits.size), dtype=np.int64)
    values = np.full((N_OUTPUTS, n if keep_values else 1), math.nan)
    status = np.empty(n if keep_values else 1, dtype=np.int8)
    u = np.ascontiguousarray(u, dtype=np.float64)
    args = (u, *kernel_args, bool(with_distance), limits, key_lo, nbins, hist, ext, cnt)
    args = (*args, bool(keep_values), values, status)
    tasks = itertools.count()  # next() is atomic under the GIL: each task is taken once

    def worker(row: int) -> None:
        for t in iter(tasks.__next__, None):
            if t >= n_tasks:
                return
            _disperse_range(t * _TASK, min(n, (t + 1) * _TASK), row, *args)

    if workers > 1:
        list(_workers().map(worker, range(workers)))
    else:
        worker(0)
    c = cnt.sum(axis=0)
    k = limits.size
    extremes = parts = None
    if not keep_values:
        extremes = np.stack([ext[:, :, 0].min(0), ext[:, :, 1].max(0)], 1)
        parts = []
        for j, (e_lo, _) in enumerate(exponents):
            if not extremes[j, 0] <= extremes[j, 1]:  # nothing counted
                parts.append((0, np.zeros(0, dtype=np.int64)))
                continue
            lo = bin_index(extremes[j, 0], e_lo, int(nbins[j]))
            hi = bin_index(extremes[j, 1], e_lo, int(nbins[j]))
            parts.append((lo, hist[:, j, lo : hi + 1].sum(axis=0)))
    return ChunkCounts(
        status_counts=c[:4].copy(),
        exceed=c[4 : 4 + k].copy(),
        ep_peak=int(c[4 + k]),
        ep_known=int(c[5 + k]),
        hist=parts,
        extremes=extremes,
        values=values if keep_values else None,
        status=status if keep_values else None,
    )
