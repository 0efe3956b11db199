"""The FlySight workflow: one jump or a folder of jumps, from files to the JSON chute prints.

:func:`analyse_flysight` (one jump) and :func:`analyse_flysight_folder` (a population, optionally
with a reference jump whose K predicts the others) are the library entry points; ``chute
flysight`` and the web page call them and print their ``to_dict()``.

Inputs are strings with units, as in :func:`chute.simulation.simulate`: ``weight="190 lbf"``,
``canopy="Sabre 120"``, ``sigma0="16 ft^2"``, ``sigma_f="300 ft^2"``, ``area="120 ft^2"`` (the
planform area S: the canopy resized by the size laws, as in every command; ``cd0`` sets Sigma0 =
cd0 x area), ``density`` or ``altitude`` (default: the ISA at
the deployment hMSL), ``k`` (hold K).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np

from chute.core.results import Result
from chute.errors import InputError, check_positive
from chute.methods.human import HumanMetrics, HumanSettings, human_metrics, legacy_human_keywords

#: Sigma0 / S of the paper's Sabre 150 reference set (20 ft^2 / 150 ft^2): what the size laws give
#: with ``area`` and the default canopy (``cd0`` replaces it).
DEFAULT_CD0 = 20.0 / 150.0
#: Inputs that fix the model (the rest of a scenario, v_ff, t_ep and K, come from the jump).
FIXED_KEYS = ("canopy", "weight", "mass", "density", "sigma0", "sigma_f")
OPTION_KEYS = (
    "canopy", "weight", "mass", "density", "altitude", "temperature_offset", "sigma0", "sigma_f",
    "area", "cd0", "cd_final", "k", "speed", "half_width", "leap_seconds", "model",
    "canopy_mass", "line_frequency", "line_damping", "glide_ratio", "compare_models",
)  # fmt: skip
#: Options of the whole-opening model (``model="sequence"``), passed to its resolver.
SEQUENCE_KEYS = ("canopy_mass", "line_frequency", "line_damping", "glide_ratio")


def resolve_fixed(options: dict, altitude_m: float, density: float | None = None):
    """Weight, density, Sigma0, Sigma_f from the options; returns (FixedInputs, sources, label).

    The options' scenario fields go through the one scenario resolver
    (:meth:`chute.scenario.Scenario.resolve`), as in every command: ``area`` is the planform
    area S and resizes the canopy by the size laws (Sigma0 x scale^2, Sigma_f = cd_final S), with
    the same ``sources`` text. FlySight's own ``cd0`` (with ``area``) sets Sigma0 = cd0 S instead
    of the size law. The air is the option's, else the reference jump's ``density`` [kg/m^3],
    else the ISA at the deployment's ``altitude_m`` [m].

    ``label`` is the catalog canopy whose values were used, or ``"custom"`` when Sigma0 and
    Sigma_f both came from the options (or from ``area``) and no ``canopy`` was named.
    ``sources`` lists only the inputs the model uses.
    """
    from chute.flysight.fit import FixedInputs
    from chute.scenario import SCENARIO_FIELDS, Scenario
    from chute.units import SI, parse_dimensionless, parse_quantity

    o = {k: v for k, v in options.items() if v is not None}
    if "cd0" in o and "area" not in o:
        raise InputError("cd0", "needs area")
    fields = {k: o[k] for k in SCENARIO_FIELDS if k in o}
    src_extra = {}
    if "cd0" in o:
        if "sigma0" in o:
            raise InputError("cd0", "give sigma0 or cd0 (Sigma0 = cd0 x area), not both")
        cd0 = check_positive("cd0", parse_dimensionless(o["cd0"], "cd0"))
        fields["sigma0"] = SI(cd0 * parse_quantity(o["area"], "area", "area"))
        src_extra["sigma0"] = f"area x cd0 {cd0:.4g}"
    if density is not None:
        fields.pop("altitude", None)
        fields["density"] = SI(density)
    elif "density" not in fields and "altitude" not in fields:
        fields["altitude"] = SI(altitude_m)
    res = Scenario(**fields).resolve()
    sources = {k: v for k, v in res.sources.items() if k in FIXED_KEYS}
    sources.update(src_extra)
    if density is not None:
        sources["density"] = "the reference jump's"
    elif "density" not in o and "altitude" not in o:
        sources["density"] = f"ISA at the deployment hMSL {altitude_m:.0f} m"
    custom = "canopy" not in o and ("area" in o or ("sigma0" in o and "sigma_f" in o))
    label = "custom" if custom else res.reference
    if custom:
        sources.pop("canopy", None)
    if "mass" not in o:
        sources.pop("mass", None)
    p = res.params
    return FixedInputs(p.weight, p.density, p.sigma0, p.sigma_f, p.mass), sources, label


def defaults_used(sources: dict) -> list[str]:
    """The inputs whose value was defaulted (from the reference scenario or the catalog)."""
    return sorted(k for k, v in sources.items() if v == "reference scenario" or "catalog" in v)


@dataclass(frozen=True)
class FlysightReport(Result):
    """One analysed jump with the inputs used.

    Attributes
    ----------
    jump : JumpAnalysis  Detection, fit and peaks.
    sources : dict  Where each fixed input came from.
    canopy : str  Catalog canopy used, or ``"custom"``.
    """

    #: the panels of :meth:`plot`, main first
    PANELS: ClassVar[tuple[str, ...]] = ("speed", "specific force")

    jump: Any = field(repr=False)
    sources: dict
    canopy: str
    #: CPU and wall seconds of the stages so far: {"cpu": {stage: s}, "wall": {stage: s}}
    stage_times: dict = field(default_factory=dict, repr=False, compare=False)

    def to_dict(self) -> dict:
        """The ``chute flysight --json`` object of one jump (SI units in the key names)."""
        t0 = _stage_clock()
        d = self._to_dict()
        if d["described"] is False and not d["k_fixed"]:
            # issue 30: a fit that does not describe the opening gives no K (its full fit's K,
            # often at a bound of the search, stays in k_full_fit)
            d.update(k=None, k_sigma=None, k_sd=None, corr_t_ep_k=None)
        from chute.flysight.attribution import jump_attribution

        # why this opening g (issue 30, item 4): against the packaged reference population (a
        # folder's own population replaces it, chute.flysight.population)
        att = jump_attribution(d)
        d["attribution"] = None if att is None else att.to_dict()
        # per-stage times (issue 20): read, detect, fit (with the peaks), report (this method)
        t1 = _stage_clock()
        d["stage_times_s"] = {**self.stage_times.get("cpu", {}), "report": t1[0] - t0[0]}
        d["stage_wall_times_s"] = {**self.stage_times.get("wall", {}), "report": t1[1] - t0[1]}
        return d

    def _to_dict(self) -> dict:
        from chute.io.flysight_parse import utc_iso

        j = self.jump
        op, f, h, pk = j.opening, j.fit, j.fit.history, j.peaks
        skipped = list(j.track.skipped) + (list(j.imu.skipped) if j.imu is not None else [])
        t_sd = f.t_ls + f.t_ep
        t_meas = pk.t_imu_main if math.isfinite(pk.t_imu_main) else pk.t_gnss_peak
        main_err = (
            (pk.model_main_peak_g_smoothed - pk.imu_main_peak_g_smoothed)
            / pk.imu_main_peak_g_smoothed
            if j.imu is not None
            else (pk.a_max_g_model_gnss - pk.a_max_g_gnss) / pk.a_max_g_gnss
        )
        return {
            "file": j.track.path,
            "format": j.track.format,
            "firmware": j.track.firmware,
            "kind": op.kind,
            "free_fall_s": op.free_fall_s,
            "exit_utc": utc_iso(op.t_exit),
            "deployment_utc": utc_iso(op.t_deploy),
            "line_stretch_utc": utc_iso(f.t_ls),
            "end_of_opening_utc": utc_iso(op.t_end),
            "v_ff_m_s": f.v_ff,
            "t_ep_s": f.t_ep,
            "t_ep_sigma_s": f.t_ep_sd,
            "t_ep_sd_s": f.t_ep_sd,
            "v0_m_s": f.v0,
            "v0_sigma_m_s": f.v0_sd,
            "v0_sd_m_s": f.v0_sd,
            "k": f.k,
            "k_sigma": f.k_sd,
            "k_sd": f.k_sd,
            "k_fixed": f.k_fixed,
            "corr_t_ep_k": f.corr_t_ep_k,
            "t_ls_sigma_s": f.t_ls_sd,
            "t_ls_sd_s": f.t_ls_sd,
            "r_p": h.slider_descent.r_p,
            "at_bound": list(f.at_bound),
            "fitted_to": "GNSS speed + IMU |f|" if f.uses_imu else "GNSS speed",
            "model": f.model,
            "imu_peak_g": pk.imu_peak_g,
            "imu_line_stretch_peak_g": pk.imu_line_stretch_peak_g,
            "imu_main_peak_g": pk.imu_main_peak_g,
            "imu_main_peak_g_smoothed": pk.imu_main_peak_g_smoothed,
            "model_main_peak_g_smoothed": pk.model_main_peak_g_smoothed,
            "model_line_stretch_peak_g": pk.model_line_stretch_peak_g,
            "model_peak_at": pk.model_peak_at,
            "main_peak_error": main_err,
            "model_reproduces": _reproduces(main_err, pk),
            "a_max_g_model": float(np.max(h.a_g)),
            "a_max_g_model_slider_descent": h.slider_descent.a_max_g,
            "a_max_g_model_smoothed": j.a_max_g_model_same_basis,
            "a_max_g_measured": j.a_max_g_measured,
            "a_max_g_measured_source": "IMU |f| - 1 g, main peak, mean over +/- half-width"
            if j.imu is not None
            else "GNSS -d|V|/dt",
            "a_max_g_gnss": pk.a_max_g_gnss,
            "a_max_g_model_gnss": pk.a_max_g_model_gnss,
            "basis": "imu" if j.imu is not None else "gnss",
            "imu_gnss_lag_s": j.imu_lag,
            "t_max_s_measured": t_meas - t_sd,
            "t_max_s_model": h.slider_descent.t_max_s,
            "opening_duration_s": op.duration,
            "model_opening_duration_s": h.t_end,
            "model_slider_descent_s": h.slider_descent.t_f_s,
            "speed_fitted": op.speed_kind,
            "fit_rms_m_s": f.rms,
            "fit_rms_imu_g": f.rms_imu_g,
            "fit_points": f.n_points,
            "fit_imu_points": f.n_imu_points,
            "free_fall_a_rms_g": op.free_fall_a_rms_g,
            "altitude_m": op.altitude_m,
            "gnss_rows_filtered": op.n_filtered,
            "smoothing": f"slope of a line over +/- {op.half_width:g} s (GNSS); mean over "
            f"+/- {op.half_width:g} s (IMU)",
            "canopy": self.canopy,
            "inputs": {
                "weight_n": j.given.weight,
                "density_kg_m3": j.given.density,
                "sigma0_m2": j.given.sigma0,
                "sigma_f_m2": j.given.sigma_f,
                "payload_drag_area_m2": j.payload_drag_area,
            },
            "sources": self.sources,
            "defaults_used": defaults_used(self.sources),
            "skipped_rows": {
                "track": len(j.track.skipped),
                "sensor": len(j.imu.skipped) if j.imu is not None else 0,
                "examples": [f"line {s.line}: {s.reason}" for s in skipped[:5]],
            },
            "human": jump_human(j).to_dict(),
            **self._stage_keys(j, main_err),
            "notes": list(j.notes) + list(self._plaus(j).notes) + _model_peak_notes(j),
        }

    def _plaus(self, j):
        from chute.flysight.plausibility import check

        f, h = j.fit, j.fit.history
        cda = j.payload_drag_area
        return check(
            k=f.k, r_p=h.slider_descent.r_p, sigma0=f.canopy.sigma0 - cda, t_ep=f.t_ep,
            canopy_label=self.canopy, sigma_f=j.given.sigma_f, k_fixed=f.k_fixed,
        )  # fmt: skip

    def _stage_keys(self, j, main_err: float) -> dict:
        """Issue 21's keys: measured stages, the sensor basis, opening_g, plausibility."""
        from chute.flysight.sequence import path_angle
        from chute.flysight.signals import quality_filter
        from chute.io.flysight_parse import utc_iso

        st, sens, og = j.stages, j.sensor, j.opening_g
        pl = self._plaus(j)
        try:
            gam = math.degrees(path_angle(quality_filter(j.track)[0], j.opening.t_deploy))
        except (ValueError, IndexError):
            gam = None
        return {
            "path_angle_deg": gam,
            "opening_g": og.g,
            "opening_g_basis": og.basis,
            "opening_g_utc": utc_iso(og.utc_s) if math.isfinite(og.utc_s) else None,
            "model_opening_g": og.model_g,
            "opening_g_gnss": og.gnss_g,
            "model_opening_g_gnss": og.gnss_model_g,
            "opening_g_raw": og.raw_g if math.isfinite(og.raw_g) else None,
            "opening_g_sd": og.sd_g if math.isfinite(og.sd_g) else None,
            "opening_g_sampling": None
            if og.sampling is None
            else {**og.sampling.to_dict(), "estimate_g": og.estimate_g, "bias_subtracted": True},
            "main_peak_error_basis": "smoothed: IMU |f| and the model at the IMU times, both "
            "averaged over +/- half-width"
            if j.imu is not None
            else "GNSS: -d|V|/dt vs the model speed differentiated alike",
            "main_peak_error_sensor": None if sens is None else sens.main_peak_error,
            "main_peak_time_error_s": None if sens is None else sens.main_peak_time_error_s,
            "model_peak_in_slider_descent": None
            if sens is None
            else sens.model_peak_in_slider_descent,
            "sensor_basis": None if sens is None else sens.to_dict(),
            "stages": None if st is None else st.to_dict(),
            "stages_used": j.stages_used,
            "k_measured_by": "given"
            if j.fit.k_fixed
            else ("imu" if j.fit.uses_imu else "gnss_only"),
            "fit_held_to": list(j.fit.held_to),
            "sigma0_model_m2": j.fit.canopy.sigma0,
            "sigma_sd_model_m2": j.fit.canopy.sigma_sd
            if j.fit.canopy.sigma_sd is not None
            else j.fit.canopy.sigma0,
            "sigma_ls_model_m2": j.fit.canopy.sigma_ls,
            "sigma0_source": "measured (early-pressurization stage)"
            if j.fit.canopy.sigma_sd is not None and j.stages_used
            else "the reference jump's (prediction)"
            if j.model_drag_areas is not None
            else "given (inputs) + the jumper's drag area",
            "plausible": pl.plausible,
            "plausibility": pl.to_dict(),
            **_description_keys(j, pl.plausible),
            "model_selection": None if j.model_selection is None else j.model_selection.to_dict(),
        }

    def to_frame(self):
        """One row: the scalar keys of :meth:`to_dict`."""
        import pandas as pd

        return pd.DataFrame([scalar_items(self.to_dict())])

    def plot(self, ax=None):
        """Speed and specific force, model vs data (:func:`chute.plotting.flysight.plot_jump`).

        ``ax``: None (a new figure), one Axes (the speed panel only), or the pair of
        :attr:`PANELS` (speed, specific force). Returns what was drawn on.
        """
        from chute.core.results import panel_axes
        from chute.plotting.flysight import plot_jump

        axes, out = panel_axes(ax, self.PANELS, figsize=(7.5, 6.5), rows=2)
        plot_jump(self.jump, axes, self.attribution_text())
        return out

    def attribution_text(self) -> str | None:
        """Why this opening g, in words, against the packaged reference population
        (:func:`chute.flysight.attribution.jump_attribution`; None without one)."""
        from chute.flysight.attribution import jump_attribution

        att = jump_attribution(self._to_dict())
        return None if att is None else att.text

    def figure(self):
        """What ``chute flysight --plot`` writes (:func:`chute.plotting.flysight.plot_jumps`)."""
        from chute.plotting.flysight import plot_jumps

        return plot_jumps([self.jump], [self.attribution_text()])


#: ``a_max_g_model`` this many times the model's opening g (1 g off) gets a note [-].
MODEL_PEAK_RATIO_NOTE = 1.5


def _model_peak_notes(j) -> list[str]:
    """A note when ``a_max_g_model`` (instantaneous a/g of the fitted history) exceeds
    MODEL_PEAK_RATIO_NOTE x (``model_opening_g`` - 1 g): two model peaks on different bases."""
    og = j.opening_g
    a_max = float(np.max(j.fit.history.a_g))
    if og is None or not math.isfinite(og.model_g) or og.model_g <= 1.0:
        return []
    if a_max <= MODEL_PEAK_RATIO_NOTE * (og.model_g - 1.0):
        return []
    basis = {
        "imu_lowpass_0.25s": "the 0.25 s moving mean of the IMU |f|",
        "imu_raw_main_peak": "the IMU's sampling",
    }.get(og.basis, f"the GNSS slope over +/- {j.opening.half_width:g} s")
    return [
        f"a_max_g_model {a_max:.2f} g is the model's instantaneous peak a/g; model_opening_g "
        f"{og.model_g:.2f} g is its |f| (1 g included) on the opening g's basis ({basis}), "
        "which flattens a model peak narrower than it: compare the measured opening g with "
        "model_opening_g"
    ]


def _description_keys(j, plausible: bool) -> dict:
    """Issue 30's keys: whether the model describes the main peak, why not, and whether the jump
    is usable for prediction (plausible and described)."""
    desc = j.description
    if desc is None:
        described, why, method = False, "no opening g measured: nothing to describe", "none"
    else:
        described, why, method = desc.described, desc.not_described, desc.method
    return {
        "described": described,
        "not_described": why,
        "described_by": method,
        "k_full_fit": None if desc is None else desc.k_full_fit,
        "usable_for_prediction": bool(described and plausible),
    }


def scalar_items(d: dict) -> dict:
    """The scalar entries of a JSON object (the columns of a per-jump row)."""
    return {k: v for k, v in d.items() if not isinstance(v, dict | list | tuple)}


def _stage_clock() -> tuple[float, float]:
    """(CPU, wall) seconds now: ``time.process_time``, ``time.perf_counter``."""
    import time

    return time.process_time(), time.perf_counter()


#: Relative agreement under which a model peak "reproduces" a measured one [-].
REPRODUCES_WITHIN = 0.2


def _reproduces(main_err: float, pk) -> list[str]:
    """Which measured peaks the model reproduces within REPRODUCES_WITHIN (same bases)."""
    out = []
    if math.isfinite(main_err) and abs(main_err) <= REPRODUCES_WITHIN:
        out.append("main_peak")
    spike = pk.imu_line_stretch_peak_g
    if (
        math.isfinite(spike)
        and abs(pk.model_line_stretch_peak_g - spike) <= REPRODUCES_WITHIN * spike
    ):
        out.append("line_stretch_spike")
    return out


def measured_deceleration(j) -> tuple[np.ndarray, np.ndarray, str]:
    """The measured deceleration over the opening: (t [s, UTC POSIX], a [m/s^2], what it is).

    IMU ``|f| - 1 g`` when a SENSOR.CSV was read, else minus the smoothed derivative of the GNSS
    speed; from 0.5 s before the deployment to the end of the opening.
    """
    from chute.core.constants import G0
    from chute.flysight.signals import (
        imu_deceleration_g,
        smoothed_derivative,
        track_speed,
    )

    op = j.opening
    if j.imu is not None:
        t_all, a_all = j.imu.t, imu_deceleration_g(j.imu) * G0
        kind = "IMU |f| - 1 g"
    else:
        v = track_speed(j.track, op.speed_kind, (op.wind_n, op.wind_e))
        t_all, a_all = j.track.t, -smoothed_derivative(j.track.t, v, op.half_width)
        kind = f"GNSS speed derivative (+/- {op.half_width:g} s)"
    sel = (t_all >= op.t_deploy - 0.5) & (t_all <= op.t_end) & np.isfinite(a_all)
    return t_all[sel], a_all[sel], kind


@legacy_human_keywords
def jump_human(j, *, human_settings: HumanSettings | None = None) -> HumanMetrics:
    """Human-factors metrics (:func:`chute.methods.human.human_metrics`) of a measured jump.

    Line stretch is the fitted ``t_ls``, the end of the opening the detected one; the altitude
    lost between them comes from the GNSS hMSL. ``human_settings``: the onset filter and the
    user's limits (its former keywords ``onset_filter_hz``, ``limit_opening_time`` [s] and
    ``limit_altitude_loss`` [m] still work, deprecated).
    """
    op, fit = j.opening, j.fit
    t, a, kind = measured_deceleration(j)
    h_ls, h_end = np.interp([fit.t_ls, op.t_end], j.track.t, j.track.h_msl)
    h = human_metrics(
        t,
        a,
        t_line_stretch=fit.t_ls,
        t_open=op.t_end,
        human_settings=human_settings,
        notes=(f"FlySight: {kind}; line stretch = fitted t_ls; end = detected end of opening",),
    )
    return replace(h, altitude_loss_m=float(h_ls - h_end))


def _parse_common(options: dict):
    from chute.flysight.types import HALF_WIDTH
    from chute.units import parse_dimensionless, parse_quantity

    half_width = parse_quantity(
        options.get("half_width") or f"{HALF_WIDTH!r} s", "half_width", "time"
    )
    if not 0.05 <= half_width <= 2.0:
        raise InputError("half_width", f"must be between 0.05 s and 2 s, got {half_width:g} s")
    leap = parse_quantity(options.get("leap_seconds") or "0 s", "leap_seconds", "time")
    if not 0.0 <= leap <= 60.0:
        raise InputError("leap_seconds", f"must be between 0 s and 60 s, got {leap:g} s")
    k = options.get("k")
    k = parse_dimensionless(k, "k") if k is not None else None
    if k is not None and not K_RANGE[0] <= k <= K_RANGE[1]:
        raise InputError("k", f"must be between {K_RANGE[0]:g} and {K_RANGE[1]:g}, got {k:g}")
    speed = options.get("speed") or "total"
    return half_width, leap, k, speed


K_RANGE = (1e-4, 10.0)


def _sequence_base(fixed, options: dict):
    """OpeningParameters of the whole-opening model for these fixed inputs (SI) and options."""
    from chute.opening_scenario import resolve_opening

    kw = {
        "weight": f"{fixed.weight!r} N",
        "density": f"{fixed.density!r} kg/m^3",
        "sigma0": f"{fixed.sigma0!r} m^2",
        "sigma_f": f"{fixed.sigma_f!r} m^2",
        "v_ff": "50 m/s",  # placeholders: v_ff, t_ep and K are set from the jump
        "t_ep": "1 s",
        **{key: options[key] for key in SEQUENCE_KEYS if options.get(key) is not None},
    }
    if fixed.mass is not None:
        kw["mass"] = f"{fixed.mass!r} kg"
    return resolve_opening(**kw)[1]


def analyse_flysight(
    track: str | os.PathLike,
    sensor: str | os.PathLike | None = None,
    *,
    k_fixed: float | None = None,
    density_si: float | None = None,
    fit_imu: bool = True,
    auto_sensor: bool = True,
    model_drag_areas: tuple[float, float, float | None] | None = None,
    **options: Any,
) -> FlysightReport:
    """Analyse one FlySight jump: read, detect, fit the IPM, compare the peaks.

    Parameters
    ----------
    track : path  FlySight 1 or 2 track CSV.
    sensor : path, optional  FlySight 2 SENSOR.CSV (IMU).
    k_fixed : float, optional  Hold K at this SI value (prediction mode) [-].
    density_si : float, optional  Air density to use [kg/m^3] (prediction mode), over the
        ``density``/``altitude`` options.
    fit_imu : bool  Fit the IMU |f| with the GNSS speed (default True).
    model_drag_areas : (float, float, float or None), optional  The model's Sigma0, drag area at
        the start of slider descent and at line stretch (None: a constant Sigma0 before slider
        descent), the jumper's included [m^2] (prediction mode: the reference jump's).
    auto_sensor : bool  Without ``sensor``, use the SENSOR.CSV beside a ``TRACK.CSV`` (a note
        says so), as folder mode does.
    **options : str  The ``chute flysight`` options with underscores, as strings with units
        (``weight``, ``canopy``, ``sigma0``, ``sigma_f``, ``area``, ``cd0``, ``cd_final``,
        ``mass``, ``density``, ``altitude``, ``temperature_offset``, ``k``, ``speed``,
        ``half_width``, ``leap_seconds``).

    Raises
    ------
    InputError  Bad option or file; ModelError  no opening, or the fit cannot reach Sigma_f.
    """
    from chute.flysight.detect import detect_opening
    from chute.flysight.jump import analyse_jump
    from chute.flysight.signals import SPEEDS
    from chute.io.flysight import read_sensor, read_track

    unknown = sorted(set(options) - set(OPTION_KEYS))
    if unknown:
        raise InputError(unknown[0], f"unknown option; accepted: {', '.join(OPTION_KEYS)}")
    half_width, leap, k, speed = _parse_common(options)
    if speed not in SPEEDS:
        raise InputError("speed", f"must be one of {', '.join(SPEEDS)}, got {speed!r}")
    auto_note = None
    if sensor is None and auto_sensor:
        from pathlib import Path

        beside = Path(track).with_name("SENSOR.CSV")
        if Path(track).name.upper() == "TRACK.CSV" and beside.is_file():
            sensor = beside
            auto_note = f"SENSOR.CSV beside the track used: {beside}"
    clock = [_stage_clock()]
    tr = read_track(track, "track")
    imu = read_sensor(sensor, leap, "sensor") if sensor is not None else None
    clock.append(_stage_clock())
    op = detect_opening(tr, speed, imu=imu, half_width=half_width)
    clock.append(_stage_clock())
    fixed, sources, label = resolve_fixed(options, op.altitude_m, density_si)
    kk = k_fixed if k_fixed is not None else k
    model = options.get("model") or "ipm"
    if model not in ("ipm", "sequence"):
        raise InputError("model", f"must be 'ipm' or 'sequence', got {model!r}")
    seq_given = [key for key in SEQUENCE_KEYS if options.get(key) is not None]
    if model == "ipm" and seq_given and options.get("compare_models") != "all":
        raise InputError(seq_given[0], "applies to model 'sequence' only")
    sequence = _sequence_base(fixed, options) if model == "sequence" else None
    from chute.flysight.selection import COMPARE_CHOICES

    cmp = options.get("compare_models") or "default"
    if cmp not in COMPARE_CHOICES:
        raise InputError(
            "compare_models", f"must be one of {', '.join(COMPARE_CHOICES)}, got {cmp!r}"
        )
    j = analyse_jump(
        tr, fixed, imu, speed=speed, k=kk, half_width=half_width, opening=op, fit_imu=fit_imu,
        sequence=sequence, compare_models=cmp, canopy_label=label,
        model_drag_areas=model_drag_areas,
        compare_sequence=_sequence_base(fixed, options) if cmp == "all" else None,
    )  # fmt: skip
    clock.append(_stage_clock())
    if auto_note is not None:
        j = replace(j, notes=(auto_note, *j.notes))
    names = ("read", "detect", "fit")
    times = {
        kind: {n: clock[i + 1][c] - clock[i][c] for i, n in enumerate(names)}
        for c, kind in enumerate(("cpu", "wall"))
    }
    return FlysightReport(j, sources, label, times)
