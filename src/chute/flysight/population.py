"""A folder of FlySight jumps: every jump analysed in parallel, a summary, and prediction skill.

Prediction (``reference``): K is fitted on the reference jump (GNSS speed + IMU); every other jump
is predicted with the same Sigma0, Sigma_f and W, with K scaled by its own air density,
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
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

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


def _run(jobs: list[tuple], workers: int | None, progress: bool, desc: str) -> list[tuple]:
    n = min(workers or os.cpu_count() or 1, len(jobs))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), desc=desc, unit="jump", file=None, leave=False)
    out = []
    if n <= 1:
        for job in jobs:
            out.append(_one(job))
            if bar is not None:
                bar.update()
    else:
        from chute.workers import die_with_parent

        with ProcessPoolExecutor(max_workers=n, initializer=die_with_parent) as ex:
            for r in ex.map(_one, jobs):
                out.append(r)
                if bar is not None:
                    bar.update()
    if bar is not None:
        bar.close()
    return out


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
    ks = [j["k"] for j in ok if not j["at_bound"]]
    logk = np.log(np.asarray(ks, float)) if ks else np.empty(0)
    kinds = {"free_fall": 0, "hop_and_pop": 0}
    for j in ok:
        kinds[j["kind"]] += 1
    return {
        "n_files": len(jumps),
        "n_analysed": len(ok),
        "n_errors": len(jumps) - len(ok),
        "kinds": kinds,
        "k": {
            **_stats(ks),
            "geometric_sd": float(np.exp(np.std(logk))) if logk.size > 1 else None,
            "cv": float(np.std(ks) / np.mean(ks)) if len(ks) > 1 else None,
            "n_at_bound": sum(1 for j in ok if j["at_bound"]),
        },
        "r_p": _stats([j["r_p"] for j in ok]),
        "imu_peak_g": _stats([j["imu_peak_g"] for j in ok]),
        "a_max_g_measured": _stats([j["a_max_g_measured"] for j in ok]),
        "main_peak_error": _stats([j["main_peak_error"] for j in ok]),
        "v_ff_m_s": {
            kind: _stats([j["v_ff_m_s"] for j in ok if j["kind"] == kind]) for kind in kinds
        },
    }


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
    meas, model, loo, scaled, bases = [], [], [], [], []
    for p in ok:
        basis = "imu" if p["basis"] == "imu" and reference["basis"] == "imu" else "gnss"
        m, mod = _basis_values(p, basis)
        others = [
            _basis_values(j, "imu" if basis == "imu" and j["basis"] == "imu" else "gnss")[0]
            for j in pop
            if j["file"] != p["file"]
        ]
        ref_m = _basis_values(reference, basis)[0]
        meas.append(m)
        model.append(mod)
        loo.append(float(np.mean(others)) if others else math.nan)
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
    return res


@dataclass(frozen=True)
class PopulationReport:
    """A folder of jumps analysed.

    Attributes
    ----------
    jumps : list of dict  Per-jump JSON (or ``{"file", "error"}``), K free.
    reports : list of FlysightReport  The analysed jumps (for plots).
    reference : dict or None  The reference jump's JSON.
    predictions : list of dict  Per-jump predictions with the reference's K.
    """

    jumps: list
    reports: list = field(repr=False)
    reference: dict | None = None
    predictions: list = field(default_factory=list)

    def to_dict(self) -> dict:
        """The ``chute flysight DIR --json`` object."""
        from chute.flysight.prediction import prediction

        out: dict[str, Any] = {"jumps": self.jumps, "summary": summary(self.jumps)}
        out["prediction"] = prediction(self.jumps)
        if self.reference is not None:
            out["reference"] = self.reference
            out["predictions"] = self.predictions
            out["skill"] = skill(self.reference, self.predictions, self.jumps)
        return out

    def to_frame(self):
        """One row a file (``error`` set for a file that could not be analysed), the scalar
        keys of each jump's JSON."""
        import pandas as pd

        from chute.flysight.report import scalar_items

        return pd.DataFrame([scalar_items(j) for j in self.jumps])

    def plot(self, ax=None):
        """Speed and specific force of every analysed jump, one row each
        (:func:`chute.plotting.flysight.plot_jumps`); returns the Figure, or with ``ax`` (rows of
        two Axes) the Axes."""
        from chute.plotting.flysight import plot_jump, plot_jumps

        if not self.reports:
            raise InputError("track", "no jump was analysed: nothing to plot")
        if ax is None:
            return plot_jumps([r.jump for r in self.reports])
        return [plot_jump(r.jump, row) for r, row in zip(self.reports, ax, strict=False)]


def analyse_flysight_folder(
    folder: str | os.PathLike,
    reference: str | os.PathLike | None = None,
    *,
    workers: int | None = None,
    progress: bool = True,
    **options: Any,
) -> PopulationReport:
    """Analyse every jump below ``folder`` in parallel; with ``reference``, predict the others.

    Parameters
    ----------
    folder : path  Folder of FlySight logs (nested TRACK.CSV + SENSOR.CSV folders, or FS1 CSVs).
    reference : path, optional  The jump whose K predicts the others.
    workers : int, optional  Processes (default: all cores).
    progress : bool  Show a progress bar on stderr.
    **options : str  As :func:`chute.flysight.report.analyse_flysight`.
    """
    folder = Path(folder)
    pairs = tracks_in(folder)
    if not pairs:
        raise InputError("track", f"no FlySight CSV files in {str(folder)!r}")
    results = _run([(t, s, {}, options) for t, s in pairs], workers, progress, "jumps")
    jumps, reports = [], []
    for r in results:
        if r[0] == "ok":
            jumps.append(r[1].to_dict())
            reports.append(r[1])
        else:
            jumps.append({"file": r[1], "error": r[2]})
    if reference is None:
        return PopulationReport(jumps, reports)
    ref_path = Path(reference)
    if not ref_path.is_file():
        raise InputError("reference", f"{str(ref_path)!r} is not a file")
    ref = next(
        (rep for rep in reports if Path(rep.jump.track.path).resolve() == ref_path.resolve()),
        None,
    )
    if ref is None:
        from chute.flysight.report import analyse_flysight

        s = ref_path.with_name("SENSOR.CSV")
        sensor = s if ref_path.name.upper() == "TRACK.CSV" and s.exists() else None
        try:
            ref = analyse_flysight(ref_path, sensor, **options)
        except ChuteError as exc:
            raise InputError("reference", str(exc)) from None
    k_ref, rho_ref = ref.jump.fit.k, ref.jump.fit.canopy.density
    if "k" in ref.jump.fit.at_bound:
        raise InputError(
            "reference",
            f"K of the reference is not determined (K = {k_ref:.3g} at a bound of its search "
            "range): choose another reference jump",
        )
    jobs = []
    for (t, s), rep in zip(pairs, results, strict=True):
        if Path(t).resolve() == ref_path.resolve() or rep[0] != "ok":
            continue
        rho = rep[1].jump.fit.canopy.density
        jobs.append((t, s, {"k_fixed": k_ref * rho / rho_ref, "fit_imu": False}, options))
    preds = []
    for r in _run(jobs, workers, progress, "predictions"):
        if r[0] != "ok":
            preds.append({"file": r[1], "error": r[2]})
            continue
        d = r[1].to_dict()
        preds.append(
            {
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
                "notes": d["notes"],
            }
        )
    return PopulationReport(jumps, reports, ref.to_dict(), preds)
