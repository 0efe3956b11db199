"""Dispersion (Monte Carlo) of IPM openings: inputs drawn from distributions, N solves, statistics.

A :class:`DispersionSpec` is a nominal scenario in SI (what :func:`chute.simulation.resolve_inputs`
resolves) plus a :class:`~chute.studies.dispersion.distributions.Distribution` for each dispersed input
(any of :data:`INPUTS`), an optional rank-correlation matrix, N and a seed. :func:`run_dispersion`
goes chunk by chunk, locally or as Dask tasks, so memory stays bounded whatever N: a chunk's
uniform numbers are drawn (:func:`chute.studies.dispersion.samples.uniforms`), then one numba
pass (:func:`chute.studies.dispersion.kernel.disperse`) turns each block of samples into inputs,
solves it with the batch solver's own kernel and adds it to counts and histograms
(:mod:`chute.studies.dispersion.stats`) while the block is in cache.

Per sample (the same rules as resolve_inputs): density from ``density``, or from the ISA at
``altitude`` (+ ``temperature_offset``); Sigma0 from ``sigma0``, or ``sigma0_factor x
slider_area``; Sigma_f from ``sigma_f`` or ``cd_final x area``; v0 from ``v0``, or by Eq. (8) from
``v_ff`` and ``t_ep`` with the sample's W, m, rho and Sigma0; the mass is ``weight / G0`` unless
``mass`` is given.

Outputs per sample: ``a_max_g``, ``t_max_s``, ``t_f_s`` (slider descent, from the batch solver);
``opening_time_s = t_ep + t_f`` (line stretch to the end of slider descent; NaN when v0 is
given instead of v_ff, t_ep); ``altitude_loss_m``, the height fallen over the same span, the
integral of the speed (vertical fall: the IPM's speed is along the vertical trajectory):

- early pressurization, closed form of Eq. (8)'s ``m dv/dt = W - 1/2 rho Sigma0 v^2``:
  ``v_T [t_ep + 2 tau ln((1 - A e) / (1 - A))]``, ``tau = m / (rho Sigma0 v_T)``,
  ``e = exp(-t_ep / tau)``, A as in Eq. (8) (only the slider-descent part when v0 is given);
- slider descent: ``v0^2 / g * int_0^tau_f V dtau``, carried by the batch solver as one more
  Taylor series of the same solve (the ``distance`` of :func:`chute.core.batch.solve_batch`).

The early-pressurization peak criterion is chute.simulation.diagnose's warning: a sample counts as
"peak at line stretch" when ``(1/2 rho Sigma0 v_ff^2 - W) / (m G0) > a_max_g``.

Randomness: dispersed input j has its own stream ``SeedSequence(seed, spawn_key=(3, j))``
(PCG64), whose i-th number is sample i's, so sample i is the same whatever the chunking or
scheduler. With a rank correlation the numbers become standard normals correlated through the
Cholesky factor of the Gaussian copula (Pearson ``2 sin(pi rho_S / 6)`` for the Spearman rank
correlation ``rho_S`` asked), mapped back to uniforms; each input then takes its inverse CDF.
Sobol' indices use the independent stream ``spawn_key=(2,)``, on the independent marginals
(Sobol' indices assume independent inputs: a rank correlation is ignored there, and the JSON
says so).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from chute.core.results import Result
from chute.errors import InputError
from chute.io.files import FileSource
from chute.studies.dispersion.inputs import count_input
from chute.studies.dispersion.samples import (  # noqa: F401  (re-exported)
    isa_density_many,
    scenario_arrays,
    uniforms,
)
from chute.studies.dispersion.spec import (  # noqa: F401  (re-exported)
    DEFAULT_CHUNK,
    DEFAULT_PERCENTILES,
    DEFAULT_SENSITIVITY_N,
    INPUTS,
    DispersionSpec,
    Nominal,
    make_spec,
)
from chute.studies.dispersion.stats import (
    EXACT_MAX,
    EXPONENTS,
    OUTPUTS,
    Accumulator,
    chunk_stats,
    sobol_indices,
    wilson_interval,
)


def chunk_task(spec: DispersionSpec, start: int, stop: int, parallel: bool = True):
    """Sample, solve and reduce samples start..stop-1 to :class:`ChunkStats` (a Dask task):
    the uniforms, then one pass of :func:`chute.studies.dispersion.kernel.disperse` over blocks of
    samples (inputs, solve, counts and histograms while a block is in cache)."""
    return reduce_uniforms(spec, uniforms(spec, start, stop, parallel), parallel)


def reduce_uniforms(spec: DispersionSpec, u: np.ndarray, parallel: bool = True):
    """Inputs, solve and :class:`ChunkStats` of the samples whose uniforms are ``u``."""
    from chute.studies.dispersion.kernel import disperse
    from chute.studies.dispersion.samples import kernel_args

    counts = disperse(
        u,
        kernel_args(spec),
        with_distance=spec.altitude_loss,
        limits_g=spec.limits_g,
        exponents=EXPONENTS,
        keep_values=spec.n <= EXACT_MAX,
        parallel=parallel,
    )
    return chunk_stats(counts)


@dataclass(frozen=True)
class DispersionResult(Result):
    """Statistics of a dispersion run.

    Attributes
    ----------
    spec : DispersionSpec  What was run.
    counts : dict  ``samples``, ``ok``, ``not_reached``, ``invalid``, ``failed``.
    percentiles : dict  output -> {"50": value, ...} over the solved samples [SI / g].
    exceedance : list of dict  Per limit: ``limit_g``, ``p``, ``ci_low``, ``ci_high`` (Wilson
        95 %), ``count`` (samples with a_max_g > limit) and ``n`` (solved samples it rests on).
    peak_at_line_stretch_fraction : float or None  Share of the solved samples (with v_ff known)
        whose early-pressurization load exceeds the slider-descent peak.
    sensitivity : dict  input -> {first_order, total, first_order_se, total_se}.
    percentile_method : str  "exact" (values kept) or "binned" (log bins, rel. error < 1.2e-4).
    seconds : float  Wall time [s].
    human : dict or None  Percentiles of the human-factors metrics over the first min(N,
        human_n) samples (:func:`chute.studies.dispersion.human.human_summary`).
    values : dict or None  Per-sample outputs (exact mode only; not in the JSON).
    """

    spec: DispersionSpec
    counts: dict
    percentiles: dict
    exceedance: list
    peak_at_line_stretch_fraction: float | None
    sensitivity: dict
    percentile_method: str
    seconds: float
    sensitivity_n: int = 0
    values: dict | None = field(default=None, repr=False, compare=False)
    human: dict | None = None

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``chute dispersion`` (keys of issue 10; SI units in the key names)."""
        sp = self.spec
        return {
            "n": sp.n,
            "seed": sp.seed,
            "percentiles": self.percentiles,
            "exceedance": self.exceedance,
            "peak_at_line_stretch_fraction": self.peak_at_line_stretch_fraction,
            "sensitivity": self.sensitivity,
            "human": self.human,
            "counts": self.counts,
            "percentile_method": self.percentile_method,
            "inputs": {name: d.text for name, d in sp.dists},
            "rank_correlation": [list(t) for t in sp.rank_correlation],
            "sensitivity_n": self.sensitivity_n,
            "sensitivity_note": (
                "Sobol' indices of a_max_g (Saltelli 2010 first order, Jansen total) on "
                "independent marginals"
                + (": the rank correlation is ignored there" if sp.chol is not None else "")
            ),
            "seconds": self.seconds,
        }

    def to_frame(self, table: str = "percentiles"):
        """A table of the result (pandas).

        Parameters
        ----------
        table : str
            ``"percentiles"`` (default): one row an output (``a_max_g``, ``t_max_s``, ...), one
            column a percentile, labelled by its float value (``50.0``, ``99.9``, ...:
            ``df.loc["a_max_g", 99]`` works) [units in the row names];
            ``"exceedance"``: one row a limit (``limit_g``, ``p``, ``ci_low``, ``ci_high``,
            ``count``, ``n``); ``"sensitivity"``: one row a dispersed input (Sobol' indices).
        """
        import pandas as pd

        if table == "percentiles":
            frame = pd.DataFrame.from_dict(self.percentiles, orient="index")
            frame.columns = [float(c) for c in frame.columns]
            return frame
        if table == "exceedance":
            cols = ["limit_g", "p", "ci_low", "ci_high", "count", "n"]
            return pd.DataFrame(self.exceedance, columns=cols)
        if table == "sensitivity":
            cols = ["first_order", "total", "first_order_se", "total_se"]
            return pd.DataFrame.from_dict(self.sensitivity, orient="index", columns=cols)
        raise InputError(
            "table", f"expected 'percentiles', 'exceedance' or 'sensitivity', got {table!r}"
        )

    #: the panels of :meth:`plot`, main first
    PANELS: ClassVar[tuple[str, ...]] = ("a_max histogram", "exceedance", "sensitivity")
    SAVE_DPI: ClassVar[int] = 110

    def plot(self, ax=None):
        """The dispersion figure (``chute dispersion --plot``): a_max histogram, exceedance with
        the limits, Sobol' indices. ``ax``: None (a new figure), one Axes (the histogram) or
        three Axes (:attr:`PANELS`); returns what was drawn on."""
        from chute.plotting.dispersion import plot_dispersion

        return plot_dispersion(self, ax=ax)

    def save_figure(self, path) -> None:
        """Deprecated: :meth:`save` (which takes png, pdf or svg from the suffix)."""
        import warnings

        warnings.warn(
            "DispersionResult.save_figure is deprecated; use .save", DeprecationWarning, 2
        )
        self.save(path)


def _key(q: float) -> str:
    return f"{q:g}"


def run_dispersion(
    spec: DispersionSpec,
    *,
    chunk_size: int = DEFAULT_CHUNK,
    scheduler: Any = None,
    progress: Callable[[int], None] | None = None,
    sensitivity_n: int = DEFAULT_SENSITIVITY_N,
    timeout: float = 30.0,
    keep_values: bool = False,
    human_n: int | None = None,
) -> DispersionResult:
    """Run a dispersion study chunk by chunk (locally or on Dask) and reduce it.

    Parameters
    ----------
    spec : DispersionSpec  The study.
    chunk_size : int  Samples per chunk (per Dask task).
    scheduler : str or distributed.Client, optional  Dask scheduler (as in chute sweep).
    progress : callable, optional  Called with the number of samples of each finished chunk.
    sensitivity_n : int  Base sample size of the Sobol' indices (N (d + 2) more solves); 0 skips.
    timeout : float  Time to connect to the scheduler [s].
    keep_values : bool  Keep the per-sample outputs in the result (exact mode only).
    human_n : int, optional  Human-factors metrics over the first min(N, human_n) samples
        (default :data:`chute.studies.dispersion.human.HUMAN_N`; 0 skips; ~10 ms a sample).
    """
    from chute.studies.dispersion import human as dispersion_human
    from chute.studies.sweep import iter_chunks

    t0 = time.perf_counter()
    acc = Accumulator(spec.limits_g)
    if scheduler is None:  # each chunk on all cores, one after the other
        from chute.studies.sweep import chunk_bounds

        chunks = (chunk_task(spec, a, b) for a, b in chunk_bounds(spec.n, chunk_size))
    else:
        chunks = iter_chunks(spec, chunk_size, scheduler, timeout=timeout, task=chunk_task)
    from chute import budget

    for cs in chunks:
        budget.check()  # a deadline of the caller (chute serve's request): stop between chunks
        acc.add(cs)
        if progress is not None:
            progress(cs.n)
    st = acc.status_counts
    n_ok = int(st[0])
    counts = {
        "samples": acc.n,
        "ok": n_ok,
        "not_reached": int(st[1]),
        "invalid": int(st[2]),
        "failed": int(st[3]),
    }
    pct = {
        name: dict(
            zip(map(_key, spec.percentiles), acc.percentiles(name, spec.percentiles), strict=True)
        )
        for name in OUTPUTS
    }
    exc = []
    exceed = acc.exceed if acc.exceed is not None else np.zeros(len(spec.limits_g), np.int64)
    for lim, c in zip(spec.limits_g, exceed, strict=True):
        lo, hi = wilson_interval(int(c), n_ok)
        exc.append(
            {
                "limit_g": lim,
                "p": int(c) / n_ok if n_ok else math.nan,
                "ci_low": lo,
                "ci_high": hi,
                "count": int(c),
                "n": n_ok,
            }
        )
    frac = acc.ep_peak / acc.ep_known if acc.ep_known else None
    sens = sensitivity(spec, sensitivity_n) if sensitivity_n and spec.dists else {}
    human_n = dispersion_human.HUMAN_N if human_n is None else int(human_n)
    if human_n < 0:
        raise InputError("human_n", f"must be >= 0, got {human_n}")
    human = dispersion_human.human_summary(spec, human_n)
    values = None
    if keep_values:
        values = {"a_max_hist": _coarse_hist(acc)}
        if acc.values is not None:
            values.update({name: acc.values_of(name) for name in OUTPUTS})
    return DispersionResult(
        spec,
        counts,
        pct,
        exc,
        frac,
        sens,
        "exact" if acc.values is not None else "binned",
        time.perf_counter() - t0,
        sensitivity_n if spec.dists else 0,
        values,
        human,
    )


def _coarse_hist(acc: Accumulator, bins: int = 200) -> tuple[np.ndarray, np.ndarray] | None:
    """(edges [g], counts) of a_max_g on ``bins`` bins, from kept values or the fine bins."""
    from chute.studies.dispersion.stats import bin_edges_of

    if acc.values is not None:
        v = acc.values_of("a_max_g")
        v = v[np.isfinite(v)]
        if not v.size:
            return None
        counts, edges = np.histogram(v, bins=bins)
        return edges, counts
    if acc.hist is None:
        return None
    fine = acc.hist["a_max_g"][1:-1]
    fine_edges = bin_edges_of("a_max_g")
    nz = np.flatnonzero(fine)
    if not nz.size:
        return None
    i0, i1 = int(nz[0]), int(nz[-1]) + 1
    step = max(1, -(-(i1 - i0) // bins))
    i1 = min(fine.size, i0 + step * (-(-(i1 - i0) // step)))
    starts = np.arange(i0, i1, step)
    counts = np.add.reduceat(fine[i0:i1], starts - i0)
    edges = np.append(fine_edges[starts], fine_edges[i1])
    return edges, counts


def sensitivity(spec: DispersionSpec, n: int, parallel: bool = True) -> dict[str, dict[str, float]]:
    """Sobol' indices of a_max_g for each dispersed input (independent marginals)."""
    rng = np.random.default_rng(np.random.SeedSequence(spec.seed, spawn_key=(2,)))

    def model(u):
        from chute import budget
        from chute.studies.dispersion.kernel import disperse
        from chute.studies.dispersion.samples import kernel_args

        args = kernel_args(spec)
        out = []
        step = 1 << 16  # in pieces: the caller's deadline (chute.budget) is checked between them
        for a in range(0, max(u.shape[1], 1), step):
            budget.check()
            res = disperse(
                np.ascontiguousarray(u[:, a : a + step]),
                args,
                with_distance=False,
                limits_g=(),
                exponents=EXPONENTS,
                keep_values=True,
                parallel=parallel,
            )
            out.append(np.where(res.status == 0, res.values[0], np.nan))
        return np.concatenate(out) if out else np.empty(0)

    s = sobol_indices(model, len(spec.dists), int(n), rng)
    return {
        name: {k: float(s[k][j]) for k in ("first_order", "total", "first_order_se", "total_se")}
        for j, name in enumerate(spec.names)
    }


def dispersion_study(
    scenario: dict[str, Any],
    *,
    n: int,
    seed: int,
    limit=(),
    rank_correlation=None,
    altitude_loss: bool = True,
    chunk_size: int = DEFAULT_CHUNK,
    sensitivity_n: int = DEFAULT_SENSITIVITY_N,
    human_n: int | None = None,
    scheduler: Any = None,
    scheduler_timeout: Any = "30 s",
    progress: bool | Callable[[int], None] | None = None,
    files: FileSource | None = None,
) -> DispersionResult:
    """A dispersion study from quantities with units and distribution strings (the inputs of
    ``chute.api.dispersion``; errors name those keywords).

    Parameters
    ----------
    scenario : dict  Keywords of :func:`chute.scenario.resolve_inputs` (quantities with units);
        any of :data:`INPUTS` may hold a distribution string.
    n, seed : int  Samples (>= 1) and seed (>= 0).
    limit : sequence of quantity  Exceedance limits on a_max [e.g. "5 g"].
    rank_correlation : sequence of 'A,B=RHO' or dict, optional  Spearman rank correlations.
    altitude_loss : bool  Compute the altitude loss (about 10 % of the solve's time).
    chunk_size : int  Samples per chunk (>= 1; 0 takes :data:`DEFAULT_CHUNK`).
    sensitivity_n : int  Base sample of the Sobol' indices (>= 0; 0 skips).
    human_n : int, optional  Human-factors metrics over the first min(n, human_n) samples.
    scheduler : str, optional  Dask scheduler address.
    scheduler_timeout : quantity  Time to connect to the scheduler [e.g. "30 s"].
    progress : bool or callable, optional  True: a progress bar on stderr; False: none; None:
        a bar only when stderr is a terminal; a callable: no bar, and ``progress(samples)`` is
        called as things happen (with the samples of each finished chunk).
    files : chute.io.files.FileSource, optional  Where ``empirical(FILE, ...)`` and
        ``flysight(FILE)`` read FILE: None is the file system
        (:class:`~chute.io.files.LocalFiles`); ``chute serve`` passes
        :class:`~chute.io.files.Uploads` (only the request's files, by name).
    """
    import sys

    from chute.studies.dispersion.inputs import spec_from_scenario
    from chute.units import parse_quantity

    spec = spec_from_scenario(
        scenario,
        n=n,
        seed=seed,
        limits=limit,
        rank_correlation=rank_correlation,
        altitude_loss=bool(altitude_loss),
        files=files,
    )
    chunk = count_input(chunk_size, "chunk_size") or DEFAULT_CHUNK  # 0: the default, as ever
    if chunk < 1:
        raise InputError("chunk_size", f"must be >= 1, got {chunk}")
    sens = count_input(sensitivity_n, "sensitivity_n")
    if sens < 0:
        raise InputError("sensitivity_n", f"must be >= 0, got {sens}")
    human = None if human_n is None else count_input(human_n, "human_n")
    if human is not None and human < 0:
        raise InputError("human_n", f"must be >= 0, got {human}")
    timeout = parse_quantity(scheduler_timeout, "scheduler_timeout", "time")
    if progress is None:
        progress = sys.stderr.isatty()
    bar = None
    if progress is True:
        from tqdm import tqdm

        bar = tqdm(total=spec.n, unit="sample", unit_scale=True, file=sys.stderr)
        progress = bar.update
    try:
        return run_dispersion(
            spec,
            chunk_size=chunk,
            scheduler=scheduler,
            progress=progress or None,
            sensitivity_n=sens,
            timeout=timeout,
            keep_values=True,
            human_n=human,
        )
    finally:
        if bar is not None:
            bar.close()
