"""One FlySight jump analysed: detection, the fit, the peaks on like-for-like bases, the jumper's
own drag area. Entry point :func:`analyse_jump` (files and options:
:func:`chute.flysight.report.analyse_flysight`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from chute.core.constants import G0
from chute.flysight.detect import detect_opening
from chute.flysight.fit import (
    SPIKE_WINDOW,
    FixedInputs,
    OpeningFit,
    fit_opening,
)
from chute.flysight.imu import imu_gnss_lag, imu_peak_g
from chute.flysight.signals import (
    gnss_specific_force_g,
    moving_mean,
    quality_filter,
    smoothed_derivative,
    track_speed,
)
from chute.flysight.types import Opening
from chute.io.flysight_records import GnssTrack, ImuRecord


@dataclass(frozen=True)
class Peaks:
    """Measured and model peaks of one opening, on like-for-like bases.

    Attributes
    ----------
    imu_peak_g : float  Raw IMU max |f| over the opening [g], 1 g included (nan without IMU).
    imu_spike_g : float  Raw IMU max |f| within 0.35 s of the fitted line stretch [g].
    imu_main_g : float  Raw IMU max |f| after that [g].
    imu_main_g_smoothed : float  Max of the IMU |f| averaged over +/- half_width, after the spike
        window [g]: the basis the model is compared on (a model goes through the line
        oscillation at mid-amplitude).
    model_main_g_smoothed : float  The model |f| at the IMU sample times, averaged alike, max
        after the spike window [g].
    model_spike_g : float  Model max |f| within the spike window (the line-stretch load) [g].
    model_peak_at : str  ``"line_stretch"`` or ``"slider_descent"``: where the model's largest
        |f| is.
    t_imu_main : float  Time of the smoothed measured main peak, UTC POSIX [s].
    gnss_a_max_g, t_gnss_peak : float  Peak of -d|V|/dt from GNSS [g] and its time [s].
    model_a_max_g_gnss : float  Model speed differentiated like the GNSS data, peak [g].
    """

    imu_peak_g: float
    imu_spike_g: float
    imu_main_g: float
    imu_main_g_smoothed: float
    model_main_g_smoothed: float
    model_spike_g: float
    model_peak_at: str
    t_imu_main: float
    gnss_a_max_g: float
    t_gnss_peak: float
    model_a_max_g_gnss: float


def peaks(
    track: GnssTrack, v: np.ndarray, imu: ImuRecord | None, op: Opening, fit: OpeningFit, hw: float
) -> Peaks:
    """Measured and model peaks on the same bases (see :class:`Peaks`)."""
    t = track.t
    win = (t >= op.t_deploy - 0.5) & (t <= op.t_end)
    a_gnss = -smoothed_derivative(t, v, hw) / G0
    i_g = int(np.argmax(np.where(win, a_gnss, -np.inf)))
    tw = t[win]
    vm = fit.history.speed(tw - fit.t_ls)
    a_m = float(np.max(-smoothed_derivative(tw, vm, hw) / G0))
    h = fit.history
    model_at = "line_stretch" if h.t[int(np.argmax(h.a_g))] < SPIKE_WINDOW else "slider_descent"
    nan = math.nan
    vals = dict(imu_peak_g=nan, imu_spike_g=nan, imu_main_g=nan, imu_main_g_smoothed=nan)
    vals.update(model_main_g_smoothed=nan, t_imu_main=nan)
    tt = np.linspace(-0.1, SPIKE_WINDOW, 40)
    model_spike = float(np.max(fit.specific_force_g(fit.t_ls + tt)))
    if imu is not None:
        sel = (imu.t >= op.t_deploy - 0.5) & (imu.t <= op.t_end)
        ti, fi = imu.t[sel], imu.specific_force_g[sel]
        spike = ti < fit.t_ls + SPIKE_WINDOW
        main = ~spike & (ti >= fit.t_ls)
        fs = moving_mean(ti, fi, hw)
        fm = moving_mean(ti, fit.specific_force_g(ti), hw)
        vals["imu_peak_g"] = imu_peak_g(imu, op)
        if np.any(spike):
            vals["imu_spike_g"] = float(np.max(fi[spike]))
        if np.any(main):
            j = int(np.argmax(np.where(main, fs, -np.inf)))
            vals.update(
                imu_main_g=float(np.max(fi[main])),
                imu_main_g_smoothed=float(fs[j]),
                t_imu_main=float(ti[j]),
                model_main_g_smoothed=float(np.max(fm[main])),
            )
    return Peaks(
        **vals,
        model_spike_g=model_spike,
        model_peak_at=model_at,
        gnss_a_max_g=float(a_gnss[i_g]),
        t_gnss_peak=float(t[i_g]),
        model_a_max_g_gnss=a_m,
    )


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

    @property
    def a_max_g_measured(self) -> float:
        """Measured main-peak deceleration: smoothed IMU |f| - 1 g, else the GNSS peak [g]."""
        if self.imu is not None and math.isfinite(self.peaks.imu_main_g_smoothed):
            return self.peaks.imu_main_g_smoothed - 1.0
        return self.peaks.gnss_a_max_g

    @property
    def a_max_g_model_same_basis(self) -> float:
        """Model main-peak deceleration on the measurement's basis [g]."""
        if self.imu is not None and math.isfinite(self.peaks.model_main_g_smoothed):
            return self.peaks.model_main_g_smoothed - 1.0
        return self.peaks.model_a_max_g_gnss


#: Largest payload drag area accepted from the free-fall measurement [m^2] (a jumper spread
#: flat at the slowest fall rates is about 0.8 m^2).
PAYLOAD_DRAG_AREA_MAX = 1.5


def payload_drag_area(
    track: GnssTrack, imu: ImuRecord | None, op: Opening, fixed: FixedInputs, hw: float
) -> float:
    """The jumper's own drag area from the second before deployment [m^2].

    Eq. 1's Sigma is the whole system's drag area; the jumper's own (about 0.5 m^2 belly to
    earth, a third of a sport canopy's Sigma0) is measured rather than assumed: the specific
    force before deployment is that drag over the weight, ``|f| = rho CdA v^2 / (2 W)`` (1 g
    in a steady fall), with |f| the median IMU reading over [t_deploy - 1.5, t_deploy - 0.3] s,
    or the GNSS one without IMU. Clipped to [0, PAYLOAD_DRAG_AREA_MAX].
    """
    lo, hi = op.t_deploy - 1.5, op.t_deploy - 0.3
    f = math.nan
    if imu is not None:
        sel = (imu.t >= lo) & (imu.t <= hi)
        if np.count_nonzero(sel) >= 3:
            f = float(np.median(imu.specific_force_g[sel]))
    if not math.isfinite(f):
        sel = (track.t >= lo) & (track.t <= hi)
        if np.count_nonzero(sel) >= 2:
            f = float(np.median(gnss_specific_force_g(track, hw)[sel]))
    if not math.isfinite(f) or op.v_ff <= 0:
        return 0.0
    cda = f * fixed.weight / (0.5 * fixed.density * op.v_ff**2)
    return float(min(max(cda, 0.0), PAYLOAD_DRAG_AREA_MAX))


def analyse_jump(
    track: GnssTrack,
    fixed: FixedInputs,
    imu: ImuRecord | None = None,
    *,
    speed: str = "total",
    k: float | None = None,
    half_width: float = 0.25,
    opening: Opening | None = None,
    fit_imu: bool = True,
    sequence=None,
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
    """
    op = opening or detect_opening(track, speed, imu=imu, half_width=half_width)
    good, _ = quality_filter(track)
    v = track_speed(good, op.speed_kind, (op.wind_n, op.wind_e))
    cda = payload_drag_area(good, imu, op, fixed, half_width)
    model_in = replace(fixed, sigma0=fixed.sigma0 + cda, sigma_f=fixed.sigma_f + cda)
    model = None
    if sequence is not None:
        from chute.flysight.sequence import path_angle, sequence_model

        base = replace(sequence, payload_drag_area=cda, path_angle=path_angle(good, op.t_deploy))
        model = sequence_model(base)
    fit = fit_opening(
        good.t, v, op, model_in, s_acc=good.s_acc, imu=imu if fit_imu else None, k=k,
        model=model,
    )  # fmt: skip
    pk = peaks(good, v, imu, op, fit, half_width)
    notes = list(op.notes) + list(fit.notes)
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
    lag = math.nan
    if imu is not None:
        lag = imu_gnss_lag(track, imu, op, half_width)
        if not math.isfinite(lag):
            notes.append("IMU-GNSS lag not determined (no clear correlation peak within 1 s)")
    return JumpAnalysis(track, imu, op, fit, pk, lag, tuple(notes), fixed, cda)
