"""FlySight readers: the shared samples parse (checked against pyflysight, an independent parser),
skipped rows are reported, every error class is a one-line InputError, the IMU clock fit works."""

from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import pytest

from chute.errors import InputError
from chute.io.flysight import GPS_EPOCH_POSIX, read_sensor, read_track
from chute.io.flysight_parse import parse_utc, utc_iso

DATA = Path(__file__).parents[1] / "data" / "flysight"
FS2_TRACK = DATA / "ssscoring-fs2" / "TRACK.CSV"
FS2_SENSOR = DATA / "ssscoring-fs2" / "SENSOR.CSV"
FS1 = sorted((DATA / "ssscoring-fs1").glob("*.[cC][sS][vV]"))


def _data_lines(path: Path) -> int:
    lines = path.read_text().splitlines()
    if lines[0].startswith("$FLYS"):
        return sum(1 for x in lines if x.startswith("$GNSS,"))
    return len(lines) - 2


def test_parse_utc_matches_datetime():
    # Reference: the standard library's ISO parser on the same instant.
    ref = datetime(2024, 9, 17, 19, 26, 1, 600000, tzinfo=UTC).timestamp()
    assert parse_utc("2024-09-17T19:26:01.600Z") == pytest.approx(ref, abs=1e-6)
    assert parse_utc("2019-05-25T17:46:49.60Z") == pytest.approx(
        datetime(2019, 5, 25, 17, 46, 49, 600000, tzinfo=UTC).timestamp(), abs=1e-6
    )
    assert utc_iso(ref) == "2024-09-17T19:26:01.600Z"
    for bad in ("2024-09-17T18:56:20.-002Z", "2024-09-17 18:56:20Z", "2024-13-17T18:56:20Z", ""):
        with pytest.raises(ValueError):
            parse_utc(bad)


def test_gps_epoch_constant():
    # GPS epoch 1980-01-06T00:00:00Z (GPS ICD).
    assert GPS_EPOCH_POSIX == datetime(1980, 1, 6, tzinfo=UTC).timestamp()


@pytest.mark.parametrize("path", [FS2_TRACK, *FS1], ids=lambda p: p.name)
def test_samples_parse_like_pyflysight(path):
    """Every sample row is read, and the values agree with pyflysight's (independent parser)."""
    from pyflysight.flysight_proc import load_flysight, parse_v2_track_data

    tr = read_track(path)
    assert tr.n_rows == _data_lines(path)
    assert tr.t.size == tr.n_rows and not tr.skipped
    if path.name == "TRACK.CSV":
        assert tr.format == "FlySight 2" and tr.firmware.startswith("v2024")
        df, _ = parse_v2_track_data(path)
    else:
        assert tr.format == "FlySight 1"
        df = load_flysight(path).track_data
    t_ref = np.array([x.timestamp() for x in df["time"].to_list()])
    np.testing.assert_allclose(tr.t, t_ref, rtol=0, atol=1e-6)
    for ours, theirs in (
        ("vel_d", "velD"),
        ("vel_n", "velN"),
        ("vel_e", "velE"),
        ("h_msl", "hMSL"),
        ("s_acc", "sAcc"),
    ):
        np.testing.assert_array_equal(getattr(tr, ours), df[theirs].to_numpy())
    assert np.all(np.diff(tr.t) > 0)


def test_sensor_sample_on_gnss_clock_like_pyflysight():
    """IMU times: our $TIME line fit vs pyflysight's first-$TIME offset; they differ only by the
    clock drift over the file (a few ms at a few ppm), and the values are the same."""
    from pyflysight.flysight_proc import (
        GPS_EPOCH,
        parse_v2_sensor_data,
    )

    imu = read_sensor(FS2_SENSOR)
    sensors, _ = parse_v2_sensor_data(FS2_SENSOR)
    time_df, imu_df = sensors["TIME"], sensors["IMU"]
    start = (
        GPS_EPOCH.timestamp() + time_df["week"][0] * 604800 + time_df["tow"][0] - time_df["time"][0]
    )
    t_ref = start + imu_df["time"].to_numpy()
    span = imu.t_sensor[-1] - imu.t_sensor[0]
    assert np.max(np.abs(imu.t - t_ref)) <= abs(imu.clock_drift_ppm) * 1e-6 * span + 2e-3
    np.testing.assert_array_equal(imu.az, imu_df["az"].to_numpy())
    assert imu.n_time_rows == time_df.height and imu.n_rows == imu_df.height
    assert abs(imu.clock_drift_ppm) < 100  # a crystal clock: tens of ppm at most
    assert imu.clock_residual_max < 5e-3  # $TIME rows are 1 ms-resolution stamps
    # The IMU overlaps the GNSS track in UTC (same session).
    tr = read_track(FS2_TRACK)
    assert imu.t[0] < tr.t[-1] and tr.t[0] < imu.t[-1]


def _copy_with(tmp_path, src: Path, edit) -> Path:
    lines = src.read_text().splitlines()
    edit(lines)
    out = tmp_path / src.name
    out.write_text("\n".join(lines) + "\n")
    return out


def _first_data(lines):
    return next(i for i, x in enumerate(lines) if x.startswith("$GNSS,"))


def test_malformed_timestamp_skipped_and_reported(tmp_path):
    def edit(lines):
        i = _first_data(lines) + 10
        f = lines[i].split(",")
        f[1] = f[1][:20] + ".-002Z"  # the known FlySight 2 firmware quirk
        lines[i] = ",".join(f)
        edit.line = i + 1

    path = _copy_with(tmp_path, FS2_TRACK, edit)
    tr = read_track(path)
    assert len(tr.skipped) == 1 and tr.t.size == tr.n_rows - 1
    assert tr.skipped[0].line == edit.line and "malformed timestamp" in tr.skipped[0].reason


def test_fs1_bad_rows_skipped(tmp_path):
    src = FS1[0]

    def edit(lines):
        f = lines[5].split(",")
        f[0] = f[0][:19] + ".-02Z"
        lines[5] = ",".join(f)
        f = lines[6].split(",")
        f[6] = "abc"  # velD
        lines[6] = ",".join(f)
        lines[7] = lines[7] + ",extra"
        lines[9] = lines[8]  # duplicate time
        f = lines[10].split(",")
        f[7] = "x"  # hAcc: optional, becomes NaN, row kept
        lines[10] = ",".join(f)

    tr = read_track(_copy_with(tmp_path, src, edit))
    reasons = {s.line: s.reason for s in tr.skipped}
    assert set(reasons) == {6, 7, 8, 10}
    assert "malformed timestamp" in reasons[6]
    assert "bad number 'abc' in velD" in reasons[7]
    assert "fields, expected" in reasons[8]
    assert "does not increase" in reasons[10]
    assert np.isnan(tr.h_acc).sum() == 1


def _err(path, reader=read_track) -> str:
    with pytest.raises(InputError) as exc:
        reader(path)
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


def test_reader_errors(tmp_path):
    assert "cannot read" in _err(tmp_path / "missing.csv")
    assert "is a folder" in _err(tmp_path)
    binary = tmp_path / "raw.ubx"
    binary.write_bytes(b"\xb5b\x00\x01\x02" * 100)
    assert "binary" in _err(binary)
    other = tmp_path / "other.csv"
    other.write_text("a,b,c\n1,2,3\n")
    assert "not a FlySight track" in _err(other)
    # FS1 header lacking velD
    lines = FS1[0].read_text().splitlines()[:10]
    cols = lines[0].split(",")
    nocol = tmp_path / "nocol.csv"
    nocol.write_text("\n".join([",".join(c if c != "velD" else "vD" for c in cols), *lines[1:]]))
    assert "lacks column(s) velD" in _err(nocol)
    # FS2 without $DATA, and with a header but no rows
    head = FS2_TRACK.read_text().splitlines()
    i = head.index("$DATA")
    nodata = tmp_path / "nodata.csv"
    nodata.write_text("\n".join(head[:i]) + "\n")
    assert "no $DATA" in _err(nodata)
    empty = tmp_path / "empty.csv"
    empty.write_text("\n".join(head[: i + 1]) + "\n")
    assert "no data rows" in _err(empty)
    allbad = tmp_path / "allbad.csv"
    allbad.write_text(
        "\n".join(head[: i + 1] + [x.replace("Z,", ".-002Z,") for x in head[i + 1 : i + 5]])
    )
    msg = _err(allbad)
    assert "fewer than 2 usable" in msg and "malformed timestamp" in msg
    # a SENSOR.CSV is not a track, a track is not a sensor file
    assert "no $COL,GNSS" in _err(FS2_SENSOR)
    assert "not a FlySight 2 SENSOR" in _err(FS1[0], read_sensor)
    assert "no $COL,IMU" in _err(FS2_TRACK, read_sensor)


def test_sensor_errors(tmp_path):
    lines = FS2_SENSOR.read_text().splitlines()
    no_time = tmp_path / "notime.csv"
    no_time.write_text("\n".join(x for x in lines if not x.startswith("$TIME,")) + "\n")
    assert "fewer than 2 usable $TIME rows" in _err(no_time, read_sensor)
    no_imu = tmp_path / "noimu.csv"
    no_imu.write_text("\n".join(x for x in lines if not x.startswith("$IMU,")) + "\n")
    assert "no usable $IMU rows" in _err(no_imu, read_sensor)
    bad_col = tmp_path / "badcol.csv"
    bad_col.write_text(
        "\n".join(x.replace("$COL,TIME,time,tow,week", "$COL,TIME,time,tow") for x in lines) + "\n"
    )
    assert "lacks column(s) week" in _err(bad_col, read_sensor)


def test_clock_fit_recovers_offset_and_drift(tmp_path):
    """Synthetic SENSOR file: $TIME rows made with a known drift (80 ppm) and offset; the fit
    must recover both, and an IMU sample's UTC time, to float precision."""
    drift, week, tow0, ts0 = 80e-6, 2332, 240000.0, 1000.0
    header = [
        "$FLYS,1",
        "$COL,IMU,time,wx,wy,wz,ax,ay,az,temperature",
        "$UNIT,IMU,s,deg/s,deg/s,deg/s,g,g,g,deg C",
        "$COL,TIME,time,tow,week",
        "$UNIT,TIME,s,s,",
        "$DATA",
    ]
    rows = []
    for n in range(30):
        ts = ts0 + n / (1 + drift)  # sensor seconds between GPS whole seconds
        rows.append(f"$TIME,{ts:.6f},{tow0 + n:.3f},{week}")
        rows.append(f"$IMU,{ts + 0.25:.6f},0,0,0,0.0,0.0,1.0,25.0")
    p = tmp_path / "SENSOR.CSV"
    p.write_text("\n".join(header + rows) + "\n")
    imu = read_sensor(p, leap_seconds=18.0)
    assert imu.clock_drift_ppm == pytest.approx(drift * 1e6, rel=1e-3)
    expect = GPS_EPOCH_POSIX + week * 604800 + tow0 - 18.0 + 0.25 * (1 + drift)
    assert imu.t[0] == pytest.approx(expect, abs=1e-5)
    np.testing.assert_allclose(imu.specific_force_g, 1.0)


# --- the whole-array parse of clean files (issue 20) against the row-by-row parse ------------


def _read_both(path: Path, monkeypatch, reader):
    """(whole-array result, row-by-row result) of one reader on one file."""
    import chute.io.flysight_parse as fp

    fast = reader(path)
    with monkeypatch.context() as m:
        m.setattr(fp, "_parse_clean", lambda *a, **k: None)
        slow = reader(path)
    return fast, slow


def _assert_same(a, b):
    import dataclasses

    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=True), f.name
        else:
            assert x == y, f.name


@pytest.mark.parametrize("path", [FS2_TRACK, *FS1], ids=lambda p: p.name)
def test_whole_array_track_parse_equals_row_by_row(path, monkeypatch):
    _assert_same(*_read_both(path, monkeypatch, read_track))


def test_whole_array_sensor_parse_equals_row_by_row(monkeypatch):
    _assert_same(*_read_both(FS2_SENSOR, monkeypatch, read_sensor))


_ODD_ROWS = {
    "spaces around numbers": lambda f: [f[0], f[1], " " + f[2] + " "] + f[3:],
    "trailing comma": lambda f: f + [""],
    "underscore in a number": lambda f: f[:4] + [f[4].replace(".", "_0.", 1)] + f[5:],
    "NaN in an optional column": lambda f: f[:8] + ["nan"] + f[9:],
    "inf in a required column": lambda f: f[:4] + ["inf"] + f[5:],
    "one field short": lambda f: f[:-1],
    "non-ASCII digits in the time": lambda f: [f[0], f[1].replace("2", "\u0662", 1)] + f[2:],
    "leap second": lambda f: [f[0], f[1][:17] + "60" + f[1][19:]] + f[2:],
}


@pytest.mark.parametrize("what", list(_ODD_ROWS))
def test_whole_array_parse_leaves_odd_rows_to_the_row_by_row_parse(what, tmp_path, monkeypatch):
    # One odd row in the middle of the FS2 track: both parses must give the same arrays and the
    # same skipped rows (the whole-array parse hands such files to the row-by-row one).
    lines = FS2_TRACK.read_text().splitlines()
    i = next(k for k, s in enumerate(lines) if s.startswith("$GNSS,")) + 200
    lines[i] = ",".join(_ODD_ROWS[what](lines[i].split(",")))
    path = tmp_path / "TRACK.CSV"
    path.write_text("\n".join(lines) + "\n")
    _assert_same(*_read_both(path, monkeypatch, read_track))


def test_whole_array_parse_of_a_time_going_back(tmp_path, monkeypatch):
    lines = FS2_SENSOR.read_text().splitlines()
    imu = [k for k, s in enumerate(lines) if s.startswith("$IMU,")]
    lines[imu[300]], lines[imu[301]] = lines[imu[301]], lines[imu[300]]
    path = tmp_path / "SENSOR.CSV"
    path.write_text("\n".join(lines) + "\n")
    fast, slow = _read_both(path, monkeypatch, read_sensor)
    _assert_same(fast, slow)
    assert any("does not increase" in r.reason for r in fast.skipped)


def test_track_and_imu_records_show_their_scalars_not_their_arrays():
    import dataclasses

    from chute.io.flysight_records import GnssTrack, ImuRecord

    a = np.arange(2.0)
    arrays = ("t", "lat", "lon", "h_msl", "vel_n", "vel_e", "vel_d", "h_acc", "v_acc", "s_acc")
    track = GnssTrack("x.csv", "FlySight 2", "v1", **dict.fromkeys(arrays + ("num_sv",), a),
                      n_rows=2)  # fmt: skip
    assert repr(track) == (
        "GnssTrack(path='x.csv', format='FlySight 2', firmware='v1', n_rows=2, skipped=())"
    )
    assert [f.name for f in dataclasses.fields(track) if not f.repr] == [*arrays, "num_sv"]
    assert np.array_equal(track.horizontal_speed, np.hypot(a, a))
    imu = ImuRecord("s.csv", a, a, a, a, a, clock_offset=1.0, clock_drift_ppm=2.0,
                    clock_residual_max=0.0, n_time_rows=3, leap_seconds=18.0, n_rows=2)  # fmt: skip
    assert repr(imu) == (
        "ImuRecord(path='s.csv', clock_offset=1.0, clock_drift_ppm=2.0, clock_residual_max=0.0, "
        "n_time_rows=3, leap_seconds=18.0, n_rows=2, skipped=())"
    )
    with pytest.raises(dataclasses.FrozenInstanceError):
        imu.n_rows = 3  # type: ignore[misc]
