"""One FlySight jump analysed: detection, the fit, the peaks on like-for-like bases, the jumper's
own drag area. Entry point :func:`analyse_jump` (files and options:
:func:`chute.flysight.report.analyse_flysight`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from chute.core.constants import G0
from chute.core.results import Renamed
from chute.errors import ModelError
from chute.flysight.detect import detect_opening
from chute.flysight.fit import (
    SPIKE_WINDOW,
    FixedInputs,
    Measured,
    OpeningFit,
    StageHeldIPM,
    StagePriors,
    fit_opening,
    fit_samples,
)
from chute.flysight.imu import imu_gnss_lag, imu_peak_g
from chute.flysight.opening_g import SamplingError
from chute.flysight.selection import CanopyContext, FitWindows, ModelFailure, ModelSelection
from chute.flysight.signals import (
    gnss_specific_force_g,
    imu_period,
    moving_mean,
    quality_filter,
    smoothed_derivative,
    track_speed,
)
from chute.flysight.stages import (  # noqa: F401 - PAYLOAD_DRAG_AREA_MAX re-exported
    PAYLOAD_DRAG_AREA_MAX,
    OpeningStages,
    measure_stages,
)
from chute.flysight.stages import payload_drag_area as _payload_drag_area
from chute.flysight.types import HALF_WIDTH, Opening, Record
from chute.io.flysight_records import GnssTrack, ImuRecord


@dataclass(frozen=True)
class Peaks(Record):
    """Measured and model peaks of one opening, on like-for-like bases. Each attribute is named
    as its key in the jump's JSON.

    Attributes
    ----------
    imu_peak_g : float  Raw IMU max |f| over the opening [g], 1 g included (nan without IMU).
    imu_line_stretch_peak_g : float  Raw IMU max |f| within 0.35 s of the fitted line stretch
        [g].
    imu_main_peak_g : float  Raw IMU max |f| after that [g].
    imu_main_peak_g_smoothed : float  Max of the IMU |f| averaged over +/- half_width, after the
        spike window [g]: the basis the model is compared on (a model goes through the line
        oscillation at mid-amplitude).
    model_main_peak_g_smoothed : float  The model |f| at the IMU sample times, averaged alike,
        max after the spike window [g].
    model_line_stretch_peak_g : float  Model max |f| within the spike window (the line-stretch
        load) [g].
    model_peak_at : str  ``"line_stretch"`` or ``"slider_descent"``: where the model's largest
        |f| is.
    t_imu_main : float  Time of the smoothed measured main peak, UTC POSIX [s].
    a_max_g_gnss, t_gnss_peak : float  Peak of -d|V|/dt from GNSS [g] and its time [s].
    a_max_g_model_gnss : float  Model speed differentiated like the GNSS data, peak [g].

    The old names ``imu_spike_g``, ``imu_main_g``, ``imu_main_g_smoothed``,
    ``model_main_g_smoothed``, ``model_spike_g``, ``gnss_a_max_g`` and ``model_a_max_g_gnss``
    are deprecated aliases.
    """

    imu_peak_g: float
    imu_line_stretch_peak_g: float
    imu_main_peak_g: float
    imu_main_peak_g_smoothed: float
    model_main_peak_g_smoothed: float
    model_line_stretch_peak_g: float
    model_peak_at: str
    t_imu_main: float
    a_max_g_gnss: float
    t_gnss_peak: float
    a_max_g_model_gnss: float

    imu_spike_g = Renamed("imu_line_stretch_peak_g")  # the deprecated name, one release
    imu_main_g = Renamed("imu_main_peak_g")  # the deprecated name, one release
    imu_main_g_smoothed = Renamed("imu_main_peak_g_smoothed")  # the deprecated name, one release
    model_main_g_smoothed = Renamed(
        "model_main_peak_g_smoothed"
    )  # the deprecated name, one release
    model_spike_g = Renamed("model_line_stretch_peak_g")  # the deprecated name, one release
    gnss_a_max_g = Renamed("a_max_g_gnss")  # the deprecated name, one release
    model_a_max_g_gnss = Renamed("a_max_g_model_gnss")  # the deprecated name, one release


def peaks(
    track: GnssTrack,
    v: np.ndarray,
    imu: ImuRecord | None,
    op: Opening,
    fit: OpeningFit,
    half_width: float = HALF_WIDTH,
) -> Peaks:
    """Measured and model peaks on the same bases (see :class:`Peaks`)."""
    t = track.t
    win = (t >= op.t_deploy - 0.5) & (t <= op.t_end)
    a_gnss = -smoothed_derivative(t, v, half_width) / G0
    i_g = int(np.argmax(np.where(win, a_gnss, -np.inf)))
    tw = t[win]
    vm = fit.history.speed(tw - fit.t_ls)
    a_m = float(np.max(-smoothed_derivative(tw, vm, half_width) / G0))
    h = fit.history
    model_at = "line_stretch" if h.t[int(np.argmax(h.a_g))] < SPIKE_WINDOW else "slider_descent"
    nan = math.nan
    vals = dict(
        imu_peak_g=nan, imu_line_stretch_peak_g=nan, imu_main_peak_g=nan,
        imu_main_peak_g_smoothed=nan, model_main_peak_g_smoothed=nan, t_imu_main=nan,
    )  # fmt: skip
    tt = np.linspace(-0.1, SPIKE_WINDOW, 40)
    model_spike = float(np.max(fit.specific_force_g(fit.t_ls + tt)))
    if imu is not None:
        sel = (imu.t >= op.t_deploy - 0.5) & (imu.t <= op.t_end)
        ti, fi = imu.t[sel], imu.specific_force_g[sel]
        spike = ti < fit.t_ls + SPIKE_WINDOW
        main = ~spike & (ti >= fit.t_ls)
        fs = moving_mean(ti, fi, half_width)
        fm = moving_mean(ti, fit.specific_force_g(ti), half_width)
        vals["imu_peak_g"] = imu_peak_g(imu, op)
        if np.any(spike):
            vals["imu_line_stretch_peak_g"] = float(np.max(fi[spike]))
        if np.any(main):
            j = int(np.argmax(np.where(main, fs, -np.inf)))
            vals.update(
                imu_main_peak_g=float(np.max(fi[main])),
                imu_main_peak_g_smoothed=float(fs[j]),
                t_imu_main=float(ti[j]),
                model_main_peak_g_smoothed=float(np.max(fm[main])),
            )
    return Peaks(
        **vals,
        model_line_stretch_peak_g=model_spike,
        model_peak_at=model_at,
        a_max_g_gnss=float(a_gnss[i_g]),
        t_gnss_peak=float(t[i_g]),
        a_max_g_model_gnss=a_m,
    )


#: What the sensor basis compares (the ``basis`` of :class:`SensorBasis`).
SENSOR_BASIS = (
    "sensor: raw IMU samples vs the model at the IMU times averaged over one IMU period (no "
    "+/- half-width mean)"
)


@dataclass(frozen=True)
class SensorBasis(Record):
    """The model and the data on the sensor's basis (:func:`sensor_peaks`); None: no IMU sample
    after the line-stretch spike window (then ``model_peak_in_slider_descent`` is None too).

    Attributes
    ----------
    imu_main_peak_g : float or None  Largest raw IMU |f| after the spike window [g].
    model_main_peak_g : float or None  The model's there, on the sensor basis [g].
    main_peak_error : float or None  (model - data) / data [-].
    model_peak_g : float or None  The model's largest |f| on the sensor basis [g].
    model_peak_in_slider_descent : bool or None  Whether that is in slider descent.
    model_slider_descent_peak_s, data_main_peak_s : float or None  The model's slider-descent
        peak and the data's main peak after the fitted line stretch [s].
    main_peak_time_error_s : float or None  Model minus data [s].
    data_main_peak_after_spike : bool or None  The data's main peak after the spike window.
    basis : str  What is compared.
    """

    imu_main_peak_g: float | None = None
    model_main_peak_g: float | None = None
    main_peak_error: float | None = None
    model_peak_g: float | None = None
    model_peak_in_slider_descent: bool | None = None
    model_slider_descent_peak_s: float | None = None
    data_main_peak_s: float | None = None
    main_peak_time_error_s: float | None = None
    data_main_peak_after_spike: bool | None = None
    basis: str = SENSOR_BASIS

    def to_dict(self) -> dict:
        """The ``sensor_basis`` JSON object (only ``basis`` and a None
        ``model_peak_in_slider_descent`` without a main peak)."""
        if self.imu_main_peak_g is None:
            return {"basis": self.basis, "model_peak_in_slider_descent": None}
        out = super().to_dict()
        return {"basis": out.pop("basis"), **out}


@dataclass(frozen=True)
class OpeningG(Record):
    """The jump's one opening g (:func:`opening_g`) and the model's on its basis.

    Attributes
    ----------
    g : float  The opening g [g] (1 g included).
    utc_s : float  Its time, UTC POSIX [s] (nan: none): the low-pass window's centre.
    model_g : float  The model's on the same basis [g].
    basis : str  ``"imu_lowpass_0.25s"`` (:mod:`chute.flysight.opening_g`) or
        ``"gnss_specific_force"``.
    gnss_g, gnss_model_g : float  The data's and the model's on the GNSS basis [g] (every jump
        has it).
    raw_g : float  The largest raw IMU |f| sample after the spike window [g] (the basis
        ``"imu_raw_main_peak"`` before; nan without an IMU).
    sd_g : float  The opening g's sampling uncertainty at the log's IMU rate [g] (nan: not
        estimated, GNSS basis).
    sampling : SamplingError or None  How ``sd_g`` was drawn, its bias (subtracted from ``g``)
        and the raw maximum's error distribution (:func:`chute.flysight.opening_g.sampling_error`).
    estimate_g : float  The low-pass of the samples before the bias is subtracted [g].
    """

    g: float
    utc_s: float
    model_g: float
    basis: str
    gnss_g: float
    gnss_model_g: float
    raw_g: float = math.nan
    sd_g: float = math.nan
    sampling: SamplingError | None = None
    estimate_g: float = math.nan


@dataclass(frozen=True)
class JumpAnalysis:
    """One FlySight jump: detection, fit, measured and model peaks.

    Attributes
    ----------
    track : GnssTrack  The track read (unfiltered).
    imu : ImuRecord or None  The IMU, when a SENSOR.CSV was given.
    opening : Opening  The detection.
    fit : OpeningFit  The IPM fit.
    peaks : Peaks  Measured and model peaks.
    imu_lag : float  IMU-vs-GNSS lag [s] (nan: not determined, or no IMU).
    notes : tuple of str  Detection, fit and comparison notes.
    given : FixedInputs  The canopy's inputs as given (the fit's add the payload drag area).
    payload_drag_area : float  The jumper's own drag area, measured in free fall [m^2].
    """

    track: GnssTrack
    imu: ImuRecord | None
    opening: Opening
    fit: OpeningFit
    peaks: Peaks
    imu_lag: float
    notes: tuple[str, ...]
    given: FixedInputs | None = None
    payload_drag_area: float = 0.0
    #: The measured stages (:func:`chute.flysight.stages.measure_stages`), None if not measured.
    stages: OpeningStages | None = None
    #: Whether the fit was held to the measured stages (t_ls, t_ep, v0; Sigma0 measured).
    stages_used: bool = False
    #: The model and the data on the sensor's basis (:func:`sensor_peaks`).
    sensor: SensorBasis | None = None
    #: The jump's one opening g (:func:`opening_g`).
    opening_g: OpeningG | None = None
    #: IPM vs power law (vs sequence) on the same residuals (:mod:`chute.flysight.selection`).
    model_selection: ModelSelection | None = None
    #: The model's Sigma0 and start-of-slider-descent drag area held from a reference [m^2].
    model_drag_areas: tuple[float, float, float | None] | None = None
    #: Whether the model describes the main peak, and why not (:func:`describe`).
    description: Description | None = None

    @property
    def a_max_g_measured(self) -> float:
        """Measured main-peak deceleration: smoothed IMU |f| - 1 g, else the GNSS peak [g]."""
        if self.imu is not None and math.isfinite(self.peaks.imu_main_peak_g_smoothed):
            return self.peaks.imu_main_peak_g_smoothed - 1.0
        return self.peaks.a_max_g_gnss

    @property
    def a_max_g_model_same_basis(self) -> float:
        """Model main-peak deceleration on the measurement's basis [g]."""
        if self.imu is not None and math.isfinite(self.peaks.model_main_peak_g_smoothed):
            return self.peaks.model_main_peak_g_smoothed - 1.0
        return self.peaks.a_max_g_model_gnss

    def series(self) -> dict:
        """The time series its figure draws (:func:`jump_series`)."""
        return jump_series(self)


def payload_drag_area(
    track: GnssTrack,
    imu: ImuRecord | None,
    op: Opening,
    fixed: FixedInputs,
    half_width: float = HALF_WIDTH,
) -> float:
    """The jumper's own drag area from the second before deployment [m^2], with the weight and
    density of ``fixed`` (:func:`chute.flysight.stages.payload_drag_area`, the method)."""
    return _payload_drag_area(
        track, imu, op, weight=fixed.weight, density=fixed.density, half_width=half_width
    )


@dataclass(frozen=True)
class HeldStages(Record):
    """What a fit held to the measured stages takes from them (:func:`_stages`): drag areas of
    the whole system, the jumper's included [m^2].

    Attributes
    ----------
    sigma0 : float  Early pressurization's drag area (the plateau's, or Eq. 8's from the main
        rise).
    sigma_sd : float or None  The drag area at the start of slider descent.
    t_slider_descent : float  The start of slider descent, UTC POSIX [s].
    sigma_ls : float or None  The drag area at line stretch (None: a constant Sigma0).
    source : str  ``"plateau"`` or ``"main_rise"``.
    """

    sigma0: float
    sigma_sd: float | None
    t_slider_descent: float
    sigma_ls: float | None
    source: str


@dataclass(frozen=True)
class MainRise(Record):
    """Early pressurization read from the main rise (:func:`_main_rise`).

    Attributes
    ----------
    held : HeldStages  The drag areas and the start of slider descent.
    t_ep : float  Early-pressurization time [s].
    v0 : Measured  The GNSS speed at the start of slider descent [m/s].
    """

    held: HeldStages
    t_ep: float
    v0: Measured


@dataclass(frozen=True)
class StageUse(Record):
    """The measured stages and what the fit takes from them (:func:`_stages`).

    Attributes
    ----------
    stages : OpeningStages or None  The measurement (None: not measured).
    priors : StagePriors  The fit's priors from them.
    held : HeldStages or None  Early pressurization's drag areas held in the fit.
    notes : tuple of str
    """

    stages: OpeningStages | None
    priors: StagePriors
    held: HeldStages | None
    notes: tuple[str, ...] = ()


def analyse_jump(
    track: GnssTrack,
    fixed: FixedInputs,
    imu: ImuRecord | None = None,
    *,
    speed: str = "total",
    k: float | None = None,
    half_width: float = HALF_WIDTH,
    opening: Opening | None = None,
    fit_imu: bool = True,
    sequence=None,
    compare_models: str = "default",
    compare_sequence=None,
    canopy_label: str = "custom",
    model_drag_areas: tuple[float, float, float | None] | None = None,
) -> JumpAnalysis:
    """Detect the opening, fit the IPM (K free, or held at ``k``) and compare the peaks.

    Parameters
    ----------
    track : GnssTrack  The FlySight track.
    fixed : FixedInputs  Weight, density, Sigma0, Sigma_f [SI].
    imu : ImuRecord, optional  IMU on the GNSS clock (FlySight 2 SENSOR.CSV).
    speed : str  Speed fitted (see :mod:`chute.flysight.detect`).
    k : float, optional  Hold K (prediction from a reference jump) [-].
    half_width : float  Half-width of the differentiating / averaging window [s].
    opening : Opening, optional  A detection to reuse.
    fit_imu : bool  Fit the IMU |f| with the GNSS speed (False: GNSS only, as in a prediction,
        so that the IMU peak stays an independent measurement).
    sequence : OpeningParameters, optional  Fit the whole-opening model on these parameters
        (weight, masses, density, Sigma0, Sigma_f, lines, glide) instead of the two-stage IPM;
        v_ff, t_ep, K, the path angle and the payload drag area are set from the jump.
    compare_models : str  ``"default"`` (the IPM against the power law), ``"all"`` (and the
        whole-opening sequence model, on ``compare_sequence``'s parameters; slow) or ``"none"``
        (:mod:`chute.flysight.selection`; only for an IPM fit with K free).
    compare_sequence : OpeningParameters, optional  The sequence model's parameters for ``"all"``.
    canopy_label : str  Catalog canopy (the class of K's physical range).
    model_drag_areas : (float, float, float or None), optional  Hold the model's Sigma0, drag
        area at the start of slider descent and at line stretch (None: a constant Sigma0 before
        slider descent), the jumper's included [m^2]: a prediction with a reference jump's (the
        paper's workflow keeps Sigma0, Sigma_f, W and K of a configuration fixed).
    """
    op = opening or detect_opening(track, speed, imu=imu, half_width=half_width)
    good, _ = quality_filter(track)
    v = track_speed(good, op.speed_kind, (op.wind_n, op.wind_e))
    cda = payload_drag_area(good, imu, op, fixed, half_width)
    model_in = replace(fixed, sigma0=fixed.sigma0 + cda, sigma_f=fixed.sigma_f + cda)
    use = _stages(track, imu, op, fixed=fixed, half_width=half_width, model_in=model_in,
                  good=good, v=v)  # fmt: skip
    st = use.stages
    use_stages = bool(use.priors) and fit_imu and sequence is None
    model_in, priors, windows = _held_stages(use_stages, use, model_in)
    if model_drag_areas is not None:
        s0, s_sd, s_ls = model_drag_areas
        model_in = replace(model_in, sigma0=s0, sigma_sd=s_sd, sigma_ls=s_ls)
    model = None
    if sequence is not None:
        from chute.flysight.sequence import path_angle, sequence_model

        base = replace(sequence, payload_drag_area=cda, path_angle=path_angle(good, op.t_deploy))
        model = sequence_model(base)
    from chute.flysight.plausibility import k_range

    # the IPM fit searches K over its physical range (the catalog's x/÷ 10, issue 30); the
    # whole-opening model keeps the wide K_BOUNDS (its K acts on the canopy's airspeed)
    k_phys = k_range(canopy_label, fixed.sigma_f)
    fit = fit_opening(
        good.t, v, op, model_in, s_acc=good.s_acc, imu=imu if fit_imu else None, k=k,
        model=model, priors=priors, imu_exclude=windows.imu_exclude,
        speed_end=windows.speed_end, imu_end=windows.imu_end,
        k_bounds=k_phys if model is None else None,
    )  # fmt: skip
    pk = peaks(good, v, imu, op, fit, half_width)
    og = opening_g(good, imu, op, fit, pk, half_width)
    desc = None
    if og is not None:
        fit, pk, og, desc = describe(
            good, v, op, fit, pk, og, imu=imu if fit_imu else None, imu_peaks=imu,
            windows=windows, priors=priors, k_range=k_phys, half_width=half_width,
        )  # fmt: skip
    notes = list(op.notes) + list(fit.notes) + list(use.notes)
    if use_stages:
        notes.append(_held_stages_note(priors, use.held))
    notes.extend(_peak_timing_notes(fit, pk))
    if k is None and not fit.uses_imu:
        notes.append(
            "GNSS only: K is not measurable from the speed alone (on synthetic jumps the "
            "GNSS-only fit gives 0.26x the true K on real-like openings, 1.5x on model-like "
            "ones; docs/flysight.md): take K from a jump with a SENSOR.CSV or the catalog"
        )
    lag = math.nan
    if imu is not None:
        lag = imu_gnss_lag(track, imu, op, half_width)
        if not math.isfinite(lag):
            notes.append("IMU-GNSS lag not determined (no clear correlation peak within 1 s)")
    sens = sensor_peaks(imu, op, fit, st) if imu is not None else None
    if (
        sens is not None
        and sens.model_peak_in_slider_descent is False
        and sens.data_main_peak_after_spike
    ):
        notes.append(
            "the model's largest load (sensor basis) is not in slider descent although the "
            "data's main peak comes after the line-stretch spike"
        )
    ms = None
    if compare_models != "none" and sequence is None and k is None and og is not None:
        context = CanopyContext(
            canopy_label=canopy_label, sigma_f_canopy=fixed.sigma_f, payload_drag_area=cda
        )
        try:
            ms = _model_selection(
                good, v, imu, op, fit, og, windows=windows, priors=priors, context=context,
                half_width=half_width, which=compare_models, seq_base=compare_sequence,
            )  # fmt: skip
        except (ModelError, ValueError, FloatingPointError, ZeroDivisionError) as exc:
            notes.append(f"model selection not done: {exc}")
    return JumpAnalysis(
        track=track, imu=imu, opening=op, fit=fit, peaks=pk, imu_lag=lag, notes=tuple(notes),
        given=fixed, payload_drag_area=cda, stages=st, stages_used=use_stages, sensor=sens,
        opening_g=og, model_selection=ms, model_drag_areas=model_drag_areas,
        description=desc,
    )  # fmt: skip


#: The model's opening g within this fraction of the measured one, on the same basis, describes
#: the jump's main peak [-] (issue 30: "reproduce the main peak within +/- 20 %"; the tolerance
#: of model_selection's ``PEAK_HEIGHT_TOL`` and report's ``REPRODUCES_WITHIN``).
DESCRIBED_WITHIN = 0.2
#: Tolerance of the stage-held K on the main peak's height (Brent's method in log K [-]: 0.5 %
#: in K, far below its uncertainty) and the integration's relative tolerance in that search.
K_XTOL = 5e-3
SEARCH_RTOL = 1e-6


@dataclass(frozen=True)
class Description(Record):
    """Whether the model describes the jump's main peak (:func:`describe`).

    Attributes
    ----------
    described : bool  The reported fit's opening g (``model_opening_g``) within
        :data:`DESCRIBED_WITHIN` of the measured ``opening_g`` on the same basis, with K inside
        its physical range and not at a bound of it.
    not_described : str or None  Which stage the model misses and why, in a sentence (None when
        described).
    method : str  ``"fit"`` (the full fit describes it), ``"stage_held_k_to_main_peak"`` (line
        stretch and early pressurization held at the measured stages, K fitted to the main
        peak's height alone), ``"k_given"`` (K held: not refitted) or ``"none"`` (neither
        describes it; the full fit is reported).
    k_range : (float, float)  K's physical range [-] (the catalog's x/÷ 10), the search range.
    opening_g_error : float  ``model_opening_g / opening_g - 1`` of the reported fit [-].
    k_full_fit : float  The full fit's K [-] (the reported K unless refitted).
    """

    described: bool
    not_described: str | None
    method: str
    k_range: tuple[float, float]
    opening_g_error: float
    k_full_fit: float


def _describes(fit: OpeningFit, og: OpeningG, k_rng: tuple[float, float]) -> tuple[bool, float]:
    """(described, model_opening_g / opening_g - 1) of a fit (:class:`Description`)."""
    err = og.model_g / og.g - 1.0 if og.g and math.isfinite(og.g) else math.nan
    inside = k_rng[0] * (1 - 1e-6) <= fit.k <= k_rng[1] * (1 + 1e-6)
    ok = math.isfinite(err) and abs(err) <= DESCRIBED_WITHIN and "k" not in fit.at_bound
    return bool(ok and inside), err


def describe(
    good: GnssTrack,
    v: np.ndarray,
    op: Opening,
    fit: OpeningFit,
    pk: Peaks,
    og: OpeningG,
    *,
    imu: ImuRecord | None,
    windows: FitWindows,
    priors: StagePriors,
    k_range: tuple[float, float],
    half_width: float = HALF_WIDTH,
    imu_peaks: ImuRecord | None = None,
) -> tuple[OpeningFit, Peaks, OpeningG, Description]:
    """A description of the main peak, or an honest "not described" (issue 30, item 1).

    The full fit describes the jump when its opening g is within :data:`DESCRIBED_WITHIN` of the
    measured one (same basis, :func:`opening_g`) with K inside ``k_range`` and not at a bound.
    Otherwise K and t_ep have traded off against the measured timings (the main peak's time
    pulls the model's slider-descent peak, and only a larger K makes it come sooner): K is
    refitted to the main peak's height alone, line stretch and early pressurization held at the
    measured stages (:class:`chute.flysight.fit.StageHeldIPM`; t_ep and so v0 as measured,
    Sigma0 and the drag-area ramp as held in the fit), by Brent's method in log K over
    ``k_range``. Where no K in the range reproduces the height, the jump is not described, and
    the full fit is reported.

    ``imu`` is the IMU the fit used (None: GNSS only), ``imu_peaks`` the one the peaks are
    measured on. Returns ``(fit, peaks, opening_g, description)`` of the reported fit.
    """
    from scipy.optimize import brentq

    ok, err = _describes(fit, og, k_range)
    if fit.k_fixed:
        why = None
        if not ok:
            why = (
                f"K held at {fit.k:.3g} (given, not fitted): the model's opening g "
                f"{og.model_g:.2f} g against the measured {og.g:.2f} g ({100 * err:+.0f} %)"
            )
        return fit, pk, og, Description(ok, why, "k_given", k_range, err, fit.k)
    if ok or fit.model != "ipm":
        why = None if ok else _miss_sentence(fit, og, err, k_range)
        return fit, pk, og, Description(ok, why, "fit" if ok else "none", k_range, err, fit.k)
    samples = fit_samples(
        good.t, v, op, s_acc=good.s_acc, imu=imu, imu_exclude=windows.imu_exclude,
        speed_end=windows.speed_end, n_par=1, imu_end=windows.imu_end,
    )  # fmt: skip
    t_ls, t_ls_sd = (
        (priors.t_ls.value, priors.t_ls.sd) if priors.t_ls is not None else (fit.t_ls, fit.t_ls_sd)
    )
    t_ep, t_ep_sd = (
        (priors.t_ep.value, priors.t_ep.sd) if priors.t_ep is not None else (fit.t_ep, fit.t_ep_sd)
    )
    held = StageHeldIPM(fit, samples, t_ls=t_ls, t_ep=t_ep, t_ls_sd=t_ls_sd, t_ep_sd=t_ep_sd)
    lo, hi = math.log(k_range[0]), math.log(k_range[1])
    pk_h = peaks(good, v, imu_peaks, op, held.at(math.exp(0.5 * (lo + hi))), half_width)

    def og_at(log_k: float) -> OpeningG:
        model = held.at(math.exp(log_k), rtol=SEARCH_RTOL)
        return opening_g(good, imu_peaks, op, model, pk_h, half_width, sampling=False)

    try:
        g_lo, g_hi = og_at(lo), og_at(hi)
    except ModelError:
        g_lo = g_hi = None
    target = g_lo.g if g_lo is not None else math.nan
    if g_lo is None or not (g_lo.model_g <= target <= g_hi.model_g):
        why = _held_miss_sentence(held, (g_lo, g_hi), target, k_range, fit=fit, og=og, err=err)
        return fit, pk, og, Description(False, why, "none", k_range, err, fit.k)
    # the peak grows about as a power of K: its log is near linear in log K (few iterations)
    try:
        log_k = brentq(lambda x: math.log(og_at(x).model_g / target), lo, hi, xtol=K_XTOL)
    except ModelError as exc:
        why = _miss_sentence(fit, og, err, k_range) + f"; the stage-held refit failed: {exc}"
        return fit, pk, og, Description(False, why, "none", k_range, err, fit.k)
    k_new = math.exp(log_k)
    k_sd = _held_k_sd(held, log_k, target, og_at, lambda hh, k: opening_g(
        good, imu_peaks, op, hh.at(k, rtol=SEARCH_RTOL), pk_h, half_width,
        sampling=False).model_g)  # fmt: skip
    at = " (at a bound of its physical range)" if "k" in fit.at_bound else ""
    note = (
        f"K fitted to the main peak's height alone ({k_new:.3g}; the full fit's {fit.k:.3g}"
        f"{at} gave a model opening g {og.model_g:.2f} g against the measured {og.g:.2f} g): "
        f"line stretch and early pressurization held at the measured stages (t_ep "
        f"{t_ep:.2f} s); K's uncertainty {k_sd:.2g} from t_ep's"
    )
    new = held.at(k_new, (note,), k_sd)
    pk_new = peaks(good, v, imu_peaks, op, new, half_width)
    og_new = opening_g(good, imu_peaks, op, new, pk_new, half_width)
    ok, err_new = _describes(new, og_new, k_range)
    why = None if ok else _miss_sentence(new, og_new, err_new, k_range)
    return (
        new,
        pk_new,
        og_new,
        Description(
            ok, why, "stage_held_k_to_main_peak" if ok else "none", k_range, err_new, fit.k
        ),
    )


#: Finite-difference steps of the stage-held K's uncertainty: log K [-] and t_ep [s].
K_SD_STEPS = (0.02, 0.02)


def _held_k_sd(held: StageHeldIPM, log_k: float, target: float, og_at, g_held) -> float:
    """K's uncertainty [-] when fitted to the main peak's height with t_ep held: the measured
    t_ep's uncertainty carried through the model's peak (linearised: ``sd(log K) = |dg/dt_ep|
    sd(t_ep) / |dg/dlog K|``, forward differences of :data:`K_SD_STEPS`); nan without a measured
    t_ep uncertainty. ``og_at(log_k)`` is the opening g of ``held``, ``g_held(model, k)`` the
    model's opening g [g] of another stage-held model."""
    h_k, h_t = K_SD_STEPS
    if not (math.isfinite(held.t_ep_sd) and held.t_ep_sd > 0):
        return math.nan
    k = math.exp(log_k)
    dg_dk = (og_at(log_k + h_k).model_g - target) / h_k
    shifted = StageHeldIPM(
        held.fit, held.samples, t_ls=held.t_ls, t_ep=held.t_ep + h_t, t_ls_sd=held.t_ls_sd,
        t_ep_sd=held.t_ep_sd,
    )  # fmt: skip
    try:
        dg_dt = (g_held(shifted, k) - target) / h_t
    except ModelError:
        return math.nan
    if dg_dk == 0.0:
        return math.nan
    return k * abs(dg_dt) * held.t_ep_sd / abs(dg_dk)


def _miss_sentence(fit: OpeningFit, og: OpeningG, err: float, k_rng: tuple[float, float]) -> str:
    """Why a fit does not describe the main peak (height, or K outside its range)."""
    where = "at a bound of" if "k" in fit.at_bound else "inside"
    if not (k_rng[0] <= fit.k <= k_rng[1]):
        where = "outside"
    return (
        f"slider descent: the model's opening g {og.model_g:.2f} g against the measured "
        f"{og.g:.2f} g ({100 * err:+.0f} %, outside +/- {100 * DESCRIBED_WITHIN:g} %), K "
        f"{fit.k:.3g} {where} its physical range {k_rng[0]:.3g}-{k_rng[1]:.3g}"
    )


def _held_miss_sentence(held, ends, target, k_rng, *, fit, og, err) -> str:
    """Why neither the full fit nor the stage-held K reproduces the main peak: ``ends`` the
    stage-held model's opening g at K's physical bounds (None: the model failed)."""
    g_lo, g_hi = ends
    if g_lo is None:
        return _miss_sentence(fit, og, err, k_rng) + (
            "; the IPM with the measured stages did not reach Sigma_f"
        )
    v0 = held.at(k_rng[0]).v0
    stages = f"the measured stages (t_ep {held.t_ep:.2f} s, v0 {v0:.1f} m/s)"
    t_main = og.utc_s - held.t_ls if math.isfinite(og.utc_s) else math.nan
    if t_main < held.t_ep:
        return (
            f"early pressurization: the measured main peak ({og.g:.2f} g, {t_main:.2f} s after "
            f"line stretch) comes before slider descent starts ({held.t_ep:.2f} s), where the "
            f"IPM puts its main load: no K in its physical range {k_rng[0]:.3g}-{k_rng[1]:.3g} "
            f"reproduces it (the full fit: {100 * err:+.0f} %, K {fit.k:.3g})"
        )
    if target > g_hi.model_g:
        return (
            f"slider descent: with {stages} the IPM's main peak reaches at most "
            f"{g_hi.model_g:.2f} g, at K's physical upper bound {k_rng[1]:.3g}, against the "
            f"measured {target:.2f} g: the main load is harder than the IPM's slider descent "
            f"from this v0 gives (the full fit: {100 * err:+.0f} %, K {fit.k:.3g})"
        )
    return (
        f"slider descent: with {stages} the IPM's main peak is at least {g_lo.model_g:.2f} g, "
        f"at K's physical lower bound {k_rng[0]:.3g}, against the measured {target:.2f} g: the "
        f"main load is softer than the IPM's slider descent from this v0 gives (the full fit: "
        f"{100 * err:+.0f} %, K {fit.k:.3g})"
    )


def _held_stages(
    use_stages: bool, use: StageUse, model_in: FixedInputs
) -> tuple[FixedInputs, StagePriors, FitWindows]:
    """What a fit held to the measured stages takes from them.

    Returns ``(model_in, priors, windows)``: the fixed inputs with Sigma0 and the drag area at
    the start of slider descent as measured (``use.held``, :func:`_stages`), the priors (none
    when the stages are not used) and the fit's windows: the IMU window left out of the fit
    (UTC POSIX [s], IMU basis), the end of the fitted GNSS speed (``SPEED_AFTER_PEAK`` after
    the measured main peak [s]) and of the fitted IMU (:func:`_imu_end`).
    """
    st, held = use.stages, use.held
    if use_stages and held is not None:
        s_sd = held.sigma_sd
        if s_sd is None or not (0.0 < s_sd < model_in.sigma_f):
            s_sd = held.sigma0
        s_ls = held.sigma_ls
        if s_ls is not None and not (0.0 < s_ls < model_in.sigma_f):
            s_ls = None
        model_in = replace(model_in, sigma0=held.sigma0, sigma_sd=s_sd, sigma_ls=s_ls)
    priors = use.priors if use_stages else StagePriors()
    excl = s_end = None
    if use_stages and priors.t_peak is not None:
        s_end = priors.t_peak.value + SPEED_AFTER_PEAK[st.basis]
    if use_stages and st.basis == "imu":
        # the spike, and before a held slider descent the early pressurization too: its drag
        # area grows while the model's holds Sigma0 constant, so it is measured (Sigma0, t_ep,
        # v0, the drag area at its end), not fitted; the IMU fits slider descent from
        # PLATEAU_OVERLAP before its start
        end = st.t_line_stretch + SPIKE_WINDOW
        if held is not None:
            end = max(end, held.t_slider_descent - PLATEAU_OVERLAP)
        excl = (st.t_line_stretch - 0.1, end)
    windows = FitWindows(imu_exclude=excl, speed_end=s_end, imu_end=_imu_end(priors))
    return model_in, priors, windows


def _imu_end(priors: StagePriors) -> float | None:
    """End of the fitted IMU |f| [s]: IMU_AFTER_PEAK after the measured main peak (None without
    one)."""
    t_pk = priors.t_peak
    return None if t_pk is None else t_pk.value + IMU_AFTER_PEAK


def _held_stages_note(priors: StagePriors, held: HeldStages | None) -> str:
    """The note of a fit held to the measured stages: which, and where Sigma0 [m^2] came from."""
    names = ", ".join(priors.names())
    if held is None:
        s0 = "; Sigma0 as given (no early-pressurization stage measured)"
    else:
        where = (
            "the plateau's drag area"
            if held.source == "plateau"
            else f"no plateau: the drag area that takes v_ff to v0 over t_ep (Eq. 8), slider "
            f"descent taken {MAIN_RISE:g} +/- {MAIN_RISE_SD:g} s before the main peak"
        )
        s0 = (
            f"; Sigma0 = {where} ({held.sigma0:.2f} m^2 with the jumper's), slider descent "
            f"from the drag area at its start ({held.sigma_sd or held.sigma0:.2f} m^2)"
        )
    k_to = (
        "K is fitted"
        if held is None
        else f"K is fitted to the main rise (IMU |f| from {PLATEAU_OVERLAP:g} s before slider "
        f"descent to {IMU_AFTER_PEAK:g} s after the peak, GNSS speed to "
        f"{-SPEED_AFTER_PEAK['imu']:g} s before it)"
    )
    return (
        f"stages measured (stages.py): the fit is held to the measured {names} within their "
        f"uncertainties{s0}; {k_to}"
    )


def _peak_timing_notes(fit: OpeningFit, pk: Peaks) -> list[str]:
    """Notes on where the peaks fall: the measured main peak [s] before the model's slider
    descent, or the model's largest load at line stretch."""
    notes = []
    t_sd = fit.t_ls + fit.t_ep
    t_meas = pk.t_imu_main if math.isfinite(pk.t_imu_main) else pk.t_gnss_peak
    if t_meas < t_sd:
        notes.append(
            f"the measured main peak ({t_meas - fit.t_ls:.2f} s after line stretch) comes before "
            f"the model's slider descent starts ({fit.t_ep:.2f} s): the IPM stage does not hold it"
        )
    if pk.model_peak_at == "line_stretch":
        notes.append(
            "the model's largest load is at line stretch (1/2 rho Sigma0 v_ff^2, early "
            "pressurization), not in slider descent: check Sigma0 and the weight"
        )
    return notes


def _model_selection(
    good: GnssTrack,
    v: np.ndarray,
    imu: ImuRecord | None,
    op: Opening,
    fit: OpeningFit,
    og: OpeningG,
    *,
    windows: FitWindows,
    priors: StagePriors,
    context: CanopyContext,
    half_width: float,
    which: str,
    seq_base,
) -> ModelSelection:
    """The ``model_selection`` (:func:`chute.flysight.selection.compare`) on the fit's
    ``windows``, with the whole-opening model on ``seq_base`` when ``which`` is ``"all"``."""
    from chute.flysight.selection import compare

    seq_fit = None
    seq_err = None
    if which == "all" and seq_base is not None:
        from chute.flysight.sequence import path_angle, sequence_model

        base = replace(
            seq_base,
            payload_drag_area=context.payload_drag_area,
            path_angle=path_angle(good, op.t_deploy),
        )
        try:
            seq_fit = fit_opening(
                good.t, v, op, fit.canopy, s_acc=good.s_acc, imu=imu, model=sequence_model(base),
                priors=priors, imu_exclude=windows.imu_exclude, speed_end=windows.speed_end,
                imu_end=windows.imu_end,
            )  # fmt: skip
        except ModelError as exc:
            seq_err = str(exc)
    ms = compare(
        good=good, v=v, imu=imu, op=op, fit=fit, og=og, windows=windows, context=context,
        t_ls_prior=priors.t_ls, half_width=half_width, sequence_fit=seq_fit,
    )  # fmt: skip
    if seq_err is not None:
        ms = ms.with_model("sequence", ModelFailure(seq_err))
    return ms


#: Uncertainty of the data's main-peak time as the model's slider-descent peak time [s]:
#: IMU (a sample period and the peak's width) and GNSS (receiver filter, +/- half-width slope).
T_PEAK_SD = {"imu": 0.12, "gnss": 0.3}
T_PEAK_SIGMA = T_PEAK_SD  # deprecated name
#: With measured stages the GNSS speed is fitted up to this long after the main peak [s]. With
#: an IMU it ends before the peak: the IMU |f| carries the main rise, which the receiver's
#: filtered speed lags, and after the peak the canopy flies (the IPM ends where the glide
#: begins; the glide's speed, 13-20 m/s, is not the model's). GNSS alone: the speed is all.
SPEED_AFTER_PEAK = {"imu": -0.2, "gnss": 0.5}
#: With a measured main peak the IMU |f| is fitted up to this long after it [s]: the canopy's
#: drag falls as it begins to fly (0.2-0.6 s wide main peaks on real openings), the model's not.
IMU_AFTER_PEAK = 0.02
#: With a measured plateau, the IMU |f| is fitted from this long before slider descent [s].
PLATEAU_OVERLAP = 0.2


def _stages(
    track: GnssTrack,
    imu: ImuRecord | None,
    op: Opening,
    *,
    fixed: FixedInputs,
    half_width: float,
    model_in: FixedInputs,
    good: GnssTrack,
    v: np.ndarray,
) -> StageUse:
    """Measured stages and the fit's priors from them (:class:`StageUse`). Priors: the main
    peak's time (always, when it comes after the line-stretch spike window); with an IMU the
    spike's time (line stretch); with a plateau its t_ep and v0, and ``held`` the plateau's drag
    area, the drag area at its end and its end (``source`` "plateau"). Without a plateau but with
    a main peak at least :data:`LATE_PEAK` s after line stretch, the same from the main rise
    (:func:`_main_rise`)."""
    try:
        st = measure_stages(
            track, imu, op, weight=fixed.weight, density=fixed.density, half_width=half_width
        )
    except (ModelError, ValueError, IndexError) as exc:
        return StageUse(None, StagePriors(), None, (f"stages not measured: {exc}",))
    pri: dict[str, Measured] = {}
    notes: list[str] = []
    if st.main_peak_after_line_stretch >= SPIKE_WINDOW:
        pri["t_peak"] = Measured(st.t_main_peak, T_PEAK_SD[st.basis])
    if st.basis == "imu":
        pri["t_ls"] = Measured(st.t_line_stretch, max(st.t_line_stretch_sd, 0.02))
    held = None
    if st.plateau_found:
        if not (0.0 < st.t_ep <= 5.0) or not (0.0 < st.sigma0_total < model_in.sigma_f):
            notes.append(
                f"measured plateau not used (t_ep {st.t_ep:.2f} s, Sigma0 {st.sigma0_total:.2f} "
                "m^2 outside the model's range)"
            )
        else:
            pri["t_ep"] = Measured(st.t_ep, max(st.t_ep_sd, 0.03))
            pri["v0"] = Measured(st.v0, max(st.v0_sd, 0.3))
            held = HeldStages(
                sigma0=st.sigma0_total,
                sigma_sd=st.sigma_sd_total,
                t_slider_descent=st.t_slider_descent,
                sigma_ls=st.sigma_ls_total,
                source="plateau",
            )
    elif st.main_peak_after_line_stretch >= LATE_PEAK:
        rise = _main_rise(st, imu, good, v, fixed, model_in)
        if rise is not None:
            held = rise.held
            pri["t_ep"] = Measured(rise.t_ep, MAIN_RISE_SD)
            pri["v0"] = rise.v0
    return StageUse(st, StagePriors(**pri), held, tuple(notes))


#: Without a plateau, a main peak this long after line stretch still has an early-pressurization
#: stage before it [s], whose end is taken MAIN_RISE before the peak (the real main rise lasts
#: 0.2-0.6 s, issue 21), within MAIN_RISE_SD [s].
LATE_PEAK = 1.0
MAIN_RISE = 0.4
MAIN_RISE_SD = 0.25
MAIN_RISE_SIGMA = MAIN_RISE_SD  # deprecated name


def _main_rise(
    st: OpeningStages,
    imu: ImuRecord | None,
    good: GnssTrack,
    v: np.ndarray,
    fixed: FixedInputs,
    model_in: FixedInputs,
) -> MainRise | None:
    """Early pressurization read from the main rise when no plateau was found: slider descent
    starts MAIN_RISE s before the main peak (within MAIN_RISE_SD), v0 is the GNSS speed then
    (its uncertainty from the speed's slope over that time, sAcc and the receiver's lag), Sigma0
    the constant drag area that takes v_ff to v0 over t_ep under Eq. 8, the ramp's end the
    median of 2 W |f| / (rho v^2) over the 0.5 s before slider descent (without an IMU:
    EP_GROWTH times its start) and its start the one that takes v_ff to v0 (:func:`_ramp_start`;
    no ramp, a constant Sigma0, where none does). None when Eq. 8 has no such Sigma0 (the speed
    did not fall, or fell faster than any drag area allows)."""
    from scipy.optimize import brentq

    from chute.core.inputs import v0_from_early_pressurization

    t_sd = st.t_main_peak - MAIN_RISE
    t_ep = t_sd - st.t_line_stretch
    v0 = float(np.interp(t_sd, good.t, v))
    slope = abs(float(np.interp(t_sd, good.t, smoothed_derivative(good.t, v, 0.3))))
    s_acc = float(np.interp(t_sd, good.t, np.where(np.isfinite(good.s_acc), good.s_acc, 0.3)))
    v0_sd = math.sqrt((MAIN_RISE_SD * slope) ** 2 + (0.1 * slope) ** 2 + s_acc**2)
    w, rho = fixed.weight, fixed.density

    def miss(s0):
        return v0_from_early_pressurization(st.v_ff, t_ep, s0, w, rho) - v0

    lo, hi = 0.05, 0.95 * model_in.sigma_f
    if not (miss(lo) > 0.0 > miss(hi)):
        return None
    s0 = float(brentq(miss, lo, hi, xtol=1e-6))
    s_sd = None
    sel = np.zeros(0, bool) if imu is None else (imu.t >= t_sd - 0.5) & (imu.t <= t_sd)
    if np.count_nonzero(sel) >= 3:
        vi = np.interp(imu.t[sel], good.t, v)
        s_sd = float(np.median(2.0 * w * imu.specific_force_g[sel] / (rho * vi**2)))
        if not (0.0 < s_sd < model_in.sigma_f):
            s_sd = None
    s_ls = _ramp_start(st.v_ff, t_ep, v0, s_sd, replace(model_in, sigma0=s0))
    if s_ls is None:
        s_sd = s0 if s_sd is None else s_sd
    elif s_sd is None:
        s_sd = EP_GROWTH * s_ls
    held = HeldStages(
        sigma0=s0, sigma_sd=s_sd, t_slider_descent=t_sd, sigma_ls=s_ls, source="main_rise"
    )
    return MainRise(held=held, t_ep=t_ep, v0=Measured(v0, max(v0_sd, 0.3)))


#: Without an IMU, how much early pressurization's drag area grows from line stretch to slider
#: descent: issue 21's real plateau, |f| held near 1.73 g while the speed falls from ~50 to
#: ~32 m/s, is a drag area growing (50 / 32)^2 = 2.4 times.
EP_GROWTH = 2.4


def _ramp_start(v_ff, t_ep, v0, s_sd, canopy) -> float | None:
    """The drag area at line stretch [m^2] of the linear early-pressurization ramp that takes
    v_ff to v0 [m/s] over t_ep [s], ending at ``s_sd`` [m^2] (None: at EP_GROWTH times its start);
    None when no ramp within (0.05 m^2, Sigma_f) does."""
    from scipy.optimize import brentq

    from chute.flysight.fit import ep_v0

    def miss(s_ls):
        end = EP_GROWTH * s_ls if s_sd is None else s_sd
        c = replace(canopy, sigma_ls=s_ls, sigma_sd=end)
        return float(ep_v0(v_ff, np.array([t_ep]), c)[0]) - v0

    hi = 0.95 * canopy.sigma_f / (EP_GROWTH if s_sd is None else 1.0)
    try:
        if not (miss(0.05) > 0.0 > miss(hi)):
            return None
        return float(brentq(miss, 0.05, hi, xtol=1e-6))
    except (ValueError, FloatingPointError):
        return None


def model_on_sensor_basis(fit: OpeningFit, t_imu: np.ndarray, period: float) -> np.ndarray:
    """The model |f| [g] as the IMU records it: sampled at the IMU times ``t_imu`` [s] and
    averaged over one sample period ``period`` [s] centred on each (5 sub-samples), the
    anti-aliasing of a sensor whose output data rate is its sample rate (an assumption: the
    FlySight 2's IMU filter is not documented in the log). No ±half-width mean: the peak keeps
    its height."""
    sub = np.linspace(-0.5, 0.5, 5) * period
    tt = (np.asarray(t_imu, float)[:, None] + sub[None, :]).ravel()
    return fit.specific_force_g(tt).reshape(-1, sub.size).mean(axis=1)


def sensor_peaks(
    imu: ImuRecord, op: Opening, fit: OpeningFit, st: OpeningStages | None
) -> SensorBasis:
    """Main peak of the data (raw IMU samples) and of the model on the sensor's basis
    (:func:`model_on_sensor_basis`), after the line-stretch spike window; the model's
    slider-descent peak time against the data's main peak time."""
    sel = (imu.t >= op.t_deploy - 0.5) & (imu.t <= op.t_end)
    ti, fi = imu.t[sel], imu.specific_force_g[sel]
    fm = model_on_sensor_basis(fit, ti, imu_period(imu.t))
    main = ti >= fit.t_ls + SPIKE_WINDOW
    if not np.any(main):
        return SensorBasis()
    i_d = int(np.argmax(np.where(main, fi, -np.inf)))
    i_m = int(np.argmax(np.where(main, fm, -np.inf)))
    h = fit.history
    sd = getattr(h, "slider_descent", None)
    t_model_sd = fit.t_ls + fit.t_ep + sd.t_max_s if sd is not None else float(ti[i_m])
    t_data = st.t_main_peak if st is not None else float(ti[i_d])
    spike_end = (st.t_line_stretch if st is not None else fit.t_ls) + SPIKE_WINDOW
    all_max = int(np.argmax(fm))
    return SensorBasis(
        imu_main_peak_g=float(fi[i_d]),
        model_main_peak_g=float(fm[i_m]),
        main_peak_error=float((fm[i_m] - fi[i_d]) / fi[i_d]),
        model_peak_g=float(fm[all_max]),
        model_peak_in_slider_descent=bool(ti[all_max] >= fit.t_ls + fit.t_ep - 1e-9)
        and bool(ti[all_max] >= fit.t_ls + SPIKE_WINDOW),
        model_slider_descent_peak_s=float(t_model_sd - fit.t_ls),
        data_main_peak_s=float(t_data - fit.t_ls),
        main_peak_time_error_s=float(t_model_sd - t_data),
        data_main_peak_after_spike=bool(t_data >= spike_end),
    )


def opening_g(
    good: GnssTrack,
    imu: ImuRecord | None,
    op: Opening,
    fit: OpeningFit,
    pk: Peaks,
    half_width: float = HALF_WIDTH,
    *,
    sampling: bool = True,
) -> OpeningG:
    """The jump's one "opening g" (docs/flysight.md, "Opening g"), the model's on its basis.

    With an IMU (basis :data:`chute.flysight.opening_g.LOWPASS_BASIS`): the largest moving mean
    of |f| over 0.25 s, exactly on the linear interpolant of the samples, centred from the end
    of the line-stretch spike window (0.35 s after line stretch) to the end of the opening,
    1 g included, less its sampling bias at the log's IMU rate; ``sd_g`` its sampling
    uncertainty; the model's continuous |f| through the same low-pass; ``raw_g`` the largest
    raw sample (:mod:`chute.flysight.opening_g`). Without (FlySight 1): the largest GNSS
    |dV/dt - g| (slope over +/- half-width) over the opening, the quantity its plot shows.
    ``gnss_g`` and ``gnss_model_g`` are the GNSS basis's on every jump, so that a population of
    jumps with and without an IMU can be compared on one basis. ``sampling`` False: no
    sampling error drawn (``g`` the low-pass of the samples, ``sd_g`` nan; for a search over
    models that needs only ``model_g``).
    """
    from chute.flysight import opening_g as og_

    gnss = _gnss_opening_g(good, op, fit, half_width)
    if imu is None or not math.isfinite(pk.imu_main_peak_g):
        return gnss
    lo, hi = fit.t_ls + SPIKE_WINDOW, op.t_end
    t, f = imu.t, imu.specific_force_g
    est, t_c = og_.window_mean_max(t, f, og_.LOWPASS_WINDOW, lo, hi)
    model_g, t_m, _, _ = og_.model_lowpass(fit.specific_force_g, lo, hi)
    if not (math.isfinite(est) and math.isfinite(model_g)):
        return gnss
    # the model's excess over 1 g at the data's height (a model barely above 1 g: as it is)
    if not sampling:
        return OpeningG(
            g=float(est), utc_s=float(t_c), model_g=float(model_g), basis=og_.LOWPASS_BASIS,
            gnss_g=gnss.g, gnss_model_g=gnss.model_g, raw_g=float(pk.imu_main_peak_g),
            estimate_g=float(est),
        )  # fmt: skip
    scale = (est - 1.0) / (model_g - 1.0) if model_g - 1.0 > 0.05 else 1.0

    def shape(tt):  # the model's peak shape at the data's height
        return 1.0 + (fit.specific_force_g(tt) - 1.0) * scale

    noise = og_.free_fall_noise(t, f, op.t_deploy, op.t_exit, op.t_end)
    near = (max(lo, t_m - og_.MC_SPAN), min(hi, t_m + og_.MC_SPAN))
    osc = og_.oscillation_rel(t, f, shape(t), near[0], near[1], noise)
    se = og_.sampling_error(shape, t, (lo, hi), noise, osc_rel=osc)
    bias = se.bias_g if math.isfinite(se.bias_g) else 0.0
    return OpeningG(
        g=float(est - bias), utc_s=float(t_c), model_g=float(model_g), basis=og_.LOWPASS_BASIS,
        gnss_g=gnss.g, gnss_model_g=gnss.model_g, raw_g=float(pk.imu_main_peak_g),
        sd_g=float(se.sd_g), sampling=se, estimate_g=float(est),
    )  # fmt: skip


def _gnss_opening_g(good: GnssTrack, op: Opening, fit: OpeningFit, half_width: float) -> OpeningG:
    """:func:`opening_g` on the GNSS basis, which every jump has."""
    t = good.t
    win = (t >= op.t_deploy - 0.5) & (t <= op.t_end)
    f = gnss_specific_force_g(good, half_width)
    i = int(np.argmax(np.where(win, f, -np.inf)))
    tw = t[win]
    vm = fit.history.speed(tw - fit.t_ls)
    fmod = 1.0 - smoothed_derivative(tw, vm, half_width) / G0
    g, model_g = float(f[i]), float(np.max(fmod)) if tw.size else math.nan
    return OpeningG(
        g=g, utc_s=float(t[i]), model_g=model_g, basis="gnss_specific_force", gnss_g=g,
        gnss_model_g=model_g,
    )  # fmt: skip


nan = math.nan


def jump_series(j: JumpAnalysis) -> dict:
    """The time series a jump's figure and the web page's chart draw, on the UTC POSIX clock:
    ``t0`` (the detected deployment [s]), the GNSS samples from 3 s before it to 4 s after the
    end of the opening (``sel`` into the track, ``t`` [s], ``v`` the fitted speed [m/s],
    ``f_gnss`` |dV/dt - g| [g]), the model on 600 points over the same span (``tm`` [s],
    ``v_model`` [m/s], ``f_model`` [g]) and the IMU there (``imu_t`` [s], ``imu_f`` raw |f| and
    ``imu_f_mean`` its mean over +/- half-width [g]; empty without a SENSOR.CSV)."""
    op, f, tr = j.opening, j.fit, j.track
    t0 = op.t_deploy
    sel = (tr.t >= t0 - 3.0) & (tr.t <= op.t_end + 4.0)
    t = tr.t[sel]
    tm = np.linspace(t[0], t[-1], 600)
    out = {
        "t0": t0, "sel": sel, "t": t,
        "v": track_speed(tr, op.speed_kind, (op.wind_n, op.wind_e))[sel],
        "f_gnss": gnss_specific_force_g(tr, op.half_width)[sel],
        "tm": tm, "v_model": f.history.speed(tm - f.t_ls), "f_model": f.specific_force_g(tm),
        "imu_t": np.empty(0), "imu_f": np.empty(0), "imu_f_mean": np.empty(0),
    }  # fmt: skip
    if j.imu is not None:
        iw = (j.imu.t >= t[0]) & (j.imu.t <= t[-1])
        fi = j.imu.specific_force_g
        out.update(
            imu_t=j.imu.t[iw], imu_f=fi[iw], imu_f_mean=moving_mean(j.imu.t, fi, op.half_width)[iw]
        )
    return out
