"""FlySight openings: find the deployment and the end of the opening, fit the IPM's speed history.

Which speed is fitted, and why
------------------------------
The IPM is one-dimensional: ``m dv/dt = W - 1/2 rho Sigma v^2`` along a vertical path. A real
jump is three-dimensional; while the canopy only drags (no lift), ``m dV/dt = W z - D V/|V|``,
whose component along the path is ``m d|V|/dt = W cos(gamma) - D`` and whose vertical component is
``m dv_D/dt = W - D cos(gamma)`` (gamma: angle of the path from the vertical). During the opening
the drag is several times the weight, so the along-path equation departs from Eq. 1 by
``W (1 - cos gamma)`` only, while the vertical one departs by ``D (1 - cos gamma)``, several times
more. Lift, once the canopy starts to fly, is perpendicular to the path: it does not change
``|V|`` but rotates the velocity toward the horizontal, so velD keeps falling for reasons outside
the model. chute therefore fits the **3-D speed** ``|V| = sqrt(velN^2 + velE^2 + velD^2)``
(``speed="total"``; ``"vertical"`` fits velD instead) over a window that ends at the **onset of
glide**, the last sample before the horizontal speed grows by more than ``glide_rise`` (3 m/s)
above its running minimum since deployment: past it the canopy flies, and its in-flight drag
coefficient, not the IPM's, sets the speed. ``speed="air"`` subtracts the mean horizontal
velocity of the free-fall second as wind (right for a stable fall drifting with the wind, wrong
for a tracking jumper); GNSS speeds are ground-relative, and wind is unknown otherwise.

Detection
---------
The deceleration along the path ``a = -d|V|/dt`` is the slope of a local straight-line fit over
``+/- half_width`` (0.25 s) about each sample (robust to the irregular steps of some FlySight 1
logs). The opening's peak is the largest ``a`` among samples whose vertical speed was above
``v_free_fall_min`` (30 m/s) 1 s earlier; the deployment (start of deceleration) is where ``a``
last rose through ``threshold_g`` (0.5 g) before that peak, interpolated between samples; free
fall is the second before it, over which ``v_ff`` is the mean fitted speed (``|a| < 0.3 g`` there
is checked and reported). The fit then refines the start of early pressurization ``t_ls``.

Fit
---
Parameters ``t_ls`` (start of early pressurization), ``t_ep`` and ``K`` (log-scaled), with v0 from
Eq. 8; the model speed is ``v_ff`` before ``t_ls``, Eq. 8's closed form over ``t_ep``, the IPM to
Sigma_f, then constant Sigma_f. Least squares (scipy ``least_squares``, trust region) on the
samples from 1 s before the deployment to the onset of glide; 1-sigma uncertainties from the
Jacobian, ``cov = s^2 (J^T J)^-1`` with ``s^2`` the residual variance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chute.core.constants import G0
from chute.errors import InputError, ModelError
from chute.io.flysight import GnssTrack, ImuRecord

SPEEDS = ("total", "vertical", "air")


@dataclass(frozen=True)
class Opening:
    """A detected opening. Times are UTC POSIX seconds [s].

    Attributes
    ----------
    speed_kind : str  Which speed was used (``"total"``, ``"vertical"`` or ``"air"``).
    t_deploy : float  Start of the deceleration (a rises through threshold_g) [s].
    t_peak : float  Time of the largest GNSS deceleration [s].
    t_end : float  End of the opening: onset of glide [s].
    v_ff : float  Mean speed over the second before t_deploy [m/s].
    free_fall_a_rms_g : float  RMS deceleration over that second [g] (steady fall: < 0.3 g).
    altitude_m : float  hMSL at t_deploy [m].
    a_max_g : float  Largest GNSS deceleration in [t_deploy, t_end] [g].
    half_width : float  Half-width of the differentiating window [s].
    wind_n, wind_e : float  Horizontal velocity removed as wind (``"air"`` only, else 0) [m/s].
    notes : tuple of str  What the detection had to assume.
    """

    speed_kind: str
    t_deploy: float
    t_peak: float
    t_end: float
    v_ff: float
    free_fall_a_rms_g: float
    altitude_m: float
    a_max_g: float
    half_width: float
    wind_n: float = 0.0
    wind_e: float = 0.0
    notes: tuple[str, ...] = ()

    @property
    def duration(self) -> float:
        """Opening duration, deployment to onset of glide [s]."""
        return self.t_end - self.t_deploy


def smoothed_derivative(t: np.ndarray, y: np.ndarray, half_width: float) -> np.ndarray:
    """Slope of a least-squares line through the samples within +/- half_width of each one.

    Parameters
    ----------
    t : ndarray  Increasing sample times [s].
    y : ndarray  Values [any unit].
    half_width : float  Half-width of the window [s]; at least the two neighbours are used.

    Returns
    -------
    ndarray  dy/dt [unit/s].
    """
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    out = np.empty_like(y)
    lo = np.searchsorted(t, t - half_width - 1e-9, side="left")
    hi = np.searchsorted(t, t + half_width + 1e-9, side="right")
    n = t.size
    for i in range(n):
        a, b = min(lo[i], max(i - 1, 0)), max(hi[i], min(i + 2, n))
        tt, yy = t[a:b] - t[i], y[a:b]
        tm = tt.mean()
        den = np.sum((tt - tm) ** 2)
        out[i] = np.sum((tt - tm) * (yy - yy.mean())) / den if den > 0 else np.nan
    return out


def track_speed(track: GnssTrack, kind: str = "total", wind: tuple[float, float] = (0.0, 0.0)):
    """The speed to fit [m/s]: 3-D ground speed, velD, or 3-D speed with ``wind`` removed."""
    if kind == "vertical":
        return np.asarray(track.vel_d, float)
    if kind == "total":
        return track.speed
    if kind == "air":
        return np.sqrt((track.vel_n - wind[0]) ** 2 + (track.vel_e - wind[1]) ** 2 + track.vel_d**2)
    raise InputError("speed", f"unknown speed {kind!r}; choose one of {', '.join(SPEEDS)}")


def detect_opening(
    track: GnssTrack,
    speed: str = "total",
    *,
    threshold_g: float = 0.5,
    free_fall_g: float = 0.3,
    glide_rise: float = 3.0,
    half_width: float = 0.25,
    v_free_fall_min: float = 35.0,
    v_canopy_max: float = 25.0,
) -> Opening:
    """Find the deployment, the deceleration peak and the onset of glide of the main opening.

    Parameters
    ----------
    track : GnssTrack  The FlySight track.
    speed : str  ``"total"`` (default), ``"vertical"`` or ``"air"`` (see the module docstring).
    threshold_g : float  Deceleration marking the start of the opening [g].
    free_fall_g : float  Largest |a| of a steady free fall [g] (checked, reported).
    glide_rise : float  Rise of the horizontal speed above its running minimum that marks the
        onset of glide [m/s].
    half_width : float  Half-width of the differentiating window [s].
    v_free_fall_min : float  Vertical speed a free fall exceeds [m/s].
    v_canopy_max : float  Vertical speed under canopy stays below [m/s].

    Raises
    ------
    ModelError  When no opening (a deceleration above threshold_g from free fall) is found.
    """
    t, vd = track.t, track.vel_d
    track_speed(track, speed)  # validates the name
    a = -smoothed_derivative(t, track.speed, half_width) / G0
    # First down-crossing of v_canopy_max by velD coming from a fall faster than v_free_fall_min
    # in the 6 s before: the opening (a speed-skydiving "flare" after the run stays far above).
    i_cross = None
    for i in np.nonzero((vd[:-1] >= v_canopy_max) & (vd[1:] < v_canopy_max))[0] + 1:
        before = (t >= t[i] - 6.0) & (t <= t[i])
        if np.max(vd[before]) > v_free_fall_min:
            i_cross = int(i)
            break
    if i_cross is None:
        raise ModelError(
            f"no opening found: velD never falls below {v_canopy_max:g} m/s within 6 s of a fall "
            f"faster than {v_free_fall_min:g} m/s"
        )
    win = (t >= t[i_cross] - 6.0) & (t <= t[i_cross] + 1.0) & np.isfinite(a)
    i_pk = int(np.argmax(np.where(win, a, -np.inf)))
    below = np.nonzero((a[: i_pk + 1] < threshold_g) & (t[: i_pk + 1] >= t[i_cross] - 6.0))[0]
    if below.size == 0:
        raise ModelError(
            f"no opening found: the deceleration stays above {threshold_g:g} g for 6 s before "
            "the canopy flies"
        )
    i0 = int(below[-1])
    frac = (threshold_g - a[i0]) / (a[i0 + 1] - a[i0])
    t_dep = float(t[i0] + frac * (t[i0 + 1] - t[i0]))
    notes = []
    ff = (t >= t_dep - 1.0) & (t < t_dep)
    if np.count_nonzero(ff) < 2:
        raise ModelError("no opening found: fewer than 2 samples in the second before deployment")
    wind = (0.0, 0.0)
    if speed == "air":
        wind = (float(np.mean(track.vel_n[ff])), float(np.mean(track.vel_e[ff])))
        notes.append(
            f"wind taken as the free-fall horizontal velocity N {wind[0]:.2f}, E {wind[1]:.2f} m/s"
        )
    v = track_speed(track, speed, wind)
    a_fit = -smoothed_derivative(t, v, half_width) / G0
    ff_a = float(np.sqrt(np.mean(a_fit[ff] ** 2)))
    if ff_a > free_fall_g:
        notes.append(
            f"no steady free fall before deployment: RMS deceleration {ff_a:.2f} g "
            f"(> {free_fall_g:g} g) in the second before it"
        )
    h = track.horizontal_speed
    run_min = np.minimum.accumulate(np.where(t >= t_dep, h, np.inf))
    rise = np.nonzero((t > t[i_pk]) & (h > run_min + glide_rise))[0]
    if rise.size and rise[0] > 0:
        i_end = int(rise[0]) - 1
    else:
        win = np.nonzero((t > t[i_pk]) & (t <= t[i_pk] + 6.0))[0]
        i_end = int(win[np.argmin(v[win])]) if win.size else i_pk
        notes.append("no onset of glide seen: the opening ends at the speed minimum")
    t_end = float(t[i_end])
    inwin = (t >= t_dep) & (t <= t_end)
    return Opening(
        speed_kind=speed,
        t_deploy=t_dep,
        t_peak=float(t[i_pk]),
        t_end=t_end,
        v_ff=float(np.mean(v[ff])),
        free_fall_a_rms_g=ff_a,
        altitude_m=float(np.interp(t_dep, t, track.h_msl)),
        a_max_g=float(np.max(a_fit[inwin])) if np.any(inwin) else float(a_fit[i_pk]),
        half_width=half_width,
        wind_n=wind[0],
        wind_e=wind[1],
        notes=tuple(notes),
    )


def imu_deceleration_g(imu: ImuRecord) -> np.ndarray:
    """Deceleration from the IMU, ``|f| - 1`` [g].

    The IMU measures the specific force f = (non-gravitational force) / m. In the IPM's vertical
    descent the only such force is the drag D, so ``|f| = D/m`` and the deceleration
    ``a = (D - W)/m = |f| - g``: in g, ``|f|/g - 1`` (0 in steady free fall and steady flight).
    The magnitude does not depend on how the sensor is oriented; lift (after the opening) adds
    to it, and so do the jumper's own rotations (centripetal terms at the sensor).
    """
    return imu.specific_force_g - 1.0


def moving_mean(t: np.ndarray, y: np.ndarray, half_width: float) -> np.ndarray:
    """Centred mean of ``y`` over +/- half_width about each sample [unit of y]."""
    lo = np.searchsorted(t, t - half_width, side="left")
    hi = np.searchsorted(t, t + half_width, side="right")
    c = np.concatenate([[0.0], np.cumsum(y)])
    return (c[hi] - c[lo]) / (hi - lo)


def imu_gnss_lag(
    track: GnssTrack,
    imu: ImuRecord,
    opening: Opening,
    half_width: float = 0.25,
    max_lag: float = 2.0,
) -> float:
    """Lag of the IMU deceleration behind the GNSS one over the opening [s] (cross-correlation).

    A check of the clock alignment: close to 0 when the ``$TIME`` rows put the IMU on UTC.
    """
    t = track.t
    sel = (t >= opening.t_deploy - 3.0) & (t <= opening.t_end + 3.0)
    a_gnss = -smoothed_derivative(t, track.speed, half_width)[sel] / G0
    a_imu = moving_mean(imu.t, imu_deceleration_g(imu), half_width)
    lags = np.arange(-max_lag, max_lag + 1e-9, 0.01)
    cc = [np.corrcoef(a_gnss, np.interp(t[sel] + lag, imu.t, a_imu))[0, 1] for lag in lags]
    return float(lags[int(np.nanargmax(cc))])
