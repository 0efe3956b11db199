"""Record types of the FlySight readers: GnssTrack, ImuRecord and SkippedRow.

Times are UTC POSIX seconds, velocities NED [m/s], specific force in g; see
:mod:`chute.io.flysight` for how the files are read. The arrays are left out of the repr
(:func:`chute.core.records.frozen_record`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chute.core.records import frozen_record


@dataclass(frozen=True)
class SkippedRow:
    """One data row that was not used.

    Attributes
    ----------
    line : int  Line number in the file (1-based).
    reason : str  Why the row was skipped.
    text : str  The row (truncated to 120 characters).
    """

    line: int
    reason: str
    text: str


@frozen_record
class GnssTrack:
    """A FlySight GNSS track. Velocities are NED: ``vel_d`` positive downward.

    Attributes
    ----------
    path : str  File read.
    format : str  ``"FlySight 1"`` or ``"FlySight 2"``.
    firmware : str  Firmware version from the header (empty for FlySight 1).
    t : ndarray  UTC time of each solution, POSIX seconds [s].
    lat, lon : ndarray  Latitude and longitude [deg] (NaN if absent).
    h_msl : ndarray  Height above mean sea level [m].
    vel_n, vel_e, vel_d : ndarray  North, east and down velocity [m/s].
    h_acc, v_acc : ndarray  Horizontal and vertical position accuracy [m] (NaN if absent).
    s_acc : ndarray  Speed accuracy [m/s] (NaN if absent).
    num_sv : ndarray  Satellites used [-] (NaN if absent).
    n_rows : int  Data rows in the file (used + skipped).
    skipped : tuple of SkippedRow  Rows not used, with the reason.
    """

    path: str
    format: str
    firmware: str
    t: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    h_msl: np.ndarray
    vel_n: np.ndarray
    vel_e: np.ndarray
    vel_d: np.ndarray
    h_acc: np.ndarray
    v_acc: np.ndarray
    s_acc: np.ndarray
    num_sv: np.ndarray
    n_rows: int
    skipped: tuple[SkippedRow, ...] = ()

    @property
    def speed(self) -> np.ndarray:
        """Ground-relative 3-D speed sqrt(velN^2 + velE^2 + velD^2) [m/s]."""
        return np.sqrt(self.vel_n**2 + self.vel_e**2 + self.vel_d**2)

    @property
    def horizontal_speed(self) -> np.ndarray:
        """Horizontal ground speed sqrt(velN^2 + velE^2) [m/s]."""
        return np.hypot(self.vel_n, self.vel_e)


@frozen_record
class ImuRecord:
    """FlySight 2 IMU samples on the GNSS (UTC) clock.

    Attributes
    ----------
    path : str  File read.
    t : ndarray  UTC time of each sample, POSIX seconds [s] (from the ``$TIME`` clock fit).
    t_sensor : ndarray  The sensor-clock time written in the file [s].
    ax, ay, az : ndarray  Specific force along the sensor axes [g] (1 g = G0).
    clock_offset : float  UTC minus sensor time at sensor time 0 [s] (the fitted line's intercept).
    clock_drift_ppm : float  Sensor-clock rate error, (d utc / d t_sensor - 1) x 1e6 [ppm].
    clock_residual_max : float  Largest residual of the ``$TIME`` rows about the fitted line [s].
    n_time_rows : int  ``$TIME`` rows used in the clock fit.
    leap_seconds : float  Leap seconds subtracted from GPS time [s].
    n_rows : int  ``$IMU`` rows in the file (used + skipped).
    skipped : tuple of SkippedRow  ``$IMU`` and ``$TIME`` rows not used, with the reason.
    """

    path: str
    t: np.ndarray
    t_sensor: np.ndarray
    ax: np.ndarray
    ay: np.ndarray
    az: np.ndarray
    clock_offset: float
    clock_drift_ppm: float
    clock_residual_max: float
    n_time_rows: int
    leap_seconds: float
    n_rows: int
    skipped: tuple[SkippedRow, ...] = ()

    @property
    def specific_force_g(self) -> np.ndarray:
        """Magnitude of the specific force sqrt(ax^2 + ay^2 + az^2) [g] (orientation-free)."""
        return np.sqrt(self.ax**2 + self.ay**2 + self.az**2)
