"""A synthetic FlySight jump as the reader's records, in memory (no files).

:func:`jump_records` turns a :class:`~chute.flysight.synth.generate.SyntheticFlysight` into the
:class:`~chute.io.flysight_records.GnssTrack` and :class:`~chute.io.flysight_records.ImuRecord`
that reading its written TRACK.CSV and SENSOR.CSV gives, except that the IMU is put on UTC by the
generator's own clock (not by a fit of the ``$TIME`` rows) and the rows with a malformed
timestamp are kept. For populations measured many times over (tests, population statistics);
the reader's part is tested on the files.
"""

from __future__ import annotations

import numpy as np

from chute.flysight.synth.generate import SyntheticFlysight
from chute.io.flysight_records import GnssTrack, ImuRecord


def jump_records(
    jump: SyntheticFlysight, before: float | None = None
) -> tuple[GnssTrack, ImuRecord]:
    """(track, imu) of a synthetic jump, on the UTC POSIX clock [s].

    ``before``: keep only from this many seconds before line stretch on [s] (as the trimmed
    test logs do: a free fall's first part is steady fall, which detection does not need;
    detection then takes the log's start as exit, so give at least 12 s for a free fall).
    """
    g = dict(jump.gnss)
    if before is not None:
        keep = g["t"] >= jump.truth.t_line_stretch - before
        g = {k: (v[keep] if k != "malformed" else v) for k, v in g.items()}
    track = GnssTrack(
        path="<synthetic>",
        format="FlySight 2",
        firmware="synthetic",
        t=np.asarray(g["t"], float),
        lat=g["lat"],
        lon=g["lon"],
        h_msl=g["h_msl"],
        vel_n=g["vel_n"],
        vel_e=g["vel_e"],
        vel_d=g["vel_d"],
        h_acc=g["h_acc"],
        v_acc=g["v_acc"],
        s_acc=g["s_acc"],
        num_sv=g["num_sv"].astype(float),
        n_rows=int(np.size(g["t"])),
    )
    cfg = jump.truth.config
    rate = 1.0 + cfg["clock_drift_ppm"] * 1e-6
    i = dict(jump.imu)
    if before is not None:
        t_utc = i["t_sensor"] * rate + cfg["clock_offset"]
        keep = t_utc >= jump.truth.t_line_stretch - before
        i = {k: v[keep] for k, v in i.items()}
    imu = ImuRecord(
        path="<synthetic>",
        t=i["t_sensor"] * rate + cfg["clock_offset"],
        t_sensor=i["t_sensor"],
        ax=i["ax"],
        ay=i["ay"],
        az=i["az"],
        clock_offset=cfg["clock_offset"],
        clock_drift_ppm=cfg["clock_drift_ppm"],
        clock_residual_max=0.0,
        n_time_rows=int(np.size(jump.time_rows["tow"])),
        leap_seconds=0.0,
        n_rows=int(np.size(i["ax"])),
    )
    return track, imu
