"""FlySight openings: quality filter, detection of the deployment and of the end of the opening.

Which speed is fitted, and why
------------------------------
The IPM is one-dimensional: ``m dv/dt = W - 1/2 rho Sigma v^2`` along a vertical path. While the
canopy only drags (no lift), the along-path equation of a 3-D jump is ``m d|V|/dt = W cos(gamma)
- D`` (gamma: path angle from the vertical): it departs from Eq. 1 by ``W (1 - cos gamma)`` only,
while the vertical one departs by ``D (1 - cos gamma)``, several times more. Lift turns the
velocity without changing ``|V|``. chute therefore fits the **3-D speed** (``speed="total"``;
``"vertical"`` fits velD; ``"air"`` removes the free-fall horizontal velocity as wind).

Detection (every threshold is a physical statement, not tuned to a file)
-----------------------------------------------------------------------
1. **Quality filter.** Rows whose own accuracy fields say they are poor are dropped before any
   search: ``sAcc > s_acc_max`` (2 m/s) or ``numSV < num_sv_min`` (6), where the fields exist.
   FlySight start-up rows (a few satellites, sAcc of 3-40 m/s, wild velocities) go this way.
2. **Exit**: when the jumper left the aircraft. The jump is found where velD stays above
   ``v_exit`` (10 m/s) for 1 s (an aircraft climbing or descending stays below it); the exit
   is the last time before that the smoothed velD was within 1 m/s of the aircraft's own, less
   the 0.1 s 1 m/s takes at g (in the first second out the jumper's vertical drag is small:
   velD grows at nearly g). The crossing itself comes ~1.3 s after leaving, at line stretch on
   a short hop-and-pop. The quiet free fall of 4. is looked for from EXIT_SETTLE (1 s) after
   exit, the IMU onset from IMU_AFTER_EXIT (0.8 s): exit blips are not taken.
3. **Opening**: the first time after exit where the GNSS specific force ``|dV/dt - g|`` (slope of
   a line over +/- half_width) exceeds ``f_open`` (1.5 g; steady fall and flight are 1 g, an
   aircraft turn at 45 deg bank 1.4 g) *and* the jumper then flies a canopy: the median velD over
   the 2-12 s that follow is below ``v_canopy_max`` (12 m/s). A speed-skydiving flare, or a
   tracker's flare, followed by more fast fall is not taken. The peak ``t_peak`` is the largest
   specific force within 6 s of that point.
4. **Deployment** = the start of the canopy's drag on the jumper: the end of the last quiet
   stretch (``quiet``, 0.5 s) before the peak during which the specific force (moving median)
   stayed under the jumper's own drag ``c |V|^2`` (c the lowest ratio in the 6 s before the
   peak) times ``1 + deploy_rel`` (and ``deploy_g`` above it). A dip of the deceleration
   mid-opening is not quiet: the canopy's drag keeps |f| far above the jumper's own. With an
   IMU the onset is refined by the IMU's step (:func:`.flysight_imu.imu_onset`: the largest
   rise of |f|, 3 samples after minus 3 before): within -0.3/+0.4 s of the GNSS onset for a
   steady fall (STEADY_AFTER 8 s with an RMS slope of the speed and velD under ``steady_g``
   0.25 g over the 2 s before, or STEADY_ANYWAY 12 s), and from up to 2.5 s before it
   otherwise, after a fall whose weak early pressurization the GNSS sees late (there the
   earliest rise of at least 70 % of the largest:
   slider descent's rise after a short t_ep is often larger than line stretch's). ``v_ff`` is
   the speed of a line through the 0.6 s before the deployment.
5. **Kind**, from the free-fall time ``free_fall_s`` (exit to deployment): ``"hop_and_pop"``
   when it is under ``min_free_fall`` (5.8 s: deployed before the vertical speed could reach
   80 % of terminal, ``(v_t / g) atanh(0.8)`` at v_t = 52 m/s), otherwise ``"free_fall"``.
   v_ff of a hop-and-pop is the speed at deployment, not a terminal speed, and a note says so;
   a free fall that was not steady (a flare, a track, a 6-12 s delay) keeps its kind and gets
   a note.
6. **End of the opening** = the speed settling into canopy flight: the first time after the peak
   that the speed is within ``max(1 m/s, 10 %)`` of the opening's drop above its floor (its
   lowest value in the 10 s after the peak); with an IMU, not before the smoothed specific
   force has decayed to ``1 g + 30 %`` of the main peak's excess above 1 g. The horizontal speed
   is not used: it dips and recovers at line stretch on real logs.

This module holds :func:`detect_opening`; its settings and result types are in
:mod:`chute.flysight.types`, the IMU's part (onset, decay, peak, lag) in
:mod:`chute.flysight.imu`, the signal processing in :mod:`chute.flysight.signals`
(all re-exported here).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from chute.core.constants import G0
from chute.errors import ModelError
from chute.flysight.imu import imu_decay, imu_onset
from chute.flysight.signals import (
    gnss_specific_force_g,
    local_line,
    moving_median,
    quality_filter,
    smoothed_derivative,
    track_speed,
)
from chute.flysight.types import DetectionSettings, Opening
from chute.io.flysight_records import GnssTrack, ImuRecord

#: Fallback for the jumper's own drag, |f| = (|V| / v_t)^2 g, when no free fall precedes [m/s].
JUMPER_TERMINAL_SPEED = 52.0
#: How far before the GNSS estimate the IMU onset of a hop-and-pop is searched [s].
IMU_LOOKBACK = 2.5
#: For this long after leaving the aircraft the jumper turns from the aircraft's frame into the
#: relative wind (|f| falls from 1 g to the drag of the aircraft's 35-45 m/s airspeed, and
#: swings): no quiet free fall, and no jumper's own drag, is read there [s].
EXIT_SETTLE = 1.0
#: No line stretch comes sooner after leaving the aircraft [s] (the pilot chute is thrown,
#: inflates and lifts the bag to line stretch in 0.4-1 s, after the jumper has let go of the
#: aircraft): exit blips are not searched for the IMU onset.
IMU_AFTER_EXIT = 0.8


def detect_opening(
    track: GnssTrack,
    speed: str = "total",
    *,
    imu: ImuRecord | None = None,
    settings: DetectionSettings | None = None,
    half_width: float | None = None,
) -> Opening:
    """Find exit, deployment, peak and end of the main opening (method: module docstring).

    Parameters
    ----------
    track : GnssTrack  The FlySight track (unfiltered: the quality filter is applied here).
    speed : str  ``"total"`` (default), ``"vertical"`` or ``"air"``.
    imu : ImuRecord, optional  On the GNSS clock; refines the end of the opening.
    settings : DetectionSettings, optional  Thresholds (defaults documented there).
    half_width : float, optional  Overrides ``settings.half_width`` [s].

    Raises
    ------
    ModelError  When no exit or no opening followed by canopy flight is found.
    """
    cfg = settings or DetectionSettings()
    if half_width is not None:
        cfg = replace(cfg, half_width=half_width)
    half_width = cfg.half_width
    track_speed(track, speed)  # validates the name
    track, n_bad = quality_filter(track, cfg.s_acc_max, cfg.num_sv_min)
    t, vd = track.t, track.vel_d
    notes = []
    if n_bad:
        notes.append(
            f"{n_bad} GNSS rows dropped by the accuracy filter (sAcc > {cfg.s_acc_max:g} m/s "
            f"or numSV < {cfg.num_sv_min})"
        )
    # 2. exit; 3. opening and its peak
    t_exit = _find_exit(t, moving_median(t, vd, half_width), cfg)
    f_g = gnss_specific_force_g(track, half_width)
    i_pk = _find_opening_peak(t, vd, f_g, t_exit, cfg)
    # 4. deployment
    s = track.speed
    t_dep, ratio = _find_deployment(t, s, f_g, t_exit, i_pk, cfg=cfg, notes=notes)
    wind = (0.0, 0.0)
    if speed == "air":
        ff = (t >= t_dep - 1.0) & (t < t_dep)
        wind = (float(np.mean(track.vel_n[ff])), float(np.mean(track.vel_e[ff])))
        notes.append(
            f"wind taken as the free-fall horizontal velocity N {wind[0]:.2f}, E {wind[1]:.2f} m/s"
        )
    v = track_speed(track, speed, wind)
    v_dep = _speed_at(t, v, t_dep)
    # the steadiness of the fall before the GNSS onset says how far the IMU may refine it
    steady, slope_ok, ff_a, a_fit = _steady_fall(t, v, vd, t_dep, t_exit, cfg=cfg)
    if imu is not None:
        t_imu = _imu_deployment(imu, steady, t, s, ratio=ratio, t_dep=t_dep, t_exit=t_exit,
                                cfg=cfg)  # fmt: skip
        if t_imu != t_dep:
            t_dep = t_imu
            v_dep = _speed_at(t, v, t_dep)
    # 5. kind, from the free-fall time
    kind = _jump_kind(t_dep - t_exit, ff_a, slope_ok, cfg=cfg, notes=notes)
    # 6. end of the opening: the speed settles into canopy flight
    t_end = _end_of_opening(t, v, i_pk, t_dep, v_dep, imu=imu, half_width=half_width)
    inwin = (t >= t_dep) & (t <= t_end)
    return Opening(
        speed_kind=speed,
        kind=kind,
        t_exit=t_exit,
        t_deploy=float(t_dep),
        t_peak=float(t[i_pk]),
        t_end=t_end,
        v_ff=float(v_dep),
        free_fall_a_rms_g=ff_a,
        altitude_m=float(np.interp(t_dep, t, track.h_msl)),
        a_max_g=float(np.max(a_fit[inwin])) if np.any(inwin) else float(a_fit[i_pk]),
        half_width=half_width,
        n_filtered=n_bad,
        wind_n=wind[0],
        wind_e=wind[1],
        notes=tuple(notes),
    )


def _find_exit(t: np.ndarray, vd_s: np.ndarray, cfg: DetectionSettings) -> float:
    """Exit: the first time [s] the smoothed velD ``vd_s`` [m/s] rises above ``cfg.v_exit`` and
    stays there for 1 s.

    Raises
    ------
    ModelError  No such time.
    """
    fast = vd_s > cfg.v_exit
    t_exit = None
    for i in np.flatnonzero(fast & ~np.concatenate([[False], fast[:-1]])):
        run = (t >= t[i]) & (t <= t[i] + 1.0)
        if np.all(fast[run]) and t[run][-1] >= t[i] + 0.8:
            t_exit = float(t[i])
            break
    if t_exit is None:
        raise ModelError(
            f"no exit found: velD never stays above {cfg.v_exit:g} m/s for 1 s "
            "(no jump in this log?)"
        )
    return _leaving_time(t, vd_s, t_exit)


def _leaving_time(t: np.ndarray, vd_s: np.ndarray, t_cross: float) -> float:
    """When the jumper left the aircraft [s], from the time ``t_cross`` [s] the smoothed velD
    ``vd_s`` [m/s] passed ``v_exit``.

    In the first second out the jumper's vertical drag is small (his speed is the aircraft's
    horizontal airspeed): velD grows from the aircraft's own (the median over the 3 s ending
    2 s before ``t_cross``, 0 when the log starts later) at nearly g. The exit is the last time
    before ``t_cross`` that velD was within 1 m/s of the aircraft's, less the 0.1 s that 1 m/s
    takes at g; ``t_cross`` itself, about 1.3 s later, when velD was never that low.
    """
    pre = (t >= t_cross - 5.0) & (t <= t_cross - 2.0)
    vd_ac = float(np.median(vd_s[pre])) if np.count_nonzero(pre) >= 3 else 0.0
    low = np.flatnonzero((t < t_cross) & (t >= t_cross - 4.0) & (vd_s <= vd_ac + 1.0))
    if low.size == 0:
        return t_cross
    return max(float(t[low[-1]]) - 1.0 / G0, float(t[0]))


def _find_opening_peak(
    t: np.ndarray, vd: np.ndarray, f_g: np.ndarray, t_exit: float, cfg: DetectionSettings
) -> int:
    """Index of the opening's peak: the largest specific force ``f_g`` [g] within 6 s of the
    first sample after exit above ``cfg.f_open`` that canopy flight follows (median velD
    [m/s] below ``cfg.v_canopy_max`` 2-12 s later).

    Raises
    ------
    ModelError  No such sample.
    """
    i_open = None
    for i in np.flatnonzero((t > t_exit) & (f_g > cfg.f_open)):
        after = (t >= t[i] + 2.0) & (t <= t[i] + 12.0)
        if np.count_nonzero(after) >= 5 and np.median(vd[after]) < cfg.v_canopy_max:
            i_open = int(i)
            break
    if i_open is None:
        raise ModelError(
            f"no opening found: no specific force above {cfg.f_open:g} g after exit followed by "
            f"canopy flight (median velD below {cfg.v_canopy_max:g} m/s)"
        )
    win = (t >= t[i_open]) & (t <= t[i_open] + 6.0)
    return int(np.flatnonzero(win)[np.argmax(f_g[win])])


def _find_deployment(
    t: np.ndarray,
    s: np.ndarray,
    f_g: np.ndarray,
    t_exit: float,
    i_pk: int,
    *,
    cfg: DetectionSettings,
    notes: list[str],
) -> tuple[float, float]:
    """Deployment: the end of the last quiet stretch of the specific force before the peak.

    Parameters
    ----------
    t, s, f_g : ndarray  GNSS time [s], 3-D speed [m/s] and specific force [g].
    t_exit : float  Exit [s].
    i_pk : int  Index of the opening's peak.
    cfg : DetectionSettings  Thresholds.
    notes : list of str  Appended to when no quiet free fall is found.

    Returns
    -------
    t_dep : float  Deployment time [s], interpolated to the threshold crossing.
    ratio : float  The jumper's own drag |f| / |V|^2 [g s^2/m^2].
    """
    half_width = cfg.half_width
    t_lo = max(t_exit + EXIT_SETTLE, t[i_pk] - 12.0)
    # the jumper's own drag, |f| = c |V|^2: c is the lowest (moving-median) ratio between exit
    # and the peak (at most 6 s before it: a speed skydiver's run is faster), i.e. before the
    # canopy adds its drag
    f_q = moving_median(t, f_g, half_width)
    base = (t >= max(t_lo, t[i_pk] - 6.0)) & (t <= t[i_pk] - 0.5)
    ratio = float(np.min(f_q[base] / s[base] ** 2)) if np.count_nonzero(base) >= 3 else math.nan
    if not (math.isfinite(ratio) and ratio > 0):
        ratio = 1.0 / JUMPER_TERMINAL_SPEED**2
    f_base = ratio * s**2
    f_thr = np.maximum(f_base * (1.0 + cfg.deploy_rel), f_base + cfg.deploy_g)
    quiet = f_q < f_thr
    i_d = None
    for i in range(i_pk, -1, -1):
        if t[i] < t_lo:
            break
        run = (t >= t[i] - cfg.quiet) & (t <= t[i])
        if quiet[i] and np.all(quiet[run]):
            i_d = i
            break
    if i_d is None:
        i_d = int(np.searchsorted(t, t_lo))
        notes.append(
            "no quiet free fall found before the opening: the deployment is placed "
            f"{t[i_d] - t_exit:.1f} s after exit"
        )
    j = min(i_d + 1, t.size - 1)
    d0, d1 = f_q[i_d] - f_thr[i_d], f_q[j] - f_thr[j]
    frac = d0 / (d0 - d1) if d1 != d0 and d0 < 0 < d1 else 0.0
    return float(t[i_d] + frac * (t[j] - t[i_d])), ratio


#: A fall is steady enough for the GNSS onset (good to ~0.1 s) after this long, when the
#: speed's RMS slope over the 2 s before it is under ``steady_g`` [s] ...
STEADY_AFTER = 8.0
#: ... and after this long in any case (about the time to approach terminal speed) [s].
STEADY_ANYWAY = 12.0


def _steady_fall(
    t: np.ndarray,
    v: np.ndarray,
    vd: np.ndarray,
    t_dep: float,
    t_exit: float,
    *,
    cfg: DetectionSettings,
) -> tuple[bool, bool, float, np.ndarray]:
    """Whether the fall before the deployment ``t_dep`` [s] was steady: fallen STEADY_AFTER
    s with an RMS slope of the speed ``v`` and of velD ``vd`` [m/s] over the 2 s before under
    ``steady_g``, or STEADY_ANYWAY s.

    Returns
    -------
    steady : bool
    slope_ok : bool  The RMS slopes were under ``steady_g``.
    ff_a : float  Rms deceleration of the fitted speed ``v`` before deployment [g].
    a_fit : ndarray  Deceleration of ``v`` [g] at ``t``.
    """
    half_width = cfg.half_width
    pre = (t >= t_dep - 2.0) & (t < t_dep - 0.1)
    a_fit = -smoothed_derivative(t, v, half_width) / G0
    ff_a = float(np.sqrt(np.mean(a_fit[pre] ** 2))) if np.count_nonzero(pre) >= 3 else math.inf
    vd_a = -smoothed_derivative(t, vd, half_width) / G0
    vd_rms = float(np.sqrt(np.mean(vd_a[pre] ** 2))) if np.count_nonzero(pre) >= 3 else math.inf
    slope_ok = ff_a < cfg.steady_g and vd_rms < cfg.steady_g
    fell = t_dep - t_exit
    steady = fell >= STEADY_ANYWAY or (slope_ok and fell >= STEADY_AFTER)
    return steady, slope_ok, ff_a, a_fit


def _jump_kind(
    free_fall_s: float, ff_a: float, slope_ok: bool, *, cfg: DetectionSettings, notes: list[str]
) -> str:
    """``"hop_and_pop"`` when the deployment came less than ``min_free_fall`` [s] after exit
    (before the vertical speed could reach 80 % of terminal), else ``"free_fall"``; a note
    says when v_ff is not a terminal speed (a hop-and-pop, or a free fall that was not
    steady: a flare, a track, a short delay). ``ff_a``: the RMS slope of the speed before
    deployment [g]; ``slope_ok``: it and velD's were under ``steady_g``."""
    if free_fall_s < cfg.min_free_fall:
        notes.append(
            f"hop-and-pop (deployment {free_fall_s:.1f} s after exit, under "
            f"{cfg.min_free_fall:.1f} s): v_ff is the speed at deployment, not a terminal speed"
        )
        return "hop_and_pop"
    if not slope_ok:
        notes.append(
            f"no steady free fall before deployment (RMS slope {ff_a:.2f} g; a flare or a "
            f"track?): v_ff is the speed at deployment"
        )
    return "free_fall"


def _imu_deployment(
    imu: ImuRecord,
    steady: bool,
    t: np.ndarray,
    s: np.ndarray,
    *,
    ratio: float,
    t_dep: float,
    t_exit: float,
    cfg: DetectionSettings,
) -> float:
    """The deployment time [s] refined by the IMU's step (:func:`chute.flysight.imu.imu_onset`):
    near the GNSS onset after a steady fall, up to IMU_LOOKBACK s before it (not before
    IMU_AFTER_EXIT after exit) otherwise."""
    if steady:
        # free fall: the GNSS onset is good to ~0.1 s; the IMU step refines it nearby only
        lo, hi, earliest = t_dep - 0.3, t_dep + 0.4, None
    else:
        # no steady fall: the GNSS sees a weak early pressurization late; the IMU sees its step
        lo, hi, earliest = max(t_exit + IMU_AFTER_EXIT, t_dep - IMU_LOOKBACK), t_dep + 0.8, 0.7
    return imu_onset(imu, t, s, ratio, t_dep, lo, cfg=cfg, t_to=hi, earliest=earliest)


def _end_of_opening(
    t: np.ndarray,
    v: np.ndarray,
    i_pk: int,
    t_dep: float,
    v_dep: float,
    *,
    imu: ImuRecord | None,
    half_width: float,
) -> float:
    """End of the opening [s]: the fitted speed ``v`` [m/s] settles within max(1 m/s, 10 % of
    its drop) of its floor in the 10 s after the peak; no earlier than the IMU's decay and
    0.5 s after the peak.

    Raises
    ------
    ModelError  The log ends at the peak.
    """
    s_sm = moving_median(t, v, half_width)
    after = (t > t[i_pk]) & (t <= t[i_pk] + 10.0)
    if not np.any(after):
        raise ModelError("no opening found: the log ends at the opening's peak")
    floor = float(np.min(s_sm[after]))
    tol = max(1.0, 0.1 * (v_dep - floor))
    settle = np.flatnonzero(after & (s_sm <= floor + tol))
    t_end = float(t[settle[0]])
    if imu is not None:
        t_end = max(t_end, imu_decay(imu, t_dep, t[i_pk] + 10.0, half_width))
    return max(t_end, float(t[i_pk]) + 0.5)


def _speed_at(t: np.ndarray, v: np.ndarray, t_dep: float) -> float:
    """Speed at deployment: a line through the 0.6 s before it, at t_dep [m/s]."""
    line = local_line(t, v, t_dep - 0.6, t_dep)
    return line[1] if line is not None else float(np.interp(t_dep, t, v))
