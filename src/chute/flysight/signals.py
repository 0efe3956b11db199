"""Signals of a FlySight log: the speed to fit, derivatives, moving averages, the specific force
from the GNSS velocity and from the IMU, and the GNSS accuracy filter. Plain functions on arrays;
used by detection (:mod:`chute.flysight.detect`), the fit and the plots.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from chute.core.constants import G0
from chute.errors import InputError, ModelError
from chute.io.flysight_records import GnssTrack, ImuRecord

SPEEDS = ("total", "vertical", "air")
#: GNSS rows with a worse speed accuracy, or fewer satellites, are not used [m/s], [-].
S_ACC_MAX = 2.0
NUM_SV_MIN = 6


def imu_period(t: np.ndarray) -> float:
    """The IMU's sample period [s]: the median step of its times ``t`` [s] (0.077 s, the
    FlySight 2's, with fewer than two samples)."""
    return float(np.median(np.diff(t))) if t.size > 1 else 0.077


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
    t = np.ascontiguousarray(t, dtype=float)
    y = np.ascontiguousarray(y, dtype=float)
    lo = np.searchsorted(t, t - half_width - 1e-9, side="left")
    hi = np.searchsorted(t, t + half_width + 1e-9, side="right")
    return kernels().smoothed_derivative(t, y, lo, hi)


def kernels():
    """The compiled kernels (:mod:`chute.flysight.kernels`), with numba's disk cache set up."""
    from chute.core.batch import ensure_cache_dir

    ensure_cache_dir()
    from chute.flysight import kernels as k

    return k


def track_speed(track: GnssTrack, kind: str = "total", wind: tuple[float, float] = (0.0, 0.0)):
    """The speed to fit [m/s]: 3-D ground speed, velD, or 3-D speed with ``wind`` removed."""
    if kind == "vertical":
        return np.asarray(track.vel_d, float)
    if kind == "total":
        return track.speed
    if kind == "air":
        return np.sqrt((track.vel_n - wind[0]) ** 2 + (track.vel_e - wind[1]) ** 2 + track.vel_d**2)
    raise InputError("speed", f"unknown speed {kind!r}; choose one of {', '.join(SPEEDS)}")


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


def quality_filter(
    track: GnssTrack, s_acc_max: float = S_ACC_MAX, num_sv_min: int = NUM_SV_MIN
) -> tuple[GnssTrack, int]:
    """The track without the rows its own accuracy fields reject; returns (track, n dropped).

    A row is dropped when ``sAcc > s_acc_max`` [m/s] or ``numSV < num_sv_min`` (NaN passes).
    """
    bad = (track.s_acc > s_acc_max) | (track.num_sv < num_sv_min)
    n_bad = int(np.count_nonzero(bad))
    if n_bad == 0:
        return track, 0
    keep = ~bad
    if np.count_nonzero(keep) < 10:
        raise ModelError(
            f"no opening found: only {np.count_nonzero(keep)} GNSS rows pass the accuracy filter "
            f"(sAcc <= {s_acc_max:g} m/s, numSV >= {num_sv_min})"
        )
    arrays = {
        name: getattr(track, name)[keep]
        for name in (
            "t",
            "lat",
            "lon",
            "h_msl",
            "vel_n",
            "vel_e",
            "vel_d",
            "h_acc",
            "v_acc",
            "s_acc",
            "num_sv",
        )
    }
    return replace(track, **arrays), n_bad


def gnss_specific_force_g(track: GnssTrack, half_width: float) -> np.ndarray:
    """Specific force from the GNSS velocity, ``|dV/dt - g z|`` [g] (1 in steady fall/flight)."""
    t = track.t
    dn = smoothed_derivative(t, track.vel_n, half_width)
    de = smoothed_derivative(t, track.vel_e, half_width)
    dd = smoothed_derivative(t, track.vel_d, half_width) - G0
    return np.sqrt(dn**2 + de**2 + dd**2) / G0


def local_line(t: np.ndarray, y: np.ndarray, t0: float, t1: float):
    """Least-squares line through the samples in [t0, t1]: (slope, value at t1, rms) or None."""
    s = (t >= t0) & (t <= t1)
    if np.count_nonzero(s) < 3:
        return None
    tt, yy = t[s] - t1, y[s]
    b, c = np.polyfit(tt, yy, 1)
    return float(b), float(c), float(np.sqrt(np.mean((yy - (c + b * tt)) ** 2)))


def moving_median(t: np.ndarray, y: np.ndarray, half_width: float) -> np.ndarray:
    """Median of ``y`` over +/- half_width about each sample (at least the sample itself)."""
    t = np.asarray(t, dtype=float)
    lo = np.searchsorted(t, t - half_width, side="left")
    hi = np.searchsorted(t, t + half_width, side="right")
    return kernels().moving_median(np.ascontiguousarray(y, dtype=float), lo, hi)
