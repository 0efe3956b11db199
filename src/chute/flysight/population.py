"""A folder of FlySight jumps: every jump analysed in parallel, a summary, and prediction skill.

Prediction (``reference``): K is fitted on the reference jump (GNSS speed + IMU); every other jump
is predicted with the same Sigma0 (and early-pressurization ramp and drag area at the start of
slider descent: the reference's model's, measured on its stages), Sigma_f and W, with K scaled by its own air density,
``K = K_ref rho / rho_ref`` (Eq. 7: K is proportional to rho), with its own v_ff and its own t_ep.
t_ep (with t_ls) is measured on the jump from its **GNSS speed only**, K held: the IMU stays an
independent measurement of the peak, which is what is predicted. Compared are the measured main
peak (IMU |f| - 1 g averaged over +/- half-width, or the GNSS peak without IMU) and the model on
the same basis.

Skill is reported beside two baselines computed on the same jumps in the same run: the mean of
the other jumps' measured peaks (leave-one-out), and the reference's peak times
``(v_ff / v_ff_ref)^2`` (loads scale with dynamic pressure).
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from chute.core.results import Result
from chute.errors import ChuteError, InputError


def tracks_in(folder: Path) -> list[tuple[Path, Path | None]]:
    """FlySight tracks below ``folder`` (nested folders too), each with the SENSOR.CSV beside it
    when it is a FlySight 2 ``TRACK.CSV``."""
    files = sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix.lower() == ".csv")
    out = []
    for p in files:
        if p.name.upper() in ("SENSOR.CSV", "EVENT.CSV"):
            continue
        s = p.with_name("SENSOR.CSV")
        out.append((p, s if p.name.upper() == "TRACK.CSV" and s.exists() else None))
    return out


def _one(job: tuple) -> tuple:
    """Worker: analyse one jump; returns ("ok", report) or ("error", file, message)."""
    from chute.flysight.report import analyse_flysight

    track, sensor, kwargs, options = job
    try:
        return ("ok", analyse_flysight(track, sensor, **kwargs, **options))
    except ChuteError as exc:
        return ("error", str(track), str(exc))


@dataclass(frozen=True)
class RunSettings:
    """Where and how a folder's jobs run.

    Attributes
    ----------
    workers : int or None  Processes (None: one a core).
    progress : bool  Show a progress bar on stderr.
    scheduler : str or distributed.Client or None  Dask scheduler (None: this machine).
    timeout : float  Time to connect to the scheduler [s].
    """

    workers: int | None = None
    progress: bool = False
    scheduler: Any = None
    timeout: float = 30.0

    def to_dict(self) -> dict:
        """JSON object (the scheduler as its text)."""
        sched = self.scheduler
        return {
            "workers": self.workers,
            "progress": self.progress,
            "scheduler": None if sched is None else str(sched),
            "timeout_s": self.timeout,
        }


def _run(
    jobs: list[tuple],
    desc: str,
    run: RunSettings,
    on_result: Callable[[int, tuple], None] | None = None,
) -> list[tuple]:
    """Run ``_one`` on every job (here, in a process pool, or as Dask tasks on
    ``run.scheduler``); returns the results in job order, each also passed to
    ``on_result(index, result)`` as soon as it is done."""
    workers, progress, scheduler, timeout = run.workers, run.progress, run.scheduler, run.timeout
    out: list = [None] * len(jobs)
    if not jobs:
        return out
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), desc=desc, unit="jump", file=sys.stderr, leave=False)

    def done(i: int, r: tuple) -> None:
        out[i] = r
        if on_result is not None:
            on_result(i, r)
        if bar is not None:
            bar.update()

    try:
        if scheduler is not None:
            _run_dask(jobs, scheduler, timeout, done)
            return out
        n = min(workers or os.cpu_count() or 1, len(jobs))
        if n <= 1:
            for i, job in enumerate(jobs):
                done(i, _one(job))
            return out
        from concurrent.futures import ProcessPoolExecutor, as_completed

        from chute.workers import die_with_parent

        with ProcessPoolExecutor(max_workers=n, initializer=die_with_parent) as ex:
            futures = {ex.submit(_one, job): i for i, job in enumerate(jobs)}
            for fut in as_completed(futures):
                done(futures.pop(fut), fut.result())
        return out
    finally:
        if bar is not None:
            bar.close()


def _run_dask(jobs: list[tuple], scheduler: Any, timeout: float, done: Callable) -> None:
    """The jobs as Dask tasks (one a jump; the workers read the files by their paths)."""
    from distributed import as_completed

    from chute.workers import dask_client

    with dask_client(scheduler, timeout) as client:
        futures = client.map(_one, jobs, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        pending = as_completed(futures)
        del futures  # a result is released on the cluster once taken (as_completed lets go)
        for fut in pending:
            done(index[fut.key], fut.result())


def _stats(x: list[float]) -> dict:
    a = np.asarray([v for v in x if v is not None and math.isfinite(v)], float)
    if a.size == 0:
        return {"n": 0}
    p = np.percentile(a, [0, 10, 25, 50, 75, 90, 100])
    return {
        "n": int(a.size),
        "min": float(p[0]),
        "p10": float(p[1]),
        "p25": float(p[2]),
        "median": float(p[3]),
        "p75": float(p[4]),
        "p90": float(p[5]),
        "max": float(p[6]),
        "mean": float(a.mean()),
    }


def summary(jumps: list[dict]) -> dict:
    """Population summary of the per-jump JSON objects (errors counted, not used)."""
    ok = [j for j in jumps if "error" not in j]
    # K of the fits that describe their jump (issue 30: a not-described fit's K is no result)
    ks = [j["k"] for j in ok if not j["at_bound"] and j.get("described", True)]
    logk = np.log(np.asarray(ks, float)) if ks else np.empty(0)
    kinds = {"free_fall": 0, "hop_and_pop": 0}
    for j in ok:
        kinds[j["kind"]] += 1
    return {
        "n_files": len(jumps),
        "n_analysed": len(ok),
        "n_errors": len(jumps) - len(ok),
        "n_described": sum(1 for j in ok if j.get("described")),
        "n_plausible": sum(1 for j in ok if j.get("plausible")),
        "n_usable_for_prediction": sum(1 for j in ok if j.get("usable_for_prediction")),
        "kinds": kinds,
        "k": {
            **_stats(ks),
            "geometric_sd": float(np.exp(np.std(logk))) if logk.size > 1 else None,
            "cv": float(np.std(ks) / np.mean(ks)) if len(ks) > 1 else None,
            "n_at_bound": sum(1 for j in ok if j["at_bound"]),
        },
        "k_by_basis": {
            basis: _stats(
                [
                    j["k"]
                    for j in ok
                    if not j["at_bound"] and j.get("described", True) and _k_basis(j) == basis
                ]
            )
            for basis in ("imu", "gnss_only")
        },
        "r_p": _stats([j["r_p"] for j in ok]),
        "imu_peak_g": _stats([j["imu_peak_g"] for j in ok]),
        "a_max_g_measured": _stats([j["a_max_g_measured"] for j in ok]),
        "main_peak_error": _stats([j["main_peak_error"] for j in ok]),
        "v_ff_m_s": {
            kind: _stats([j["v_ff_m_s"] for j in ok if j["kind"] == kind]) for kind in kinds
        },
        "model_selection": _selection_summary(ok),
    }


def _k_basis(j: dict) -> str:
    """What a jump's K was fitted to: ``"imu"`` (with the IMU |f|) or ``"gnss_only"``."""
    return j.get("k_measured_by") or ("imu" if j.get("fit_imu_points") else "gnss_only")


def _selection_summary(ok: list[dict]) -> dict:
    """Model wins, median delta BIC and main peaks reproduced (:mod:`chute.flysight.selection`)."""
    from chute.flysight.selection import summary as sel_summary

    return sel_summary([j.get("model_selection") for j in ok])


def _errors(pred: np.ndarray, meas: np.ndarray) -> dict:
    e = pred - meas
    ok = np.isfinite(e)
    e, p, m = e[ok], pred[ok], meas[ok]
    if e.size == 0:
        return {"n": 0}
    corr = float(np.corrcoef(p, m)[0, 1]) if e.size >= 3 and np.std(p) > 0 else None
    return {
        "n": int(e.size),
        "median_abs_error_g": float(np.median(np.abs(e))),
        "mean_abs_error_g": float(np.mean(np.abs(e))),
        "median_abs_relative_error": float(np.median(np.abs(e) / np.abs(m))),
        "mean_error_g": float(np.mean(e)),
        "correlation": corr,
    }


def _basis_values(d: dict, basis: str) -> tuple[float, float]:
    """(measured, model) main-peak deceleration of a jump's JSON on ``basis`` [g]."""
    if basis == "imu":  # a jump's JSON, or a prediction entry (whose a_max_g_model is this)
        return d["a_max_g_measured"], d.get("a_max_g_model_smoothed", d.get("a_max_g_model"))
    return d["a_max_g_gnss"], d["a_max_g_model_gnss"]


def skill(reference: dict, predictions: list[dict], population: list[dict]) -> dict:
    """Prediction skill of the model and of the two baselines (module docstring).

    Each jump is compared on its own basis: the IMU main peak when both it and the reference have
    an IMU, else the GNSS peak (the reference's and the other jumps' values taken on the same
    basis). The leave-one-out mean is, by construction, perfectly anti-correlated with the
    measurement (``(S - x)/(n - 1)``): its correlation is reported but says nothing.
    """
    ok = [p for p in predictions if "error" not in p]
    pop = [j for j in population if "error" not in j]
    # each jump's measured peak as the others see it: on the IMU basis where both have an IMU
    on = {
        b: {j["file"]: _basis_values(j, "imu" if b == "imu" and j["basis"] == "imu" else "gnss")[0]
            for j in pop}
        for b in ("imu", "gnss")
    }  # fmt: skip
    meas, model, loo, scaled, bases = [], [], [], [], []
    for p in ok:
        basis = "imu" if p["basis"] == "imu" and reference["basis"] == "imu" else "gnss"
        m, mod = _basis_values(p, basis)
        ref_m = _basis_values(reference, basis)[0]
        meas.append(m)
        model.append(mod)
        loo.append(_mean_of_others(on[basis], p["file"]))
        scaled.append(ref_m * (p["v_ff_m_s"] / reference["v_ff_m_s"]) ** 2)
        bases.append(basis)
    meas_a = np.array(meas, float)
    res = {
        "model": _errors(np.array(model, float), meas_a),
        "baseline_mean_of_others": _errors(np.array(loo, float), meas_a),
        "baseline_v_ff_squared": _errors(np.array(scaled, float), meas_a),
        "n_imu_basis": bases.count("imu"),
        "n_gnss_basis": bases.count("gnss"),
    }
    m = res["model"].get("median_abs_error_g", math.inf)
    res["beats_both_baselines"] = bool(
        ok
        and m < res["baseline_mean_of_others"].get("median_abs_error_g", math.inf)
        and m < res["baseline_v_ff_squared"].get("median_abs_error_g", math.inf)
    )
    res["basis"] = (
        "main-peak deceleration [g]: IMU |f| - 1 g averaged over +/- half-width vs the model at "
        "the IMU sample times averaged alike, when the jump and the reference have an IMU; else "
        "the GNSS -d|V|/dt peak vs the model speed differentiated alike"
    )
    res["opening_g"] = _opening_g_skill(reference, ok, pop)
    return res


def _mean_of_others(values: dict[str, float], file: str) -> float:
    """Mean of ``values`` (by file) without ``file``'s own (nan when no other is left)."""
    n, total = len(values), sum(values.values())
    if file in values:
        n, total = n - 1, total - values[file]
    return total / n if n > 0 else math.nan


def _opening_g_skill(reference: dict, ok: list[dict], pop: list[dict]) -> dict:
    """Skill on the opening-g basis (docs/flysight.md, "Opening g"; with an IMU the raw main
    peak, which keeps the narrow real peak's height, against the model at the IMU sample times
    filtered as the sensor) beside the two baselines on the same basis, on the jumps sharing the
    reference's basis; ``reference_model_over_measured`` says how well the model reproduces the
    reference jump itself."""
    basis = reference.get("opening_g_basis")
    g_ref, m_ref = reference.get("opening_g"), reference.get("model_opening_g")
    use = [p for p in ok if p.get("opening_g_basis") == basis and p.get("model_opening_g")]
    if not (basis and g_ref and m_ref and use):
        return {"n": 0, "note": "no prediction shares the reference's opening-g basis"}
    meas = np.array([p["opening_g"] for p in use], float)
    on_basis = {j["file"]: j["opening_g"] for j in pop if j.get("opening_g_basis") == basis}
    others = [_mean_of_others(on_basis, p["file"]) for p in use]
    v = np.array([p["v_ff_m_s"] / reference["v_ff_m_s"] for p in use], float)
    res = {
        "n": len(use),
        "opening_g_basis": basis,
        "model": _errors(np.array([p["model_opening_g"] for p in use], float), meas),
        "baseline_mean_of_others": _errors(np.array(others, float), meas),
        "baseline_v_ff_squared": _errors(1.0 + (g_ref - 1.0) * v**2, meas),
        "reference_model_over_measured": float(m_ref / g_ref),
    }
    base = ("baseline_mean_of_others", "baseline_v_ff_squared")
    res["beats_both_baselines"] = bool(
        res["model"]["median_abs_error_g"] < min(res[b]["median_abs_error_g"] for b in base)
    )
    return res


#: ``reference="auto"``: choose the reference jump (:func:`choose_reference`).
AUTO = "auto"
#: The population's central range a typical reference's opening g lies in [percentiles].
TYPICAL_RANGE = (10.0, 90.0)


@dataclass(frozen=True)
class ReferenceCheck:
    """How typical a reference jump is of its population (issue 30, item 3).

    Attributes
    ----------
    file : str  The reference's file.
    mode : str  ``"given"`` or ``"auto"`` (:func:`choose_reference`).
    opening_g : float  Its opening g [g].
    percentile : float  Its mid-rank percentile among the population's opening g [%].
    typical_range_g : (float, float)  The population's opening g at :data:`TYPICAL_RANGE` [g].
    plausible, described : bool  Its fit's.
    warnings : tuple of str  One sentence per reason not to trust it (empty: none).
    why : str  With ``"auto"``: why it was chosen.
    basis : str or None  Its opening-g basis (the intervals are on it).
    """

    file: str
    mode: str
    opening_g: float
    percentile: float
    typical_range_g: tuple[float, float]
    plausible: bool
    described: bool
    warnings: tuple[str, ...] = ()
    why: str = ""
    basis: str | None = None

    @property
    def warned(self) -> bool:
        """Whether any warning was given (the intervals are then widened)."""
        return bool(self.warnings)

    def to_dict(self) -> dict:
        """JSON object."""
        return {
            "file": self.file, "mode": self.mode, "opening_g": self.opening_g,
            "percentile": self.percentile, "typical_range_g": list(self.typical_range_g),
            "typical_range_percentiles": list(TYPICAL_RANGE), "plausible": self.plausible,
            "described": self.described, "warnings": list(self.warnings),
            "intervals_widened": self.warned, "why": self.why,
        }  # fmt: skip


def _population_g(jumps: list[dict], basis: str | None) -> np.ndarray:
    """The opening g of the jumps on ``basis`` [g]."""
    return np.array(
        [
            j["opening_g"]
            for j in jumps
            if "error" not in j
            and j.get("opening_g_basis") == basis
            and j.get("opening_g") is not None
            and math.isfinite(j["opening_g"])
        ],
        float,
    )


def check_reference(
    ref: dict, jumps: list[dict], choice: ReferenceCheck | None = None
) -> ReferenceCheck:
    """Warnings on a reference jump: its fit not plausible or not described, its opening g
    outside the population's 10-90 % (:data:`TYPICAL_RANGE`)."""
    from chute.flysight.attribution import mid_rank_percentile

    basis = ref.get("opening_g_basis")
    pop = _population_g(jumps, basis)
    g = float(ref.get("opening_g") or math.nan)
    lo, hi = (float(x) for x in np.percentile(pop, TYPICAL_RANGE)) if pop.size else (math.nan,) * 2
    pct = mid_rank_percentile(g, pop)
    warnings = []
    plausible = bool(ref.get("plausible", True))
    described = bool(ref.get("described", True))
    if not plausible:
        warnings.append(
            "the reference's own fit is not plausible ("
            + "; ".join(ref.get("plausibility", {}).get("notes", []) or ["see its notes"])
            + "): its K carries that to every prediction"
        )
    if not described:
        warnings.append("the model does not describe the reference's opening (described: false)")
    if pop.size >= 5 and math.isfinite(g) and not lo <= g <= hi:
        warnings.append(
            f"the reference's opening g {g:.2f} g is outside the population's "
            f"{TYPICAL_RANGE[0]:g}-{TYPICAL_RANGE[1]:g} % ({lo:.2f}-{hi:.2f} g; its percentile "
            f"{pct:.0f}): an atypical opening makes a biased reference"
        )
    return ReferenceCheck(
        file=ref["file"],
        mode="auto" if choice is not None else "given",
        opening_g=g,
        percentile=pct,
        typical_range_g=(lo, hi),
        plausible=plausible,
        described=described,
        warnings=tuple(warnings),
        why=choice.why if choice is not None else "",
        basis=basis,
    )


def choose_reference(jumps: list[dict]) -> ReferenceCheck:
    """``--reference auto``: the most typical usable jump (plausible, described, K not at a
    bound, on the population's most common opening-g basis), the one nearest the population's
    medians of opening g, v_ff and log K in robust units (each deviation over its median
    absolute deviation, squared and summed).

    Raises
    ------
    InputError  (``reference``) No usable jump.
    """
    from chute.flysight.prediction import usable_for_prediction

    ok = [j for j in jumps if "error" not in j and j.get("opening_g") is not None]
    bases = [j.get("opening_g_basis") for j in ok]
    basis = max(set(bases), key=bases.count) if bases else None
    use = [
        j for j in ok if usable_for_prediction(j) and j.get("opening_g_basis") == basis
        and j.get("k", 0) > 0
    ]  # fmt: skip
    if not use:
        raise InputError(
            "reference", "auto: no plausible, described jump with K determined to choose from"
        )
    cols = np.array([[j["opening_g"], j["v_ff_m_s"], math.log(j["k"])] for j in use], float)
    med = np.median(cols, axis=0)
    mad = np.median(np.abs(cols - med), axis=0)
    mad = np.where(mad > 0, mad, 1.0)
    d2 = np.sum(((cols - med) / mad) ** 2, axis=1)
    best = use[int(np.argmin(d2))]
    why = (
        f"the most typical of {len(use)} usable jumps (plausible, described, K determined): "
        f"opening g {best['opening_g']:.2f} g, v_ff {best['v_ff_m_s']:.1f} m/s, K "
        f"{best['k']:.3g} against the medians {med[0]:.2f} g, {med[1]:.1f} m/s, "
        f"{math.exp(med[2]):.3g}"
    )
    return ReferenceCheck(
        file=best["file"], mode="auto", opening_g=float(best["opening_g"]),
        percentile=math.nan, typical_range_g=(math.nan, math.nan), plausible=True,
        described=True, why=why,
    )  # fmt: skip


def with_intervals(preds: list[dict], jumps: list[dict], check: ReferenceCheck) -> list[dict]:
    """The reference predictions with 50 % and 90 % intervals of the opening g [g].

    Each prediction's interval is its model opening g times the quantiles of the other
    predictions' measured / model ratios (leave-one-out: the reference's bias on this
    population is in them). A warned reference (:class:`ReferenceCheck`) widens them to the
    hull of that interval and the population's own (climatology: the other jumps' opening g),
    so that a biased reference cannot give a narrow wrong answer."""
    from chute.flysight.prediction import interval

    ok = [
        (i, p) for i, p in enumerate(preds) if "error" not in p and p.get("model_opening_g")
        and p.get("opening_g") and p.get("opening_g_basis") == check.basis
    ]  # fmt: skip
    ratio = {i: math.log(p["opening_g"] / p["model_opening_g"]) for i, p in ok}
    pop = {
        j["file"]: j["opening_g"]
        for j in jumps
        if "error" not in j and j.get("opening_g") and j.get("opening_g_basis") == check.basis
    }  # the climatology on the intervals' basis
    out = list(preds)
    for i, p in ok:
        others = np.array([r for k, r in ratio.items() if k != i])
        if others.size < 4:
            continue
        clim = np.array([g for f, g in pop.items() if f != p["file"]], float)
        entry = dict(p)
        for level, key in ((0.5, "interval_50_g"), (0.9, "interval_90_g")):
            lo, hi = (p["model_opening_g"] * math.exp(q) for q in interval(others, level))
            if check.warned and clim.size >= 4:
                c_lo, c_hi = interval(clim, level)
                lo, hi = min(lo, c_lo), max(hi, c_hi)
            entry[key] = [lo, hi]
        entry["interval_widened"] = check.warned
        out[i] = entry
    return out


def interval_coverage(preds: list[dict]) -> dict:
    """Coverage of the reference predictions' intervals (:func:`with_intervals`)."""
    rows = [p for p in preds if "interval_90_g" in p]
    if not rows:
        return {"n": 0}

    def cov(key: str) -> float:
        return float(np.mean([p[key][0] <= p["opening_g"] <= p[key][1] for p in rows]))

    return {
        "n": len(rows),
        "coverage_50": cov("interval_50_g"),
        "coverage_90": cov("interval_90_g"),
    }


@dataclass(frozen=True)
class PopulationReport(Result):
    """A folder of jumps analysed.

    Attributes
    ----------
    jumps : list of dict  Per-jump JSON (or ``{"file", "error"}``), K free.
    reports : list of FlysightReport  The analysed jumps (for plots).
    reference : dict or None  The reference jump's JSON.
    predictions : list of dict  Per-jump predictions with the reference's K.
    duplicates : list of list of str  Files of the same content, each group's reported file
        first (the others are not in ``jumps``).
    reference_check : ReferenceCheck or None  How typical the reference is, its warnings.
    """

    jumps: list
    reports: list = field(repr=False)
    reference: dict | None = None
    predictions: list = field(default_factory=list)
    duplicates: list = field(default_factory=list)
    reference_check: ReferenceCheck | None = None

    def to_dict(self) -> dict:
        """The ``chute flysight DIR --json`` object."""
        s = summary(self.jumps)
        s["n_duplicates"] = sum(len(g) - 1 for g in self.duplicates)
        s["duplicates"] = self.duplicates
        s["notes"] = (
            [
                f"{s['n_duplicates']} file(s) have the same content as another (duplicates): "
                "each analysed and reported once, under the first file of its group in "
                "'duplicates'"
            ]
            if self.duplicates
            else []
        )
        from chute.flysight.attribution import population_attribution

        # why each opening g (issue 30, item 4): against the folder's own usable jumps, in
        # "attribution"'s "jumps" (each jump's own "attribution", computed with it and kept as
        # the per-jump table has it, is against the packaged reference population)
        head, recs = population_attribution(self.jumps)
        if head["reference"].get("compared_with") == "own":
            head["jumps"] = [
                {"file": j["file"], **r.to_dict()}
                for j, r in zip(self.jumps, recs, strict=True)
                if r is not None and "error" not in j
            ]
        out: dict[str, Any] = {"jumps": self.jumps, "summary": s, "attribution": head}
        from chute.flysight.prediction import prediction

        out["prediction"] = prediction(self.jumps)
        if self.reference is not None:
            out["reference"] = self.reference
            out["predictions"] = self.predictions
            out["skill"] = skill(self.reference, self.predictions, self.jumps)
            if self.reference_check is not None:
                out["reference_check"] = self.reference_check.to_dict()
                out["skill"]["opening_g"]["interval_coverage"] = interval_coverage(self.predictions)
        return out

    def to_frame(self):
        """One row a file (``error`` set for a file that could not be analysed), the scalar
        keys of each jump's JSON."""
        import pandas as pd

        from chute.flysight.report import scalar_items

        return pd.DataFrame([scalar_items(j) for j in self.jumps])

    def plot(self, ax=None):
        """Speed and specific force of every analysed jump, one row each
        (:func:`chute.plotting.flysight.plot_jumps`). ``ax``: None (a new figure; returns its
        Axes, one row of two a jump), one Axes (the first jump's speed panel), or a sequence of
        rows of two Axes (speed, specific force), one a jump."""
        from matplotlib.axes import Axes

        from chute.core.results import panel_axes
        from chute.plotting.flysight import plot_jump

        if not self.reports:
            raise InputError("track", "no jump was analysed: nothing to plot")
        if ax is None:
            return self.figure().axes
        if isinstance(ax, Axes):
            axes, out = panel_axes(ax, ("speed", "specific force"), figsize=(7.5, 6.5))
            plot_jump(self.reports[0].jump, axes)
            return out
        rows = list(ax)
        if len(rows) > len(self.reports):
            raise InputError("ax", f"{len(rows)} rows of Axes for {len(self.reports)} jumps")
        texts = self.attribution_texts()
        return [
            plot_jump(r.jump, panel_axes(row, ("speed", "specific force"), (7.5, 6.5))[0], text)
            for r, row, text in zip(self.reports, rows, texts, strict=False)
        ]

    def attribution_texts(self) -> list[str | None]:
        """Why each plotted jump's opening g (one of :attr:`reports` each), against the
        folder's population (:func:`chute.flysight.attribution.population_attribution`)."""
        from chute.flysight.attribution import population_attribution

        _, recs = population_attribution(self.jumps)
        by_file = {j["file"]: r for j, r in zip(self.jumps, recs, strict=True)}
        out = []
        for rep in self.reports:
            r = by_file.get(rep.jump.track.path)
            out.append(None if r is None else r.text)
        return out

    def figure(self):
        """What ``chute flysight DIR --plot`` writes: one row (speed, specific force) a jump."""
        from chute.plotting.flysight import plot_jumps

        if not self.reports:
            raise InputError("track", "no jump was analysed: nothing to plot")
        return plot_jumps([r.jump for r in self.reports], self.attribution_texts())


def _stat_key(path: Path) -> str:
    st = path.stat()
    return f"{os.path.abspath(path)}|{st.st_size}|{st.st_mtime_ns}"


def resume_key(track: Path, sensor: Path | None) -> str:
    """What identifies a jump already done: path, size and mtime of the track (and of the
    SENSOR.CSV beside it)."""
    key = _stat_key(track)
    return key if sensor is None else f"{key}|{_stat_key(sensor)}"


def content_hash(track: Path, sensor: Path | None) -> str:
    """SHA-256 of the jump's files' contents (track, then SENSOR.CSV): equal for duplicates."""
    import hashlib

    h = hashlib.sha256()
    for p in (track, sensor):
        if p is None:
            continue
        h.update(b"\0chute-file\0")
        with open(p, "rb") as fh:
            for block in iter(lambda fh=fh: fh.read(1 << 20), b""):
                h.update(block)
    return h.hexdigest()


def options_key(options: dict) -> str:
    """A short hash of the options (and chute's version) that fix a jump's result: rows of an
    ``--output`` written with other options are not resumed."""
    import hashlib
    import json

    from chute import __version__

    text = json.dumps([__version__, sorted((k, str(v)) for k, v in options.items())])
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _duplicate_note(others: list[str]) -> str:
    return (
        f"same content as {', '.join(others)} (duplicate file{'s' if len(others) > 1 else ''}: "
        "analysed and reported once)"
    )


def analyse_flysight_folder(
    folder: str | os.PathLike,
    reference: str | os.PathLike | None = None,
    *,
    workers: int | None = None,
    progress: bool | None = None,
    scheduler: Any = None,
    timeout: float = 30.0,
    output: str | os.PathLike | None = None,
    resume: bool = False,
    **options: Any,
) -> PopulationReport:
    """Analyse every jump below ``folder`` in parallel; with ``reference``, predict the others.

    Files of the same content (duplicates) are analysed once and reported once, under the first
    of them, with a note; ``summary["duplicates"]`` lists them.

    Parameters
    ----------
    folder : path  Folder of FlySight logs (nested TRACK.CSV + SENSOR.CSV folders, or FS1 CSVs).
    reference : path or "auto", optional  The jump whose K predicts the others; ``"auto"``:
        the most typical usable jump (:func:`choose_reference`).
    workers : int, optional  Processes (default: all cores); unused with ``scheduler``.
    progress : bool, optional  Show a progress bar on stderr (None: when it is a terminal).
    scheduler : str or distributed.Client, optional  Run the jumps as Dask tasks on this
        cluster (its workers must read the files at the same paths).
    timeout : float  Time to connect to the scheduler [s].
    output : path, optional  Per-jump table (.csv or .parquet, :mod:`chute.io.flysight_output`).
    resume : bool  With ``output``: skip the jumps it (or the journal of a killed run) holds.
    **options : str  As :func:`chute.flysight.report.analyse_flysight`.
    """
    from chute.io.flysight_output import check_target

    folder = Path(folder)
    if resume and output is None:
        raise InputError("resume", "needs an output table to resume from")
    target = check_target(output) if output is not None else None
    pairs = tracks_in(folder)
    if not pairs:
        raise InputError("track", f"no FlySight CSV files in {str(folder)!r}")
    if progress is None:
        progress = sys.stderr.isatty()
    run = RunSettings(workers=workers, progress=progress, scheduler=scheduler, timeout=timeout)
    dicts, reports_at, group_of, order = _analyse_jumps(pairs, options, target, resume, run)
    jumps, duplicates = _reported_jumps(dicts, group_of, pairs, order)
    reports = [reports_at[rep] for rep in order if rep in reports_at]
    if reference is None:
        return PopulationReport(jumps, reports, duplicates=duplicates)
    choice = None
    if str(reference) == AUTO:
        choice = choose_reference(jumps)
        reference = choice.file
    ref_rep, ref = _reference_result(Path(reference), order, pairs, group_of, dicts, options)
    preds = _predictions(ref, ref_rep, order, dicts, pairs, options=options, run=run)
    check = check_reference(ref, jumps, choice)
    preds = with_intervals(preds, jumps, check)
    return PopulationReport(
        jumps, reports, ref, preds, duplicates=duplicates, reference_check=check
    )


def _analyse_jumps(
    pairs: list, options: dict, target, resume: bool, run: RunSettings
) -> tuple[dict[int, dict], dict[int, Any], dict[int, tuple[str, list[int]]], list[int]]:
    """Analyse the jumps of ``pairs`` (track, sensor), each content once, resuming from and
    writing to the output table ``target`` (None: no table).

    ``run`` is the :class:`RunSettings` of :func:`_run`. Returns
    ``(dicts, reports_at, group_of, order)``: the JSON of each representative file (by its index
    in ``pairs``), the reports of those analysed now, each representative's content hash and the
    indices of its files, and the representatives in order.
    """
    import contextlib

    from chute.io.flysight_output import jump_rows

    okey = options_key(options)
    with contextlib.ExitStack() as stack:
        table = stack.enter_context(jump_rows(target, okey, resume)) if target else None
        done = table.done if table is not None else {}
        keys = [resume_key(t, s) for t, s in pairs]
        groups = _content_groups(pairs, keys, done)
        dicts, group_of, jobs, job_index = _plan_jobs(groups, pairs, keys, done, options)

        def row(rep: int) -> dict:
            return _table_row(rep, group_of, dicts, pairs, keys, okey)

        reports_at: dict[int, Any] = {}

        def on_result(i: int, r: tuple) -> None:
            rep = job_index[i]
            if r[0] == "ok":
                dicts[rep] = r[1].to_dict()
                reports_at[rep] = r[1]
            else:
                dicts[rep] = {"file": r[1], "error": r[2]}
            if table is not None:
                table.add(row(rep))

        _run(jobs, "jumps", run, on_result)
        order = sorted(dicts)
        if table is not None:
            table.finish([row(rep) for rep in order])
    return dicts, reports_at, group_of, order


def _content_groups(pairs: list, keys: list[str], done: dict) -> dict[str, list[int]]:
    """The files of each content: content hash -> indices in ``pairs`` (the hash of a file the
    table ``done`` holds is read from it)."""
    groups: dict[str, list[int]] = {}  # content hash -> indices of its files
    for i, ((t, s), key) in enumerate(zip(pairs, keys, strict=True)):
        h = done[key]["content_sha256"] if key in done else content_hash(t, s)
        groups.setdefault(h, []).append(i)
    return groups


def _plan_jobs(groups: dict[str, list[int]], pairs: list, keys: list[str], done: dict, options):
    """One representative file per content: the one already done (its JSON read back), else the
    first, to analyse.

    Returns ``(dicts, group_of, jobs, job_index)``: the JSON of the representatives done, each
    representative's (hash, member indices), the jobs of :func:`_run` and their representatives.
    """
    import json

    dicts: dict[int, dict] = {}  # representative index -> jump JSON
    group_of: dict[int, tuple[str, list[int]]] = {}
    jobs, job_index = [], []
    for h, members in groups.items():
        old = next((j for j in members if keys[j] in done), None)
        rep = members[0] if old is None else old
        group_of[rep] = (h, members)
        if old is not None:
            d = json.loads(done[keys[old]]["json"])
            d["file"] = str(pairs[rep][0])
            dicts[rep] = d
        else:
            jobs.append((*pairs[rep], {}, options))
            job_index.append(rep)
    return dicts, group_of, jobs, job_index


def _table_row(
    rep: int,
    group_of: dict[int, tuple[str, list[int]]],
    dicts: dict[int, dict],
    pairs: list,
    keys: list[str],
    okey: str,
) -> dict:
    """The output table's row of representative ``rep``: its scalars, file identity (size
    [bytes], mtime [ns], content hash, duplicates, resume keys), options key and whole JSON."""
    import json

    from chute.flysight.report import scalar_items

    h, members = group_of[rep]
    d, (t, s) = dicts[rep], pairs[rep]
    st = t.stat()
    out = {"file": d["file"], "error": d.get("error"), **scalar_items(d)}
    out.update(
        file_size_bytes=st.st_size,
        file_mtime_ns=st.st_mtime_ns,
        sensor_file=None if s is None else str(s),
        content_sha256=h,
        duplicates=json.dumps([str(pairs[j][0]) for j in members if j != rep]),
        resume_keys=json.dumps([keys[j] for j in members]),
        options_key=okey,
        json=json.dumps(d, allow_nan=True),
    )
    return out


def _reported_jumps(
    dicts: dict[int, dict], group_of: dict, pairs: list, order: list[int]
) -> tuple[list[dict], list[list[str]]]:
    """The jumps' JSON in ``order``, a note on each that has duplicates, and the duplicate lists
    (the reported file first): ``(jumps, duplicates)``."""
    duplicates = []
    jumps = []
    for rep in order:
        d = dicts[rep]
        members = group_of[rep][1]
        if len(members) > 1:
            others = [str(pairs[j][0]) for j in members if j != rep]
            duplicates.append([d["file"], *others])
            d = {**d, "notes": [*d.get("notes", []), _duplicate_note(others)]}
        jumps.append(d)
    return jumps, duplicates


def _reference_result(
    ref_path: Path, order: list[int], pairs: list, group_of: dict, dicts: dict, options: dict
) -> tuple[int | None, dict]:
    """The reference jump's JSON: from the folder's results when it is one of them and was
    analysed, else analysed now. Returns ``(representative index or None, JSON)``.

    Raises
    ------
    InputError  (``reference``) Not a file, its analysis failed, or its K is at a bound.
    """
    if not ref_path.is_file():
        raise InputError("reference", f"{str(ref_path)!r} is not a file")
    ref_rep = next(
        (
            rep
            for rep in order
            if any(pairs[j][0].resolve() == ref_path.resolve() for j in group_of[rep][1])
        ),
        None,
    )
    ref = None
    if ref_rep is not None and "error" not in dicts[ref_rep]:
        ref = dicts[ref_rep]
    else:
        from chute.flysight.report import analyse_flysight

        s = ref_path.with_name("SENSOR.CSV")
        sensor = s if ref_path.name.upper() == "TRACK.CSV" and s.exists() else None
        try:
            ref = analyse_flysight(ref_path, sensor, **options).to_dict()
        except ChuteError as exc:
            raise InputError("reference", str(exc)) from None
    if ref.get("k") is None:
        raise InputError(
            "reference",
            "the model does not describe the reference's opening (described: false: "
            f"{ref.get('not_described')}), so it has no K to predict from: choose another "
            "reference jump, or --reference auto",
        )
    if "k" in ref["at_bound"]:
        raise InputError(
            "reference",
            f"K of the reference is not determined (K = {ref['k']:.3g} at a bound of its search "
            "range): choose another reference jump",
        )
    return ref_rep, ref


def _predictions(
    ref: dict,
    ref_rep: int | None,
    order: list[int],
    dicts: dict,
    pairs: list,
    *,
    options: dict,
    run: RunSettings,
) -> list[dict]:
    """The other jumps predicted with the reference's K, scaled by the density ratio (GNSS only,
    no IMU fit): one dict each (or ``{"file", "error"}``)."""
    k_ref, rho_ref = ref["k"], ref["inputs"]["density_kg_m3"]
    jobs = []
    for rep in order:
        d = dicts[rep]
        if rep == ref_rep or "error" in d:
            continue
        rho = d["inputs"]["density_kg_m3"]
        t, s = pairs[rep]
        held = {"k_fixed": k_ref * rho / rho_ref, "fit_imu": False}
        if ref.get("sigma_sd_model_m2") is not None:
            held["model_drag_areas"] = (
                ref["sigma0_model_m2"],
                ref["sigma_sd_model_m2"],
                ref.get("sigma_ls_model_m2"),
            )
        jobs.append((t, s, held, options))
    preds = []
    for r in _run(jobs, "predictions", run):
        if r[0] != "ok":
            preds.append({"file": r[1], "error": r[2]})
            continue
        preds.append(_prediction_dict(r[1].to_dict()))
    return preds


def _prediction_dict(d: dict) -> dict:
    """The prediction's entry of one jump's JSON ``d``: its speeds [m/s], t_ep [s], K, density
    [kg/m^3], peaks [g] and notes."""
    return {
        "file": d["file"],
        "kind": d["kind"],
        "v_ff_m_s": d["v_ff_m_s"],
        "t_ep_s": d["t_ep_s"],
        "v0_m_s": d["v0_m_s"],
        "k": d["k"],
        "density_kg_m3": d["inputs"]["density_kg_m3"],
        "a_max_g_model": d["a_max_g_model_smoothed"],
        "a_max_g_measured": d["a_max_g_measured"],
        "a_max_g_gnss": d["a_max_g_gnss"],
        "a_max_g_model_gnss": d["a_max_g_model_gnss"],
        "basis": d["basis"],
        "imu_peak_g": d["imu_peak_g"],
        "opening_g": d.get("opening_g"),
        "model_opening_g": d.get("model_opening_g"),
        "opening_g_basis": d.get("opening_g_basis"),
        "notes": d["notes"],
    }
