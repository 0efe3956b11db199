"""The stages of an opening measured from a FlySight log (GNSS track + IMU), not fitted.

After :func:`chute.flysight.detect.detect_opening`, :func:`measure_stages` reads the paper's
stages off the traces, each with an uncertainty where it has one:

1. **Line stretch**: the IMU |f| spike, the largest raw sample within -0.3/+0.35 s of the
   detected deployment (time and height [g]); its time is good to about half an IMU period.
2. **Early pressurization**: the plateau of |f| after the spike window (0.35 s) and before the
   main rise. The start of slider descent ``t_sd`` is the breakpoint of a "level, then
   quadratic rise" fit (``|f| = L`` before ``t_sd``, ``L + c (t - t_sd)^2`` after, the IPM's
   early slider descent ``Sigma ~ Sigma0 + K v0^2 t^2 / 2``) to the raw |f| from the spike
   window's end to where the rise reaches 70 % of the main peak; its uncertainty is the
   profile of the fit's chi^2 (Delta chi^2 = 1 with the residual variance inflated by the
   residuals' correlation) combined with the breakpoint's resolution ``sqrt(scatter / c)``, the
   time the quadratic rise stays within the plateau's scatter. A plateau is *found* only when
   it lasts at least ``MIN_PLATEAU`` (0.4 s, 5 IMU samples), its level is above the jumper's
   free-fall drag (the canopy drags) and the main peak stands clear of it (by 0.3 g and 2x the
   plateau's scatter); otherwise every plateau quantity is None and a note says why. Without
   an IMU (FlySight 1) there is no plateau: the GNSS velocity, filtered by the receiver, blurs
   1-2 s stages.
3. **Drag area of early pressurization.** In the IPM's vertical descent drag is the only
   non-gravitational force, so the IMU reads ``|f| = D / W`` (in g) and, per sample,
   ``Sigma_total = 2 W |f| / (rho v^2)`` (v the GNSS 3-D speed at the IMU time): the drag area
   of the whole system ("read as drag alone", issue 21's basis). The canopy's is that minus the
   jumper's own drag area measured in free fall (:func:`payload_drag_area`).
   The median over the plateau is reported (robust to the line oscillation and a drag dip);
   its uncertainty combines the scatter over the plateau (standard error, inflated by the
   correlation), the GNSS speed accuracy (``2 sAcc / v``) and, for the canopy's, the
   jumper's drag area's own uncertainty (its scatter, and 15 % for standing in for the drag
   under the canopy: the body position changes at line stretch). W and rho are inputs (defaults: 190 lbf, the ISA at
   the deployment hMSL); Sigma scales as W / rho. Ground speed is used: wind is unknown.
4. **v0** = the GNSS 3-D speed at ``t_sd``; uncertainty from ``sd(t_sd) x |dv/dt|``, the
   receiver's lag (0.1 s x |dv/dt|) and sAcc.
5. **Main peak**: the largest |f| averaged over +/- half_width after the spike window; its raw
   height is the largest raw sample within +/- half_width of it; its time after line stretch,
   after the GNSS speed starts to drop and after ``t_sd``; its width at half height (half way
   from the plateau level, or from 1 g, to the peak, on a 3-sample mean).
6. **Speed**: ``t_drop``, where the GNSS speed starts to drop (first fall 1 m/s below v_ff that
   lasts 0.3 s); the speed at the end of the opening (the detection's ``t_end``, median over
   +/- 0.5 s); the time from ``t_drop`` to 90 % of the speed change ``v_ff - v_end``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from chute.core.results import Renamed
from chute.flysight.imu import imu_gnss_lag
from chute.flysight.signals import (
    gnss_specific_force_g,
    moving_mean,
    moving_median,
    quality_filter,
    smoothed_derivative,
    track_speed,
)
from chute.flysight.types import HALF_WIDTH, Opening, Record
from chute.io.flysight_records import GnssTrack, ImuRecord

#: Issue 21's exit weight, used when none is given [N] (190 lbf).
DEFAULT_WEIGHT = 190.0 * 4.4482216152605
#: After line stretch, samples within this belong to the snatch spike [s].
SPIKE_WINDOW = 0.35
#: Shortest plateau reported [s].
MIN_PLATEAU = 0.4
#: The main peak stands clear of the plateau by at least this [g].
MIN_PEAK_EXCESS = 0.3
#: The breakpoint fit (plateau, then the main rise) uses this long before the rise's top [s].
HINGE_WINDOW = 1.2
#: The receiver's lag of the GNSS velocity, an uncertainty of v0 [s].
GNSS_LAG = 0.1
M2_PER_FT2 = 0.09290304
#: Relative uncertainty of the free-fall drag area as the jumper's drag under the canopy [-].
PAYLOAD_CDA_REL = 0.15


def _r(x: float | None, nd: int = 4) -> float | None:
    return None if x is None or not math.isfinite(x) else round(float(x), nd)


#: Largest payload drag area accepted from the free-fall measurement [m^2] (a jumper spread
#: flat at the slowest fall rates is about 0.8 m^2).
PAYLOAD_DRAG_AREA_MAX = 1.5


def payload_drag_area(
    track: GnssTrack,
    imu: ImuRecord | None,
    op: Opening,
    *,
    weight: float,
    density: float,
    half_width: float = HALF_WIDTH,
) -> float:
    """The jumper's own drag area from the second before deployment [m^2].

    Eq. 1's Sigma is the whole system's drag area; the jumper's own (about 0.5 m^2 belly to
    earth, a third of a sport canopy's Sigma0) is measured rather than assumed: the specific
    force before deployment is that drag over the weight, ``|f| = rho CdA v^2 / (2 W)`` (1 g
    in a steady fall), with |f| the median IMU reading over [t_deploy - 1.5, t_deploy - 0.3] s,
    or the GNSS one (slope over +/- ``half_width`` [s]) without IMU; ``weight`` [N] and
    ``density`` [kg/m^3]. Clipped to [0, PAYLOAD_DRAG_AREA_MAX].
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
            f = float(np.median(gnss_specific_force_g(track, half_width)[sel]))
    if not math.isfinite(f) or op.v_ff <= 0:
        return 0.0
    cda = f * weight / (0.5 * density * op.v_ff**2)
    return float(min(max(cda, 0.0), PAYLOAD_DRAG_AREA_MAX))


@dataclass(frozen=True)
class Plateau(Record):
    """An early-pressurization plateau found in the IMU |f| (:func:`_plateau`); times UTC POSIX.

    Attributes
    ----------
    start : float  Its start, the end of the line-stretch spike window [s].
    t_slider_descent, t_slider_descent_sd : float  Its end, the start of slider descent, and
        its uncertainty [s].
    level_g, level_sd_g, scatter_g : float  Median |f| over it, its uncertainty and the robust
        scatter of the samples [g].
    sigma_total, sigma_total_sd : float  Whole system's drag area over it (median) and its
        uncertainty [m^2].
    sigma_sd_total, sigma_sd_total_sd : float  The drag-area ramp's end (the start of slider
        descent) and its uncertainty [m^2].
    sigma_ls_total : float  The ramp's start at line stretch [m^2].
    """

    start: float
    t_slider_descent: float
    t_slider_descent_sd: float
    level_g: float
    level_sd_g: float
    scatter_g: float
    sigma_total: float
    sigma_total_sd: float
    sigma_sd_total: float
    sigma_sd_total_sd: float
    sigma_ls_total: float


@dataclass(frozen=True)
class OpeningStages(Record):
    """The stages of one opening as measured (times UTC POSIX [s]; None: not measurable).

    Attributes
    ----------
    basis : str  ``"imu"`` (FlySight 2 with SENSOR.CSV) or ``"gnss"``.
    kind : str  The detection's kind of jump.
    free_fall_s : float or None  The detection's free-fall time, exit to deployment [s].
    weight, density : float  Inputs of the drag areas [N], [kg/m^3].
    v_ff : float  The detection's speed at deployment [m/s].
    t_line_stretch, t_line_stretch_sd : float  Line stretch and its uncertainty [s].
    line_stretch_spike_g : float or None  Raw IMU spike height [g].
    plateau_found : bool  Whether an early-pressurization plateau was found.
    plateau_start, plateau_end : float or None  Plateau window [s] (end = t_slider_descent).
    plateau_level_g, plateau_level_sd_g, plateau_scatter_g : float or None  Median |f| over
        the plateau, its uncertainty and the robust scatter (1.4826 MAD) of the samples [g].
    sigma0_total, sigma0_total_sd : float or None  Whole system's drag area over the
        plateau, 2 W |f| / (rho v^2), median, and its uncertainty [m^2].
    sigma0, sigma0_sd : float or None  The canopy's: the same minus the jumper's [m^2].
    sigma_sd_total, sigma_sd_total_sd : float or None  Whole system's drag area where slider
        descent starts, the end of early pressurization's linear drag-area ramp fitted to |f|
        over the plateau (``1/2 rho Sigma(t) v^2 / W``, robust least squares), and its
        uncertainty [m^2]: the paper's Sigma0 "just before slider descent". It exceeds
        ``sigma0_total`` when the drag area grows over the plateau (|f| held while the speed
        falls).
    sigma_ls_total : float or None  The same ramp's start at line stretch [m^2] (not below the
        jumper's own).
    payload_drag_area, payload_drag_area_sd : float  The jumper's, from free fall [m^2].
    t_slider_descent, t_slider_descent_sd : float or None  Start of slider descent [s].
    v0, v0_sd : float or None  GNSS 3-D speed at t_slider_descent [m/s].
    dv_dt_plateau : float or None  Mean GNSS acceleration over the plateau [m/s^2].
    imu_peak_g : float or None  Raw IMU max over the opening, spike included [g].
    main_peak_g : float  Raw height of the main peak [g] (GNSS |f| without IMU).
    main_peak_g_smoothed : float  Its height averaged over +/- half_width [g].
    t_main_peak : float  Its time [s].
    main_peak_width_s : float or None  Width at half height [s].
    speed_before_main_peak : float  GNSS speed 0.5 s before the main peak [m/s].
    t_speed_drop : float  Where the GNSS speed starts to drop [s].
    v_end : float  Speed at the end of the opening [m/s].
    t_end : float  The detection's end of the opening [s].
    t_90 : float or None  Time from t_speed_drop to 90 % of the speed change [s].
    half_width : float  Smoothing half-width [s].
    notes : tuple of str

    Uncertainties (1 standard deviation) end in ``_sd``; their old ``*_sigma*`` names are
    deprecated aliases.
    """

    basis: str
    kind: str
    weight: float
    density: float
    v_ff: float
    t_line_stretch: float
    t_line_stretch_sd: float
    line_stretch_spike_g: float | None
    plateau_found: bool
    plateau_start: float | None
    plateau_end: float | None
    plateau_level_g: float | None
    plateau_level_sd_g: float | None
    plateau_scatter_g: float | None
    sigma0_total: float | None
    sigma0_total_sd: float | None
    sigma0: float | None
    sigma0_sd: float | None
    sigma_sd_total: float | None
    sigma_sd_total_sd: float | None
    sigma_ls_total: float | None
    payload_drag_area: float
    payload_drag_area_sd: float
    t_slider_descent: float | None
    t_slider_descent_sd: float | None
    v0: float | None
    v0_sd: float | None
    dv_dt_plateau: float | None
    imu_peak_g: float | None
    main_peak_g: float
    main_peak_g_smoothed: float
    t_main_peak: float
    main_peak_width_s: float | None
    speed_before_main_peak: float
    t_speed_drop: float
    v_end: float
    t_end: float
    t_90: float | None
    half_width: float
    notes: tuple[str, ...] = field(default=())
    free_fall_s: float | None = None

    # derived times ----------------------------------------------------------------------
    @property
    def t_ep(self) -> float | None:
        """Measured early-pressurization time, line stretch to slider descent [s]."""
        if self.t_slider_descent is None:
            return None
        return self.t_slider_descent - self.t_line_stretch

    @property
    def t_ep_sd(self) -> float | None:
        """Its uncertainty (1 standard deviation) [s]."""
        if self.t_slider_descent_sd is None:
            return None
        return math.hypot(self.t_slider_descent_sd, self.t_line_stretch_sd)

    t_ep_sigma = Renamed("t_ep_sd")  # the deprecated name, one release
    t_line_stretch_sigma = Renamed("t_line_stretch_sd")  # the deprecated name, one release
    plateau_level_sigma_g = Renamed("plateau_level_sd_g")  # the deprecated name, one release
    sigma0_total_sigma = Renamed("sigma0_total_sd")  # the deprecated name, one release
    sigma0_sigma = Renamed("sigma0_sd")  # the deprecated name, one release
    sigma_sd_total_sigma = Renamed("sigma_sd_total_sd")  # the deprecated name, one release
    payload_drag_area_sigma = Renamed("payload_drag_area_sd")  # the deprecated name, one release
    t_slider_descent_sigma = Renamed("t_slider_descent_sd")  # the deprecated name, one release
    v0_sigma = Renamed("v0_sd")  # the deprecated name, one release

    @property
    def plateau_duration(self) -> float | None:
        """Plateau duration [s]."""
        if self.plateau_start is None or self.plateau_end is None:
            return None
        return self.plateau_end - self.plateau_start

    @property
    def main_peak_after_line_stretch(self) -> float:
        """Main peak time after line stretch [s]."""
        return self.t_main_peak - self.t_line_stretch

    @property
    def main_peak_after_speed_drop(self) -> float:
        """Main peak time after the GNSS speed starts to drop [s]."""
        return self.t_main_peak - self.t_speed_drop

    @property
    def main_peak_rise(self) -> float | None:
        """From the start of slider descent (plateau end) to the main peak's top [s]."""
        if self.t_slider_descent is None:
            return None
        return self.t_main_peak - self.t_slider_descent

    def to_dict(self) -> dict:
        """JSON object (units in the key names; times UTC ISO or seconds after line stretch)."""
        from chute.io.flysight_parse import utc_iso

        ls = self.t_line_stretch

        def rel(t):
            return None if t is None else _r(t - ls)

        def ft2(x):
            return None if x is None else _r(x / M2_PER_FT2, 3)

        return {
            "basis": self.basis,
            "kind": self.kind,
            "free_fall_s": _r(self.free_fall_s, 3),
            "weight_n": _r(self.weight, 2),
            "density_kg_m3": _r(self.density),
            "v_ff_m_s": _r(self.v_ff, 3),
            "line_stretch_utc": utc_iso(ls),
            "line_stretch_sigma_s": _r(self.t_line_stretch_sd),
            "line_stretch_sd_s": _r(self.t_line_stretch_sd),
            "line_stretch_spike_g": _r(self.line_stretch_spike_g),
            "plateau_found": self.plateau_found,
            "plateau_start_s": rel(self.plateau_start),
            "plateau_end_s": rel(self.plateau_end),
            "plateau_duration_s": _r(self.plateau_duration),
            "plateau_level_g": _r(self.plateau_level_g),
            "plateau_level_sigma_g": _r(self.plateau_level_sd_g),
            "plateau_level_sd_g": _r(self.plateau_level_sd_g),
            "plateau_scatter_g": _r(self.plateau_scatter_g),
            "sigma0_total_m2": _r(self.sigma0_total),
            "sigma0_total_sigma_m2": _r(self.sigma0_total_sd),
            "sigma0_total_sd_m2": _r(self.sigma0_total_sd),
            "sigma0_total_ft2": ft2(self.sigma0_total),
            "sigma0_total_sigma_ft2": ft2(self.sigma0_total_sd),
            "sigma0_total_sd_ft2": ft2(self.sigma0_total_sd),
            "sigma0_m2": _r(self.sigma0),
            "sigma0_sigma_m2": _r(self.sigma0_sd),
            "sigma0_sd_m2": _r(self.sigma0_sd),
            "sigma0_ft2": ft2(self.sigma0),
            "sigma0_sigma_ft2": ft2(self.sigma0_sd),
            "sigma0_sd_ft2": ft2(self.sigma0_sd),
            "sigma_sd_total_m2": _r(self.sigma_sd_total),
            "sigma_sd_total_sigma_m2": _r(self.sigma_sd_total_sd),
            "sigma_sd_total_sd_m2": _r(self.sigma_sd_total_sd),
            "sigma_sd_total_ft2": ft2(self.sigma_sd_total),
            "sigma_ls_total_m2": _r(self.sigma_ls_total),
            "payload_drag_area_m2": _r(self.payload_drag_area),
            "payload_drag_area_sigma_m2": _r(self.payload_drag_area_sd),
            "payload_drag_area_sd_m2": _r(self.payload_drag_area_sd),
            "slider_descent_s": rel(self.t_slider_descent),
            "slider_descent_sigma_s": _r(self.t_slider_descent_sd),
            "slider_descent_sd_s": _r(self.t_slider_descent_sd),
            "t_ep_s": _r(self.t_ep),
            "t_ep_sigma_s": _r(self.t_ep_sd),
            "t_ep_sd_s": _r(self.t_ep_sd),
            "v0_m_s": _r(self.v0, 3),
            "v0_sigma_m_s": _r(self.v0_sd, 3),
            "v0_sd_m_s": _r(self.v0_sd, 3),
            "dv_dt_plateau_m_s2": _r(self.dv_dt_plateau, 3),
            "imu_peak_g": _r(self.imu_peak_g),
            "main_peak_g": _r(self.main_peak_g),
            "main_peak_g_smoothed": _r(self.main_peak_g_smoothed),
            "main_peak_s": rel(self.t_main_peak),
            "main_peak_after_speed_drop_s": _r(self.main_peak_after_speed_drop),
            "main_peak_rise_s": _r(self.main_peak_rise),
            "main_peak_width_s": _r(self.main_peak_width_s),
            "speed_before_main_peak_m_s": _r(self.speed_before_main_peak, 3),
            "speed_drop_s": rel(self.t_speed_drop),
            "speed_end_m_s": _r(self.v_end, 3),
            "end_of_opening_s": rel(self.t_end),
            "t_90_s": _r(self.t_90),
            "smoothing": f"mean over +/- {self.half_width:g} s (IMU |f|)",
            "notes": list(self.notes),
        }


def measure_stages(
    track: GnssTrack,
    imu: ImuRecord | None = None,
    opening: Opening | None = None,
    *,
    weight: float = DEFAULT_WEIGHT,
    density: float | None = None,
    half_width: float = HALF_WIDTH,
) -> OpeningStages:
    """Measure the stages of the opening in a FlySight log (method: module docstring).

    Parameters
    ----------
    track : GnssTrack  The track (unfiltered; the quality filter is applied here).
    imu : ImuRecord, optional  IMU on the GNSS clock (FlySight 2 SENSOR.CSV).
    opening : Opening, optional  A detection to reuse (else :func:`detect_opening` runs).
    weight : float  Exit weight [N] (default 190 lbf).
    density : float, optional  Air density [kg/m^3] (default the ISA at the deployment hMSL).
    half_width : float  Half-width of the |f| average [s].

    Raises
    ------
    ModelError  When no opening is found (from the detection).
    """
    from chute.core.atmosphere import isa_density
    from chute.flysight.detect import detect_opening

    op = opening or detect_opening(track, imu=imu, half_width=half_width)
    rho = float(density) if density is not None else float(isa_density(op.altitude_m))
    good = _crop(quality_filter(track)[0], op.t_deploy - 20.0, op.t_end + 20.0)
    t = good.t
    v = track_speed(good, op.speed_kind, (op.wind_n, op.wind_e))
    s_acc = np.where(np.isfinite(good.s_acc), good.s_acc, 0.5)
    notes: list[str] = []
    cda, cda_sd = _payload_drag_area(good, imu, op, weight=weight, density=rho,
                                     half_width=half_width)  # fmt: skip
    t_drop = _speed_drop(t, v, op)
    v_end = float(np.median(v[(t >= op.t_end - 0.5) & (t <= op.t_end + 0.5)]))
    t_90 = _t_90(t, v, op, t_drop, v_end)
    common = dict(
        kind=op.kind, free_fall_s=op.free_fall_s, weight=float(weight), density=rho, v_ff=op.v_ff,
        payload_drag_area=cda, payload_drag_area_sd=cda_sd, t_speed_drop=t_drop,
        v_end=v_end, t_end=op.t_end, t_90=t_90, half_width=half_width,
    )  # fmt: skip
    if imu is None or np.count_nonzero((imu.t >= op.t_deploy) & (imu.t <= op.t_end)) < 8:
        return _gnss_stages(good, t, v, op, half_width=half_width, notes=notes, common=common)
    sel = (imu.t >= op.t_deploy - 1.0) & (imu.t <= op.t_end + 1.0)
    ti, fi = imu.t[sel], imu.specific_force_g[sel]
    t = _lag_corrected_times(track, imu, op, half_width, t, notes)
    period = float(np.median(np.diff(ti)))
    # 1. line stretch: the spike
    t_ls, spike, t_ls_sd = _line_stretch(ti, fi, op, period)
    opening_win = (ti >= op.t_deploy - 0.5) & (ti <= op.t_end)
    imu_peak = float(np.max(fi[opening_win]))
    # 5. main peak (smoothed), after the spike window
    t_pk, pk_s, pk_raw = _main_peak(ti, fi, t_ls, op, half_width)
    # 2. plateau and the start of slider descent
    plat = _plateau(
        ti, fi, t_ls=t_ls, t_pk=t_pk, pk_s=pk_s, cda=cda, weight=weight, density=rho, t=t, v=v,
        notes=notes,
    )  # fmt: skip
    f3 = moving_mean(ti, fi, 1.5 * period)
    base = plat.level_g if plat is not None else 1.0
    width = _width(ti, f3, t_pk, 0.5 * (base + float(f3[np.argmin(np.abs(ti - t_pk))])))
    vals = _no_plateau()
    if plat is not None:
        vals.update(_plateau_values(plat, t, v, s_acc, cda, cda_sd))
        notes.append(
            "Sigma0: median of 2 W |f| / (rho v^2) over the plateau (ground speed, W "
            f"{weight:.0f} N, rho {rho:.3f} kg/m^3), the canopy's minus the jumper's free-fall "
            "drag area"
        )
    return OpeningStages(
        basis="imu", t_line_stretch=t_ls, t_line_stretch_sd=t_ls_sd,
        line_stretch_spike_g=spike, imu_peak_g=imu_peak, main_peak_g=pk_raw,
        main_peak_g_smoothed=pk_s, t_main_peak=t_pk, main_peak_width_s=width,
        speed_before_main_peak=float(np.interp(t_pk - 0.5, t, v)),
        notes=tuple(op.notes) + tuple(notes), **common, **vals,
    )  # fmt: skip


def _no_plateau() -> dict:
    """The :class:`OpeningStages` fields of the plateau and slider descent when none is found."""
    return dict(
        plateau_found=False, plateau_start=None, plateau_end=None, plateau_level_g=None,
        plateau_level_sd_g=None, plateau_scatter_g=None, sigma0_total=None,
        sigma0_total_sd=None, sigma0=None, sigma0_sd=None, sigma_sd_total=None,
        sigma_sd_total_sd=None, sigma_ls_total=None, t_slider_descent=None,
        t_slider_descent_sd=None, v0=None, v0_sd=None, dv_dt_plateau=None,
    )  # fmt: skip


def _gnss_stages(
    good: GnssTrack,
    t: np.ndarray,
    v: np.ndarray,
    op: Opening,
    *,
    half_width: float,
    notes: list[str],
    common: dict,
) -> OpeningStages:
    """The stages without an IMU: line stretch at the GNSS deployment, the main peak the largest
    GNSS ``|dV/dt - g|`` [g] over +/- ``half_width`` [s] in the opening; no spike, no plateau."""
    f_g = gnss_specific_force_g(good, half_width)
    win = (t >= op.t_deploy) & (t <= op.t_end)
    i = int(np.flatnonzero(win)[np.argmax(f_g[win])]) if np.any(win) else int(np.argmin(
        np.abs(t - op.t_peak)))  # fmt: skip
    notes.append(
        "no IMU: no line-stretch spike and no plateau (the receiver-filtered GNSS velocity "
        "blurs the stages); line stretch is the GNSS deployment, the main peak the GNSS "
        f"|dV/dt - g| over +/- {half_width:g} s"
    )
    return OpeningStages(
        basis="gnss", t_line_stretch=op.t_deploy, t_line_stretch_sd=0.15,
        line_stretch_spike_g=None, imu_peak_g=None, main_peak_g=float(f_g[i]),
        main_peak_g_smoothed=float(f_g[i]), t_main_peak=float(t[i]), main_peak_width_s=None,
        speed_before_main_peak=float(np.interp(t[i] - 0.5, t, v)),
        notes=tuple(op.notes) + tuple(notes), **common, **_no_plateau(),
    )  # fmt: skip


def _lag_corrected_times(
    track: GnssTrack, imu: ImuRecord, op: Opening, half_width: float, t: np.ndarray, notes: list
) -> np.ndarray:
    """The GNSS times [s] at which to read the speed that goes with the IMU samples.

    The receiver's filter makes the GNSS velocity lag the IMU: the speed of an IMU sample is read
    at its time plus the measured lag (:func:`imu_gnss_lag`, when under 0.5 s), else at its own
    time. Appends a note saying which.
    """
    lag = imu_gnss_lag(track, imu, op, half_width)
    if math.isfinite(lag) and abs(lag) < 0.5:
        t = t + lag
        notes.append(f"GNSS speed read {-lag:+.2f} s ahead of the IMU (its measured lag)")
    else:
        notes.append("IMU-GNSS lag not determined: GNSS speed read at the IMU times")
    return t


def _line_stretch(
    ti: np.ndarray, fi: np.ndarray, op: Opening, period: float
) -> tuple[float, float, float]:
    """Line stretch from the IMU spike near the deployment: ``(t_ls [s], spike [g], its
    uncertainty [s])``, half a sample period before the spike's sample (inside the snatch)."""
    sp = (ti >= op.t_deploy - 0.3) & (ti <= op.t_deploy + SPIKE_WINDOW)
    k = int(np.flatnonzero(sp)[np.argmax(fi[sp])])
    # the spike's sample is inside the snatch; line stretch is half a sample before it
    t_ls, spike = float(0.5 * (ti[k - 1] + ti[k])) if k > 0 else float(ti[k]), float(fi[k])
    return t_ls, spike, 0.5 * period


def _main_peak(
    ti: np.ndarray, fi: np.ndarray, t_ls: float, op: Opening, half_width: float
) -> tuple[float, float, float]:
    """The main peak after the spike window: ``(t [s], smoothed |f| [g], raw |f| [g])``, the
    largest mean |f| over +/- ``half_width`` [s] and the largest raw |f| within it."""
    fs = moving_mean(ti, fi, half_width)
    after = (ti >= t_ls + SPIKE_WINDOW) & (ti <= op.t_end)
    if np.count_nonzero(after) < 3:
        after = ti >= t_ls + SPIKE_WINDOW
    j = int(np.flatnonzero(after)[np.argmax(fs[after])])
    t_pk, pk_s = float(ti[j]), float(fs[j])
    near = np.abs(ti - t_pk) <= half_width
    pk_raw = float(np.max(fi[near & (ti >= t_ls + SPIKE_WINDOW)]))
    return t_pk, pk_s, pk_raw


def _plateau_values(
    plat: Plateau, t: np.ndarray, v: np.ndarray, s_acc: np.ndarray, cda: float, cda_sd: float
) -> dict:
    """The :class:`OpeningStages` fields of a found plateau: its level, Sigma0 [m^2] (the
    canopy's, less the jumper's ``cda`` [m^2]), the start of slider descent [s] and v0 there
    [m/s] with its uncertainty (timing, GNSS lag and sAcc), and the plateau's mean dV/dt [m/s^2].
    """
    t_sd, t_sd_sig = plat.t_slider_descent, plat.t_slider_descent_sd
    dvdt = smoothed_derivative(t, v, 0.3)
    a_sd = abs(float(np.interp(t_sd, t, dvdt)))
    sacc_sd = float(np.interp(t_sd, t, s_acc))
    v0 = float(np.interp(t_sd, t, v))
    v0_sig = math.sqrt((t_sd_sig * a_sd) ** 2 + (GNSS_LAG * a_sd) ** 2 + sacc_sd**2)
    in_p = (t >= plat.start) & (t <= t_sd)
    dv_pl = float(np.mean(dvdt[in_p])) if np.any(in_p) else math.nan
    s0, s0_sig = plat.sigma_total, plat.sigma_total_sd
    return dict(
        plateau_found=True, plateau_start=plat.start, plateau_end=t_sd,
        plateau_level_g=plat.level_g, plateau_level_sd_g=plat.level_sd_g,
        plateau_scatter_g=plat.scatter_g, sigma0_total=s0, sigma0_total_sd=s0_sig,
        sigma0=s0 - cda, sigma0_sd=math.hypot(s0_sig, cda_sd),
        sigma_sd_total=plat.sigma_sd_total, sigma_sd_total_sd=plat.sigma_sd_total_sd,
        sigma_ls_total=plat.sigma_ls_total, t_slider_descent=t_sd,
        t_slider_descent_sd=t_sd_sig, v0=v0, v0_sd=v0_sig, dv_dt_plateau=dv_pl,
    )  # fmt: skip


def _crop(track: GnssTrack, t0: float, t1: float) -> GnssTrack:
    """The track's rows within [t0, t1] [s]."""
    keep = (track.t >= t0) & (track.t <= t1)
    names = ("t", "lat", "lon", "h_msl", "vel_n", "vel_e", "vel_d", "h_acc", "v_acc", "s_acc",
             "num_sv")  # fmt: skip
    return replace(track, **{n: getattr(track, n)[keep] for n in names})


def _payload_drag_area(
    good: GnssTrack,
    imu: ImuRecord | None,
    op: Opening,
    *,
    weight: float,
    density: float,
    half_width: float,
) -> tuple[float, float]:
    """The jumper's drag area (:func:`payload_drag_area`) [m^2] and its uncertainty from the
    scatter of |f| over the same window and the speed's accuracy."""
    cda = payload_drag_area(good, imu, op, weight=weight, density=density, half_width=half_width)
    lo, hi = op.t_deploy - 1.5, op.t_deploy - 0.3
    rel = 0.1
    if imu is not None:
        sel = (imu.t >= lo) & (imu.t <= hi)
        f = imu.specific_force_g[sel]
        if f.size >= 3 and np.median(f) > 0:
            rel = 1.2533 * _mad(f) / math.sqrt(max(f.size / 3.0, 1.0)) / float(np.median(f))
    # and 15 % for standing in for the jumper's drag under the canopy (body position changes
    # at line stretch; the pilot chute's drag is in the free-fall window)
    rel = math.sqrt(rel**2 + (2.0 * 0.3 / max(op.v_ff, 1.0)) ** 2 + PAYLOAD_CDA_REL**2)
    return cda, cda * rel


def _mad(x: np.ndarray) -> float:
    """Robust scatter, 1.4826 x median absolute deviation."""
    return float(1.4826 * np.median(np.abs(x - np.median(x)))) if x.size else math.nan


def _plateau(
    ti: np.ndarray,
    fi: np.ndarray,
    *,
    t_ls: float,
    t_pk: float,
    pk_s: float,
    cda: float,
    weight: float,
    density: float,
    t: np.ndarray,
    v: np.ndarray,
    notes: list[str],
) -> Plateau | None:
    """The early-pressurization plateau and the start of slider descent, or None (+ a note):
    from the IMU samples ``ti`` [s], ``fi`` [g], line stretch ``t_ls`` and the main peak's time
    ``t_pk`` [s] and smoothed height ``pk_s`` [g], the jumper's drag area ``cda`` [m^2], weight
    [N] and density [kg/m^3], the GNSS speed ``v`` [m/s] at times ``t`` [s]."""
    rho = density
    start = t_ls + SPIKE_WINDOW
    reg = (ti >= start) & (ti <= t_pk)
    if t_pk - start < MIN_PLATEAU or np.count_nonzero(reg) < 6:
        notes.append(
            f"no plateau: the main peak comes {t_pk - t_ls:.2f} s after line stretch, too soon "
            "after the spike for an early-pressurization stage to be measured"
        )
        return None
    tr, fr = ti[reg], fi[reg]
    level, t_sd, chi, grid, n_fit, c_rise = math.nan, t_pk, None, None, 0, math.nan
    f3 = moving_mean(tr, fr, 0.1)
    for _ in range(3):  # the fit's end depends on the level: iterate
        lv = float(np.median(fr[tr <= t_sd])) if np.any(tr <= t_sd) else float(fr[0])
        top = lv + 0.7 * (pk_s - lv)
        # the rise's top: the last upward crossing of ``top`` before the peak (an earlier one
        # is the spike's tail or a swing, not the main rise)
        below = np.flatnonzero((f3 < top) & (tr < t_pk))
        end = tr[min(below[-1] + 1, tr.size - 1)] if below.size else t_pk
        # the hinge sees the last HINGE_WINDOW s before the rise's top only: earlier, the
        # recovery from the mid-opening dip would pass for the start of the rise; a breakpoint
        # at the window's first point is not bracketed (a slow rise, at a hop-and-pop's low
        # speed, starts earlier): the window grows by HINGE_WINDOW, up to the spike window
        fit = _hinge_search(tr, fr, start, max(end, start + MIN_PLATEAU), end)
        if fit is None:
            break
        grid, n_fit, chi, lvl, curv, i_b = fit
        t_sd, level, c_rise = float(grid[i_b]), float(lvl[i_b]), float(curv[i_b])
    if chi is None or not math.isfinite(level):
        notes.append("no plateau: too few IMU samples between the spike and the main peak")
        return None
    pl = (tr >= start) & (tr <= t_sd)
    n_pl = int(np.count_nonzero(pl))
    scatter = _mad(fr[pl]) if n_pl else math.nan
    f_free = cda * 0.5 * rho * np.interp(tr[pl], t, v) ** 2 / weight if n_pl else np.array([])
    if t_sd - start < MIN_PLATEAU or n_pl < 5:
        notes.append(
            f"no plateau: |f| rises to the main peak {t_sd - t_ls:.2f} s after line stretch, "
            f"less than {MIN_PLATEAU:g} s after the spike window"
        )
        return None
    med = float(np.median(fr[pl]))
    # the main peak is narrow (0.2-0.6 s): its height over the plateau on the 0.1 s mean
    near = np.abs(tr - t_pk) <= 0.15
    pk_c = max(pk_s, float(np.max(f3[near]))) if np.any(near) else pk_s
    if pk_c - med < max(MIN_PEAK_EXCESS, 2.0 * scatter):
        notes.append(
            f"no plateau: the main peak ({pk_c:.2f} g, 0.1 s mean) does not stand clear of the "
            f"|f| before it ({med:.2f} g, scatter {scatter:.2f} g)"
        )
        return None
    if med < float(np.median(f_free)) + 0.25:
        notes.append(
            f"no plateau: |f| before the main rise ({med:.2f} g) is not above the jumper's own "
            "drag: no early-pressurization drag is seen"
        )
        return None
    # uncertainty of t_sd: Delta chi^2 = 1, residual variance inflated by the correlation
    s2 = float(np.min(chi)) / max(n_fit - 3, 1) * 2.0
    ok = grid[chi <= np.min(chi) + s2]
    t_sd_sig = max(0.5 * float(ok[-1] - ok[0]), 0.5 * float(np.median(np.diff(ti))))
    # the rise starts as (t - t_sd)^2: for sqrt(scatter / c) after t_sd it stays within the
    # plateau's scatter, where no breakpoint fit can place it (the resolution of t_sd)
    if c_rise > 0 and math.isfinite(scatter):
        t_sd_sig = math.hypot(t_sd_sig, math.sqrt(scatter / c_rise))
    n_eff = max(n_pl / 2.0, 1.0)  # ~0.15 s correlation of the oscillation and body motion
    lev_sig = 1.2533 * scatter / math.sqrt(n_eff)
    vp = np.interp(tr[pl], t, v)
    sig_i = 2.0 * weight * fr[pl] / (rho * vp**2)
    s_tot = float(np.median(sig_i))
    s_sig = 1.2533 * _mad(sig_i) / math.sqrt(n_eff)
    s_sig = math.hypot(s_sig, s_tot * 2.0 * 0.3 / float(np.median(vp)))
    # early pressurization's linear drag-area ramp, line stretch to slider descent, fitted to
    # |f| over the plateau (1/2 rho Sigma(t) v^2 / W with the GNSS speed): on real plateaus |f|
    # is held while the speed falls, so the drag area grows convexly (as 1/v^2); the ramp's
    # load then tracks the plateau's from its start (a ramp built from medians, ending at the
    # last 0.5 s and averaging the plateau's median, started 1.4x above the plateau's load
    # at line stretch and put the model's largest load there on low-K jumps)
    q = 0.5 * rho * vp**2 / weight
    ramp = _ramp_fit(tr[pl], fr[pl], q, t_ls, t_sd, n_eff)
    if ramp is not None:
        s_ls, s_end, s_end_sig = ramp
        s_end_sig = math.hypot(s_end_sig, s_end * 2.0 * 0.3 / float(np.median(vp)))
    else:  # too few samples for a slope: a constant drag area, the plateau's median
        s_ls, s_end, s_end_sig = s_tot, s_tot, s_sig
    s_ls = max(s_ls, cda)
    return Plateau(
        start=start, t_slider_descent=t_sd, t_slider_descent_sd=t_sd_sig, level_g=med,
        level_sd_g=lev_sig, scatter_g=scatter, sigma_total=s_tot, sigma_total_sd=s_sig,
        sigma_sd_total=s_end, sigma_sd_total_sd=s_end_sig, sigma_ls_total=s_ls,
    )  # fmt: skip


def _ramp_fit(t, f, q, t_ls, t_sd, n_eff) -> tuple[float, float, float] | None:
    """The linear drag-area ramp ``Sigma(t)`` from ``t_ls`` to ``t_sd`` [s] whose load
    ``q Sigma(t)`` best matches the |f| samples ``f`` [g] (``q = rho v^2 / 2 W`` [g/m^2]),
    robustly (Huber weights, 1.345 x the residuals' MAD scale): (Sigma at t_ls, Sigma at t_sd,
    the latter's uncertainty [m^2], the residual variance inflated by ``n / n_eff``), or None
    when the samples do not span the plateau or the ramp's end is not positive (a start below
    the jumper's own drag area is raised to it by the caller)."""
    if t.size < 6 or t_sd - t_ls <= 0 or np.ptp(t) < 0.3:
        return None
    x = (t - t_ls) / (t_sd - t_ls)
    a = np.column_stack([q * (1.0 - x), q * x])
    w = np.ones_like(f)
    for _ in range(5):
        coef = np.linalg.lstsq(a * w[:, None], f * w, rcond=None)[0]
        r = f - a @ coef
        scale = 1.4826 * float(np.median(np.abs(r))) + 1e-12
        u = np.abs(r) / (1.345 * scale)
        w = np.sqrt(np.where(u <= 1.0, 1.0, 1.0 / np.maximum(u, 1e-12)))
    s_ls, s_sd = (float(c) for c in coef)
    if not (math.isfinite(s_ls) and math.isfinite(s_sd)) or s_sd <= 0.0:
        return None
    aw = a * w[:, None]
    var = float(np.sum((w * r) ** 2)) / max(t.size - 2, 1) * (t.size / n_eff)
    cov = var * np.linalg.inv(aw.T @ aw)
    return s_ls, s_sd, math.sqrt(max(float(cov[1, 1]), 0.0))


def _hinge_search(tr, fr, start, last, end):
    """The plateau-then-rise breakpoint fit (:func:`_hinge_chi2`) over the samples from
    HINGE_WINDOW s before the rise's top ``end`` to ``last`` [s], the window widened by
    HINGE_WINDOW while the best breakpoint is its first (up to ``start``, 4 widenings):
    (grid, samples used, chi^2, level, curvature, best index), or None (too few samples)."""
    width, out = HINGE_WINDOW, None
    for _ in range(4):
        use = (tr <= last) & (tr >= end - width)
        tt, ff = tr[use], fr[use]
        lo = max(start, end - width)
        grid = np.arange(lo, tt[-1] - 0.05, 0.01) if tt.size else tt
        if tt.size < 6 or grid.size < 3:
            return out
        chi, lvl, curv = _hinge_chi2(tt, ff, grid)
        i_b = int(np.argmin(chi))
        out = (grid, tt.size, chi, lvl, curv, i_b)
        if i_b > 0 or lo <= start:
            return out
        width += HINGE_WINDOW
    return out


def _hinge_chi2(t: np.ndarray, f: np.ndarray, tb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least squares of ``f = L`` before each breakpoint ``tb``, ``L + c (t - tb)^2`` after:
    (chi^2, L, c) per breakpoint (closed-form 2-parameter normal equations)."""
    x = np.clip(t[None, :] - tb[:, None], 0.0, None) ** 2
    n, sx, sxx = t.size, x.sum(1), (x * x).sum(1)
    sf, sxf = f.sum(), x @ f
    det = n * sxx - sx * sx
    ok = det > 1e-12
    c = np.where(ok, (n * sxf - sx * sf) / np.where(ok, det, 1.0), 0.0)
    lv = (sf - c * sx) / n
    r = f[None, :] - lv[:, None] - c[:, None] * x
    return np.sum(r * r, axis=1), lv, c


def _width(ti: np.ndarray, f3: np.ndarray, t_pk: float, half: float) -> float | None:
    """Width [s] of the peak at ``t_pk`` where ``f3`` crosses ``half`` on both sides."""
    j = int(np.argmin(np.abs(ti - t_pk)))
    lo = j
    while lo > 0 and f3[lo] > half:
        lo -= 1
    hi = j
    while hi < ti.size - 1 and f3[hi] > half:
        hi += 1
    if f3[lo] > half or f3[hi] > half:
        return None

    def cross(a, b):
        return ti[a] + (half - f3[a]) * (ti[b] - ti[a]) / (f3[b] - f3[a])

    return float(cross(hi - 1, hi) - cross(lo, lo + 1))


def _speed_drop(t: np.ndarray, v: np.ndarray, op: Opening) -> float:
    """Where the GNSS speed starts to drop [s]: the first time after t_deploy - 0.5 s that it
    falls 1 m/s below v_ff and stays there for 0.3 s (interpolated)."""
    thr = op.v_ff - 1.0
    idx = np.flatnonzero((t >= op.t_deploy - 0.5) & (t <= op.t_end))
    for i in idx:
        run = (t >= t[i]) & (t <= t[i] + 0.3)
        if v[i] < thr and np.all(v[run] < thr):
            if i > 0 and v[i - 1] >= thr:
                return float(t[i - 1] + (v[i - 1] - thr) / (v[i - 1] - v[i]) * (t[i] - t[i - 1]))
            return float(t[i])
    return op.t_deploy


def _t_90(t, v, op, t_drop, v_end) -> float | None:
    """Time from t_drop to 90 % of the speed change v_ff - v_end [s] (moving median speed)."""
    w = (t >= t_drop - 0.5) & (t <= op.t_end + 15.0)
    tw = t[w]
    vs = moving_median(tw, v[w], 0.15)
    thr = op.v_ff - 0.9 * (op.v_ff - v_end)
    idx = np.flatnonzero((tw >= t_drop) & (vs <= thr))
    return float(tw[idx[0]] - t_drop) if idx.size else None
