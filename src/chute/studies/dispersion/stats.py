"""Statistics of a dispersion study: streaming percentiles, binomial intervals, Sobol' indices.

- :class:`Accumulator` gathers the per-chunk results of a dispersion run. Up to
  :data:`EXACT_MAX` samples it keeps the values and gives exact percentiles (NumPy's linear
  interpolation between order statistics); above, memory stays bounded: each output goes into
  bins that are the leading bits of its floating-point value
  (:func:`chute.studies.dispersion.kernel.disperse`: 8192 bins per octave over a fixed range of
  powers of two, :data:`HIST_EXPONENTS`; relative bin width at most 2**-13 = 1.22e-4), and a
  percentile is read inside its bin (values taken uniform within the bin), so its relative
  error is below 1.22e-4. Counts are integers, so the totals and every number derived from
  them are identical whatever the chunking or the order chunks arrive in.
- :func:`wilson_interval`: the Wilson score interval of a binomial proportion (95 %).
- :func:`sobol_indices`: first-order (Saltelli et al. 2010, Eq. (b) of their Table 2) and total
  (Jansen 1999) Sobol' indices, outputs centred on their mean, from two independent sample matrices A, B and the d matrices
  A_B^(i) (A with column i from B): ``N (d + 2)`` model runs. Standard errors from the sample
  variance of the estimators' summands (central limit theorem).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

#: Up to this many samples the values are kept and percentiles are exact.
EXACT_MAX = 1 << 20
#: output -> binned range (2**lo, 2**hi) [SI] above EXACT_MAX; values outside fall in the
#: under/overflow bins (a percentile there is clipped to the extremes seen)
HIST_EXPONENTS = {
    "a_max_g": (-14, 14),  # 6.1e-5 .. 16384 g
    "t_max_s": (-17, 10),  # 7.6e-6 .. 1024 s
    "t_f_s": (-17, 10),
    "opening_time_s": (-17, 10),
    "altitude_loss_m": (-10, 17),  # 9.8e-4 .. 131072 m
}
OUTPUTS = tuple(HIST_EXPONENTS)
#: the binned ranges in the order of OUTPUTS (as chute.studies.dispersion.kernel.disperse takes them)
EXPONENTS = tuple(HIST_EXPONENTS[name] for name in OUTPUTS)
Z95 = 1.959963984540054


def wilson_interval(count: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a proportion ``count / n`` (95 % for the default z)."""
    if n <= 0:
        return math.nan, math.nan
    p = count / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    lo = 0.0 if count == 0 else max(0.0, centre - half)  # exact ends: rounding leaves ~1e-18
    hi = 1.0 if count == n else min(1.0, centre + half)
    return lo, hi


@dataclass
class ChunkStats:
    """What one chunk contributes (picklable, small: counts, histograms or kept values)."""

    n: int
    status_counts: np.ndarray  # int64[4]: ok, not reached, invalid, failed
    exceed: np.ndarray  # int64 per limit: ok samples with a_max_g > limit
    ep_peak: int  # ok samples whose early-pressurization load exceeds the slider-descent peak
    ep_known: int  # ok samples with v_ff known (the criterion applies)
    hist: dict[str, tuple[int, np.ndarray]] | None = None  # output -> (first bin, counts)
    extremes: dict[str, np.ndarray] | None = None
    values: dict[str, np.ndarray] | None = None


def chunk_stats(counts) -> ChunkStats:
    """:class:`ChunkStats` of one chunk from :func:`chute.studies.dispersion.kernel.disperse`'s
    counts (values of the solved samples, or each output's histogram)."""
    st = counts.status_counts
    cs = ChunkStats(int(st.sum()), st, counts.exceed, counts.ep_peak, counts.ep_known)
    if counts.values is not None:
        ok = counts.status == 0
        cs.values = {name: counts.values[j][ok] for j, name in enumerate(OUTPUTS)}
        return cs
    cs.hist = dict(zip(OUTPUTS, counts.hist, strict=True))
    cs.extremes = {name: counts.extremes[j].copy() for j, name in enumerate(OUTPUTS)}
    return cs


@dataclass
class Accumulator:
    """Sum of :class:`ChunkStats`; exact percentiles when values were kept, else binned."""

    limits_g: tuple[float, ...]
    n: int = 0
    status_counts: np.ndarray = field(default_factory=lambda: np.zeros(4, dtype=np.int64))
    exceed: np.ndarray | None = None
    ep_peak: int = 0
    ep_known: int = 0
    hist: dict[str, np.ndarray] | None = None
    extremes: dict[str, np.ndarray] | None = None
    values: dict[str, list[np.ndarray]] | None = None

    def add(self, cs: ChunkStats) -> None:
        """Add one chunk."""
        self.n += cs.n
        self.status_counts = self.status_counts + cs.status_counts
        self.exceed = cs.exceed.copy() if self.exceed is None else self.exceed + cs.exceed
        self.ep_peak += cs.ep_peak
        self.ep_known += cs.ep_known
        if cs.values is not None:
            if self.values is None:
                self.values = {k: [] for k in cs.values}
            for k, v in cs.values.items():
                self.values[k].append(v)
        if cs.hist is not None:
            if self.hist is None:
                self.hist = {k: np.zeros(_n_bins(k) + 2, dtype=np.int64) for k in cs.hist}
                self.extremes = {k: np.array([math.inf, -math.inf]) for k in cs.hist}
            for k, (first, counts) in cs.hist.items():
                self.hist[k][first : first + counts.size] += counts
                e = self.extremes[k]
                e[0], e[1] = min(e[0], cs.extremes[k][0]), max(e[1], cs.extremes[k][1])

    def percentile(self, name: str, q: float) -> float:
        """The q-th percentile [0-100] of an output over the solved samples (NaN if none)."""
        if self.values is not None:
            v = np.concatenate(self.values[name]) if self.values[name] else np.empty(0)
            v = v[np.isfinite(v)]
            return float(np.percentile(v, q)) if v.size else math.nan
        if self.hist is None:
            return math.nan
        return _hist_percentile(self.hist[name], self.extremes[name], bin_edges_of(name), q)

    def percentiles(self, name: str, qs) -> list[float]:
        """Several percentiles of an output at once (one partition of the kept values)."""
        if self.values is None:
            return [self.percentile(name, q) for q in qs]
        v = self.values_of(name)
        v = v[np.isfinite(v)]
        if not v.size:
            return [math.nan for _ in qs]
        return [float(x) for x in np.percentile(v, list(qs))]

    def values_of(self, name: str) -> np.ndarray | None:
        """The kept values of an output (exact mode), else None."""
        if self.values is None:
            return None
        return np.concatenate(self.values[name]) if self.values[name] else np.empty(0)


def _n_bins(name: str) -> int:
    from chute.studies.dispersion.kernel import bin_key

    e_lo, e_hi = HIST_EXPONENTS[name]
    return bin_key(e_hi) - bin_key(e_lo)


def bin_edges_of(name: str) -> np.ndarray:
    """Edges of the bins of an output above EXACT_MAX [SI] (nbins + 1 values)."""
    from chute.studies.dispersion.kernel import bin_edges

    return bin_edges(*HIST_EXPONENTS[name])


def _hist_percentile(counts, extremes, edges, q: float) -> float:
    """Percentile q of binned values (``counts``: under, bins of ``edges``, over)."""
    total = int(counts.sum())
    if total == 0:
        return math.nan
    h = (total - 1) * q / 100.0
    lo_rank, frac = int(math.floor(h)), h - math.floor(h)
    cum = np.cumsum(counts)

    def at(rank: int) -> float:
        j = int(np.searchsorted(cum, rank, side="right"))
        if j == 0:
            return float(extremes[0])
        if j == counts.size - 1:
            return float(extremes[1])
        pos = (rank - int(cum[j - 1]) + 0.5) / counts[j]
        value = edges[j - 1] + pos * (edges[j] - edges[j - 1])
        return float(np.clip(value, *extremes))

    a = at(lo_rank)
    if frac == 0.0 or lo_rank + 1 >= total:
        return a
    return a + frac * (at(lo_rank + 1) - a)


def sobol_indices(
    model: Callable[[np.ndarray], np.ndarray], d: int, n: int, rng: np.random.Generator
) -> dict[str, np.ndarray]:
    """First-order and total Sobol' indices of ``model`` over d independent U(0, 1) inputs.

    Parameters
    ----------
    model : callable  ``model(u)`` with ``u`` of shape (d, m) -> outputs of shape (m,) (NaN for
        a failed run: such rows are left out of every index).
    d : int  Number of inputs.
    n : int  Base sample size N (the model runs N (d + 2) times, in one call).
    rng : numpy.random.Generator  The random stream.

    Returns
    -------
    dict  ``first_order``, ``total``, ``first_order_se``, ``total_se`` (arrays of d) and
    ``n_used`` (rows kept).
    """
    a, b = rng.random((d, n)), rng.random((d, n))
    blocks = [a, b]
    for i in range(d):
        ab = a.copy()
        ab[i] = b[i]
        blocks.append(ab)
    y = model(np.concatenate(blocks, axis=1)).reshape(d + 2, n)
    keep = np.all(np.isfinite(y), axis=0)
    y = y[:, keep]
    # centring does not change the estimators' expectations and cuts their variance when the
    # mean is large against the spread (a_max ~ 4.5 +- 0.5 g)
    y = y - np.mean(y[:2])
    y_a, y_b, y_ab = y[0], y[1], y[2:]
    var = np.var(np.concatenate([y_a, y_b]))
    m = y_a.size
    out = {k: np.full(d, math.nan) for k in ("first_order", "total", "first_order_se", "total_se")}
    out["n_used"] = m
    if m < 2 or not var > 0.0:
        return out
    for i in range(d):
        f = y_b * (y_ab[i] - y_a)
        t = 0.5 * (y_a - y_ab[i]) ** 2
        out["first_order"][i] = f.mean() / var
        out["total"][i] = t.mean() / var
        out["first_order_se"][i] = f.std(ddof=1) / math.sqrt(m) / var
        out["total_se"][i] = t.std(ddof=1) / math.sqrt(m) / var
    return out
