"""Fuzz tests of the FlySight side (issue 9, item 7): mutated FlySight 1 / FlySight 2 TRACK and
SENSOR files (truncation, byte flips, wrong headers, duplicated and non-monotonic rows, NaN rows,
binary junk) through the readers and through ``chute flysight``, and hostile option strings.

Same invariants as tests/cli/test_main_fuzz.py (whose strategies and ``check_run`` are reused): every run
ends within the time bound with exit 0, 1 or 2, no traceback, valid JSON (no NaN/Infinity) where
``--json`` was given, one-line errors. The reader tests are cheap and run many examples; a CLI run
detects and fits an opening (~0.5-2 s), so those run fewer.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from chute.errors import InputError
from chute.io.flysight import read_sensor, read_track
from tests.cli.test_main_fuzz import COUNT, FUZZ, NUMBER, UNIT, check_run, mutated

DATA = Path(__file__).parents[1] / "data" / "flysight"
FS2_TRACK = DATA / "ssscoring-fs2" / "TRACK.CSV"
FS2_SENSOR = DATA / "ssscoring-fs2" / "SENSOR.CSV"
FS1 = DATA / "ssscoring-fs1" / "ciurana_17-46-49.CSV"


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz_flysight")


def _check_track(path: Path) -> None:
    COUNT["runs"] += 1
    try:
        tr = read_track(path)
    except InputError as exc:
        assert "\n" not in str(exc)
        return
    assert tr.t.size >= 2 and np.all(np.diff(tr.t) > 0)
    assert np.all(np.isfinite(tr.vel_d)) and np.all(np.isfinite(tr.h_msl))


@settings(FUZZ, max_examples=250)
@given(data=st.data(), which=st.sampled_from(["fs2", "fs1"]))
def test_fuzz_track_reader(work, data, which):
    src = FS2_TRACK if which == "fs2" else FS1
    path = work / f"mut_{which}.CSV"
    path.write_bytes(data.draw(mutated(src.read_bytes())))
    _check_track(path)


@settings(FUZZ, max_examples=150)
@given(data=st.data())
def test_fuzz_sensor_reader(work, data):
    path = work / "mut_SENSOR.CSV"
    path.write_bytes(data.draw(mutated(FS2_SENSOR.read_bytes())))
    COUNT["runs"] += 1
    try:
        imu = read_sensor(path)
    except InputError as exc:
        assert "\n" not in str(exc)
        return
    assert imu.t.size >= 1 and np.all(np.isfinite(imu.t))
    assert imu.n_time_rows >= 2 and np.isfinite(imu.clock_drift_ppm)


@pytest.mark.slow
@settings(FUZZ, max_examples=25)
@given(data=st.data(), mutate=st.sampled_from(["track", "sensor"]))
def test_fuzz_flysight_cli_on_mutated_files(work, data, mutate):
    track, sensor = work / "TRACK.CSV", work / "SENSOR.CSV"
    track.write_bytes(FS2_TRACK.read_bytes())
    sensor.write_bytes(FS2_SENSOR.read_bytes())
    target = track if mutate == "track" else sensor
    target.write_bytes(data.draw(mutated(target.read_bytes())))
    check_run(["flysight", track, "--sensor", sensor, "--json"], (), True)


OPTIONS = ["--weight", "--mass", "--sigma0", "--sigma-f", "--area", "--cd0", "--cd-final",
           "--k", "--half-width", "--leap-seconds", "--density", "--altitude", "--speed",
           "--canopy"]  # fmt: skip


@pytest.mark.slow
@settings(FUZZ, max_examples=60)
@given(
    opts=st.lists(
        st.tuples(
            st.sampled_from(OPTIONS),
            st.one_of(st.tuples(NUMBER, UNIT).map("".join), st.text(max_size=8)),
        ),
        max_size=3,
    ),
    as_json=st.booleans(),
)
def test_fuzz_flysight_options(opts, as_json):
    argv = ["flysight", FS1]
    for name, value in opts:
        argv += [name, value]
    if as_json:
        argv.append("--json")
    check_run(argv, (), as_json)
