"""Readers for FlySight logs: FlySight 1 and FlySight 2 ``TRACK.CSV``, FlySight 2 ``SENSOR.CSV``.

All times are returned on one clock, **UTC as POSIX seconds** (float, ~0.2 us resolution), so that
GNSS and IMU samples can be compared directly.

Formats
-------
- FlySight 1: a line of column names (``time,lat,lon,hMSL,velN,velE,velD,hAcc,vAcc,sAcc,...``),
  a line of units (``,(deg),(deg),(m),(m/s),...``), then one row per GNSS solution with an
  ISO 8601 UTC time (``2019-05-25T17:46:49.60Z``).
- FlySight 2 TRACK: ``$FLYS``, ``$VAR``, ``$COL,GNSS,...``, ``$UNIT,GNSS,...`` header lines,
  ``$DATA``, then ``$GNSS,time,lat,lon,hMSL,velN,velE,velD,hAcc,vAcc,sAcc,numSV`` rows.
- FlySight 2 SENSOR: the same header for several sensors; ``$IMU,time,wx,wy,wz,ax,ay,az,temp``
  rows on the sensor clock [s since power-on] and ``$TIME,time,tow,week`` rows (about 1 Hz) that
  tie the sensor clock to GPS time of week. The IMU is put on UTC by a least-squares line through
  all ``$TIME`` rows, ``utc = GPS epoch + week * 604800 + tow - leap_seconds``, fitted against
  the sensor time: this absorbs both the offset and the sensor-clock drift (the residuals and the
  drift are reported). ``leap_seconds`` defaults to 0: on the shared FlySight 2 sample the IMU
  acceleration lines up with the one from the GNSS velocity without any leap-second correction
  (the opening's deceleration peaks agree to within a sample; see ``docs/flysight.md``).

Why a direct parser and not ``pyflysight``
------------------------------------------
pyflysight 0.10 (MIT) parses the clean samples, and the tests use it as an independent check of
the values read here. It falls short of what chute needs on three counts, so this module parses
the files itself (plain Python line splitting and numpy; ~0.1 s for a 16 000-row track):

1. A single malformed timestamp (``...:41.-002Z``, written by some FlySight 2 firmware) or a
   single unreadable number makes pyflysight raise for the whole file (``datetime.fromisoformat``
   on FS2, polars' strict datetime cast on FS1); chute must skip such rows and say so.
2. It ties the sensor clock to GNSS time with the first ``$TIME`` row only (no drift), and only
   through ``parse_v2_log_directory``, which needs both files in one folder under fixed names.
3. Its errors are generic exceptions, not one-line :class:`~chute.errors.InputError` naming the
   file and what is accepted; it also brings polars data frames where chute uses numpy.

Rows skipped (each reported in ``skipped`` with its line number and reason): malformed timestamps,
wrong field counts, unreadable or non-finite numbers in a required column, and times that do not
increase (duplicates or clock jumps backward).

This module holds the two readers and the sensor-clock fit; the record types are in
:mod:`chute.io.flysight_records` and the line-level parsing in :mod:`chute.io.flysight_parse`
(both re-exported here).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from chute.errors import InputError
from chute.io.flysight_parse import (
    IMU_REQUIRED,
    TIME_REQUIRED,
    TRACK_OPTIONAL,
    TRACK_REQUIRED,
    _check_columns,
    _detect_format,
    _fs2_header,
    _number,
    parse_data,
    parse_utc,
    read_lines,
)
from chute.io.flysight_records import GnssTrack, ImuRecord, SkippedRow

#: GPS epoch 1980-01-06T00:00:00Z as POSIX seconds.
GPS_EPOCH_POSIX = 315964800.0
SECONDS_PER_WEEK = 604800.0


def read_track(path: str | Path, field_name: str = "track") -> GnssTrack:
    """Read a FlySight 1 or FlySight 2 GNSS track (the format is detected from the header).

    Parameters
    ----------
    path : path-like  ``TRACK.CSV`` (FlySight 2) or a FlySight 1 ``.CSV`` log.
    field_name : str  Name of the input in error messages.

    Raises
    ------
    InputError  Unreadable file, unknown format, missing columns, no usable data rows.
    """
    p = str(path)
    lines = read_lines(path, field_name)
    fmt = _detect_format(lines)
    if fmt is None:
        raise InputError(
            field_name,
            f"{p!r} is not a FlySight track: expected a FlySight 2 file starting with '$FLYS' or a "
            "FlySight 1 file whose first line names the columns (time,lat,lon,hMSL,velN,velE,velD,...)",
        )
    if fmt == "FlySight 2":
        cols, firmware, start = _fs2_header(lines, field_name, p)
        if "GNSS" not in cols:
            raise InputError(
                field_name, f"{p!r} has no $COL,GNSS header: not a FlySight 2 TRACK.CSV"
            )
        columns = cols["GNSS"]
        _check_columns(columns, TRACK_REQUIRED, f"{p!r} ($COL,GNSS)", field_name)
        tag = "GNSS"
    else:
        firmware = ""
        columns = [c.strip() for c in lines[0].strip().lstrip("\ufeff").split(",")]
        _check_columns(columns, TRACK_REQUIRED, f"{p!r} (FlySight 1 header)", field_name)
        start = 2 if len(lines) > 1 and lines[1].strip().startswith(",") else 1
        tag = None
    data, n, skipped = parse_data(
        lines, start, tag, columns, TRACK_REQUIRED, TRACK_OPTIONAL, parse_utc, strict=True
    )
    if n == 0:
        raise InputError(field_name, f"{p!r} has a {fmt} header but no data rows")
    if data["time"].size < 2:
        why = (
            f" (first skipped row, line {skipped[0].line}: {skipped[0].reason})" if skipped else ""
        )
        raise InputError(field_name, f"{p!r} has fewer than 2 usable data rows{why}")
    nan = np.full(data["time"].size, np.nan)
    return GnssTrack(
        path=p,
        format=fmt,
        firmware=firmware,
        t=data["time"],
        lat=data.get("lat", nan),
        lon=data.get("lon", nan),
        h_msl=data["hMSL"],
        vel_n=data["velN"],
        vel_e=data["velE"],
        vel_d=data["velD"],
        h_acc=data.get("hAcc", nan),
        v_acc=data.get("vAcc", nan),
        s_acc=data.get("sAcc", nan),
        num_sv=data.get("numSV", nan),
        n_rows=n,
        skipped=tuple(skipped),
    )


def read_sensor(
    path: str | Path, leap_seconds: float = 0.0, field_name: str = "sensor"
) -> ImuRecord:
    """Read the IMU of a FlySight 2 ``SENSOR.CSV`` and put it on the UTC clock of the track.

    Parameters
    ----------
    path : path-like  ``SENSOR.CSV``.
    leap_seconds : float  Seconds subtracted from GPS time to get UTC [s] (default 0; see the
        module docstring).
    field_name : str  Name of the input in error messages.

    Raises
    ------
    InputError  Unreadable file, not a FlySight 2 SENSOR file, missing $IMU or $TIME columns,
        fewer than 2 usable $TIME rows (the IMU cannot be put on the GNSS clock), no IMU rows.
    """
    p = str(path)
    lines = read_lines(path, field_name)
    if _detect_format(lines) != "FlySight 2":
        raise InputError(field_name, f"{p!r} is not a FlySight 2 SENSOR.CSV (no '$FLYS' header)")
    cols, _, start = _fs2_header(lines, field_name, p)
    for sensor, required in (("IMU", IMU_REQUIRED), ("TIME", TIME_REQUIRED)):
        if sensor not in cols:
            raise InputError(field_name, f"{p!r} has no $COL,{sensor} header: not a SENSOR.CSV")
        _check_columns(cols[sensor], required, f"{p!r} ($COL,{sensor})", field_name)
    imu, n_imu, skipped_imu = parse_data(
        lines, start, "IMU", cols["IMU"], IMU_REQUIRED, (), _number
    )
    tim, _, skipped_time = parse_data(
        lines, start, "TIME", cols["TIME"], TIME_REQUIRED, (), _number
    )
    if imu["time"].size == 0:
        raise InputError(field_name, f"{p!r} has no usable $IMU rows")
    if tim["time"].size < 2:
        raise InputError(
            field_name,
            f"{p!r} has fewer than 2 usable $TIME rows: the IMU cannot be put on the GNSS clock",
        )
    utc = GPS_EPOCH_POSIX + tim["week"] * SECONDS_PER_WEEK + tim["tow"] - leap_seconds
    ts0, u0, rate, keep = _robust_clock_fit(tim["time"], utc)
    resid = utc - (u0 + rate * (tim["time"] - ts0))
    for i in np.flatnonzero(~keep):
        skipped_time.append(
            SkippedRow(
                0,
                f"$TIME row at sensor time {tim['time'][i]:.3f} s is {resid[i]:+.3f} s "
                "off the clock line (outlier, not used)",
                "",
            )
        )
    resid = resid[keep]
    return ImuRecord(
        path=p,
        t=u0 + rate * (imu["time"] - ts0),
        t_sensor=imu["time"],
        ax=imu["ax"],
        ay=imu["ay"],
        az=imu["az"],
        clock_offset=float(u0 - rate * ts0),
        clock_drift_ppm=(rate - 1.0) * 1e6,
        clock_residual_max=float(np.max(np.abs(resid))),
        n_time_rows=int(np.count_nonzero(keep)),
        leap_seconds=float(leap_seconds),
        n_rows=n_imu,
        skipped=tuple(skipped_imu + skipped_time),
    )


def _robust_clock_fit(t_sensor: np.ndarray, utc: np.ndarray, floor: float = 0.01):
    """Line ``utc = u0 + rate (t_sensor - ts0)`` through the ``$TIME`` rows, outliers rejected.

    Iterated least squares: rows whose residual exceeds ``max(floor, 6 x 1.4826 x MAD)`` are
    dropped and the line refitted until no row changes (a FlySight's first ``$TIME`` row can be
    ~1 s off the others; the rest scatter by about a millisecond). Returns (ts0, u0, rate, kept).
    """
    keep = np.ones(t_sensor.size, bool)
    for _ in range(10):
        ts0, u0 = t_sensor[keep].mean(), utc[keep].mean()
        if np.count_nonzero(keep) >= 2 and np.ptp(t_sensor[keep]) > 0:
            rate = float(np.polyfit(t_sensor[keep] - ts0, utc[keep] - u0, 1)[0])
        else:
            rate = 1.0
        r = utc - (u0 + rate * (t_sensor - ts0))
        med = float(np.median(r[keep]))
        mad = float(np.median(np.abs(r[keep] - med)))
        new = np.abs(r - med) <= max(floor, 6.0 * 1.4826 * mad)
        if np.count_nonzero(new) < 2 or np.array_equal(new, keep):
            break
        keep = new
    return float(ts0), float(u0), rate, keep
