"""Human-factors metrics under a dispersion: percentiles over a fixed subsample of its samples.

The metrics of :func:`chute.methods.human.model_opening_human` (peak g, time above 3 g and 5 g,
filtered onset rate, DRI, opening time and altitude loss from line stretch) need the whole
history a(t), v(t), Sigma(t) of an opening, which the batch solver does not keep. So they are
computed exactly as ``chute simulate`` computes them (``chute.solve_ipm`` at its default
tolerance and sampling, then ``model_opening_human`` with its defaults: fill fraction 1, 3 Hz
onset filter) on **the first** ``min(N, human_n)`` **samples of the dispersion itself** (sample
indices 0..n-1, default n = :data:`HUMAN_N` = 500). Samples are drawn in seeded blocks
(:func:`chute.studies.dispersion.samples.uniforms`), so these are the same samples, and the
numbers the same, whatever the chunking or scheduler of the main run.

Cost: ~10 ms per sample on one core (a SciPy DOP853 solve and the metrics), i.e. a fixed
~5 s for 500 samples, whatever N. The 99th percentile of 500 samples rests on the 5 largest
values: read it as an estimate (its rank uncertainty is about +-2 samples).
"""

from __future__ import annotations

import math

import numpy as np

from chute import budget
from chute.methods.human import HUMAN_KEYS  # the metrics: the keys of the human object

#: Default subsample size of the human metrics (the first min(N, HUMAN_N) samples).
HUMAN_N = 500
#: Percentiles of the human metrics reported [0-100].
HUMAN_PERCENTILES = (50.0, 90.0, 99.0)


def _at(a, i: int) -> float | None:
    if a is None:
        return None
    return float(a if np.ndim(a) == 0 else a[i])


def sample_metrics(x: dict, i: int):
    """:class:`~chute.methods.human.HumanMetrics` of sample i of the SI inputs ``x`` (the dict
    of :func:`chute.studies.dispersion.samples.scenario_arrays`), as ``chute simulate`` computes
    them; raises InputError or ModelError for a sample the IPM cannot solve."""
    from chute.core.solve import IPMParameters, solve_ipm
    from chute.methods.human import model_opening_human

    p = IPMParameters(
        weight=_at(x["weight"], i),
        density=_at(x["density"], i),
        v0=_at(x["v0"], i),
        k=_at(x["k"], i),
        sigma0=_at(x["sigma0"], i),
        sigma_f=_at(x["sigma_f"], i),
        mass=_at(x["mass"], i),
    )
    s = solve_ipm(p, deadline=budget.solve_deadline())
    v_ff, t_ep = _at(x["v_ff"], i), _at(x["t_ep"], i)
    if not (math.isfinite(v_ff) and math.isfinite(t_ep)):
        v_ff = t_ep = None  # v0 given: metrics from the start of slider descent
    return model_opening_human(p, v_ff, t_ep, s.t, s.v, s.a, s.sigma)


def human_values(spec, n: int) -> tuple[dict[str, np.ndarray], int]:
    """Per-sample human metrics of samples 0..n-1 of ``spec`` ({key: array}, NaN for a sample
    that failed) and the number of failures."""
    from chute.errors import InputError, ModelError
    from chute.studies.dispersion.samples import scenario_arrays, uniforms

    x = scenario_arrays(spec, uniforms(spec, 0, n))
    out = {k: np.full(n, np.nan) for k in HUMAN_KEYS}
    failed = 0
    for i in range(n):
        budget.check()  # the caller's deadline (chute serve's request), if any
        try:
            d = sample_metrics(x, i).to_dict()
        except (InputError, ModelError):
            failed += 1
            continue
        for k in HUMAN_KEYS:
            if d[k] is not None:
                out[k][i] = d[k]
    return out, failed


def human_summary(spec, n: int = HUMAN_N) -> dict | None:
    """The ``human`` object of the dispersion JSON: for each metric of :data:`HUMAN_KEYS`
    {"50", "90", "99"} over the first min(N, n) samples, with the subsample's size (``n``),
    failures and description; None when n is 0."""
    m = min(int(spec.n), int(n))
    if m <= 0:
        return None
    values, failed = human_values(spec, m)
    out: dict = {}
    for k in HUMAN_KEYS:
        v = values[k][np.isfinite(values[k])]
        out[k] = {
            f"{q:g}": (float(np.percentile(v, q)) if v.size else None) for q in HUMAN_PERCENTILES
        }
    out["n"] = m - failed
    out["failed"] = failed
    out["subsample"] = (
        f"the first {m} samples of the dispersion (indices 0..{m - 1}, min(N, {int(n)})), each "
        "solved by chute.solve_ipm and chute.methods.human.model_opening_human as in chute "
        "simulate; percentiles by linear interpolation"
    )
    return out
