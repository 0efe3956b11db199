"""Riser-load CSV reader/writer: units, channels, switch, NaN policy and every error class."""

from __future__ import annotations

import numpy as np
import pytest

from chute.core.constants import G0
from chute.errors import InputError
from chute.io.riser import read_riser_csv, write_riser_csv

LBF = 4.4482216152605  # N per lbf, exact by definition (0.45359237 kg x 9.80665 m/s^2)


def _write(tmp_path, text, name="jump.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_round_trip_lbf_and_n(tmp_path):
    rng = np.random.default_rng(1)
    t = np.arange(500) / 1000.0
    chans = {"LF": rng.uniform(0, 2000, t.size), "RR": rng.uniform(0, 2000, t.size)}
    switch = (t > 0.2).astype(int)
    for units in ("N", "lbf"):
        path = write_riser_csv(tmp_path / f"j_{units}.csv", t, chans, units=units, switch=switch)
        rec = read_riser_csv(path)
        # writer rounds to 1e-3 of the unit: at most 0.5e-3 lbf = 2.2e-3 N per channel
        np.testing.assert_allclose(rec.force, chans["LF"] + chans["RR"], atol=2 * 2.3e-3)
        np.testing.assert_allclose(rec.t, t, atol=1e-9)
        assert rec.channels == ("LF", "RR")
        assert rec.switch is not None and np.array_equal(rec.switch, switch.astype(bool))
        assert rec.sample_rate == pytest.approx(1000.0, rel=1e-9)


def test_units_converted_by_definition(tmp_path):
    p = _write(tmp_path, "t [ms],a [lbf],b [kN],c [lb],d [N]\n0,1,1,1,1\n10,2,2,2,2\n20,3,3,3,3\n")
    rec = read_riser_csv(p)
    np.testing.assert_allclose(rec.t, [0.0, 0.01, 0.02])
    # lbf exact; kN = 1000 N; lb as a force = 0.45359237 kg x G0
    per_unit = LBF + 1000.0 + 0.45359237 * G0 + 1.0
    np.testing.assert_allclose(rec.force, per_unit * np.array([1, 2, 3]), rtol=1e-12)


def test_switch_by_name_and_ignored_columns(tmp_path):
    p = _write(tmp_path, "time [s],F [N],hand_switch [1],alt [ft]\n0,1,0,100\n1,2,1,90\n2,3,1,80\n")
    rec = read_riser_csv(p)
    assert rec.has_switch and rec.switch.tolist() == [False, True, True]
    assert rec.ignored == ("alt",)
    p2 = _write(tmp_path, "time [s],F [N],switch [bool]\n0,1,0\n1,2,2\n2,3,1\n", "b.csv")
    with pytest.raises(InputError, match="0 or 1"):
        read_riser_csv(p2)


def test_isolated_nan_interpolated_and_reported(tmp_path):
    p = _write(tmp_path, "time [s],F [N]\n0,10\n1,\n3,40\n4,nan\n5,60\n")
    rec = read_riser_csv(p)
    # linear interpolation in time: 10 + (40 - 10) * 1/3 = 20; midway 40..60 = 50
    np.testing.assert_allclose(rec.force, [10, 20, 40, 50, 60])
    assert rec.interpolated == (("F", 1.0), ("F", 4.0))


def test_nan_run_too_long_names_column_and_time(tmp_path):
    p = _write(tmp_path, "time [s],LF [N],RR [N]\n0,1,1\n0.5,2,nan\n1.0,3,nan\n1.5,4,4\n")
    with pytest.raises(InputError, match=r"'RR'.*2 missing values.*t = 0.5 s"):
        read_riser_csv(p)
    assert read_riser_csv(p, max_nan_run=2).interpolated == (("RR", 0.5), ("RR", 1.0))


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ("F [N],G [N]\n1,2\n3,4\n5,6\n", "no time column"),
        ("time [s],F [lbz]\n0,1\n1,2\n2,3\n", "unknown unit"),
        ("time [s],F\n0,1\n1,2\n2,3\n", "no unit in brackets"),
        ("time [s],alt [ft]\n0,1\n1,2\n2,3\n", "no force column"),
        ("time [s],F [N]\n0,1\n2,2\n1,3\n", "not strictly increasing at row 4"),
        ("time [s],F [N]\n0,1\n1,2\n1,3\n", "not strictly increasing"),
        ("time [s],F [N]\n0,1\n,2\n2,3\n", "missing time"),
        ("time [s],F [N]\n0,1\n1,abc\n2,3\n", "row 3.*'abc' is not a number"),
        ("time [s],F [N]\n0,1\n1,2,3\n2,3\n", "row 3 has 3 values"),
        ("time [s],F [N]\n0,1\n", "at least 3"),
        ("", "empty"),
    ],
)
def test_reader_errors(tmp_path, text, pattern):
    with pytest.raises(InputError, match=pattern):
        read_riser_csv(_write(tmp_path, text))


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        read_riser_csv(tmp_path / "nope.csv")


def test_file_with_no_opening(tmp_path):
    """A record of sensor noise only: stage detection refuses it (no opening)."""
    from chute.riser.stages import detect_stages

    rng = np.random.default_rng(3)
    t = np.arange(3000) / 1000.0
    path = write_riser_csv(tmp_path / "flat.csv", t, {"F": rng.normal(0, 20, t.size)})
    rec = read_riser_csv(path)
    with pytest.raises(InputError, match="no opening"):
        detect_stages(rec.t, rec.force, rec.switch)


def test_writer_refuses_unknown_unit(tmp_path):
    with pytest.raises(InputError, match="'N' or 'lbf'"):
        write_riser_csv(tmp_path / "x.csv", np.arange(3.0), {"F": np.ones(3)}, units="kgf")
