"""The CLI's last silent answers (issue 17): files and options that ran to exit 0 with nonsense.

Each case is a mistake a user makes (a time column in minutes, a corrupt value, an impossible air
density, a negative drag coefficient, a log far larger than one jump's): each must end with one
line naming the field and exit status 2, without a traceback or a NumPy RuntimeWarning.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError

FS1 = Path(__file__).parents[1] / "data" / "flysight" / "ssscoring-fs1" / "ciurana_17-46-49.CSV"
FS2 = Path(__file__).parents[1] / "data" / "flysight" / "ssscoring-fs2"


def _run(capsys, *argv) -> tuple[int, str]:
    capsys.readouterr()
    rc = main(list(argv))
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return rc, err.strip().splitlines()[-1] if err.strip() else ""


@pytest.fixture(scope="module")
def record(tmp_path_factory) -> tuple[Path, str, np.ndarray]:
    """A synthetic riser-load record (seed 1) as header text and data."""
    folder = tmp_path_factory.mktemp("riser")
    api.synth(output=folder / "ref.csv", seed=1)
    path = folder / "ref.csv"
    header = path.read_text().splitlines()[0]
    return folder, header, np.loadtxt(path, delimiter=",", skiprows=1)


def _write(folder: Path, name: str, header: str, data: np.ndarray) -> Path:
    path = folder / name
    rows = "\n".join(",".join(f"{v:.6g}" for v in r) for r in data)
    path.write_text(header + "\n" + rows + "\n")
    return path


def test_fit_refuses_a_time_column_in_the_wrong_unit(capsys, record):
    # the same record labelled in minutes: 60x too slow, t_ep 94 s; it ran to exit 0 before
    folder, header, data = record
    path = _write(folder, "min.csv", header.replace("time [s]", "time [min]"), data)
    rc, line = _run(capsys, "fit", str(path))
    assert rc == 2 and "REF.csv" in line and "check the time unit" in line


def test_fit_refuses_a_record_in_hours(capsys, record):
    folder, header, data = record
    path = _write(folder, "hours.csv", header.replace("time [s]", "time [h]"), data)
    rc, line = _run(capsys, "fit", str(path))
    assert rc == 2 and "REF.csv" in line and "check the time unit" in line


def test_fit_refuses_impossible_forces_without_a_runtime_warning(capsys, record):
    folder, header, data = record
    big = data.copy()
    big[100, 1] = 1e308  # lbf: overflows to inf in newtons
    path = _write(folder, "big.csv", header, big)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rc, line = _run(capsys, "fit", str(path))
    assert rc == 2 and "column 'LF'" in line and "check the unit" in line


def test_fit_still_reads_the_record_itself(capsys, record):
    folder, _, _ = record
    capsys.readouterr()
    assert main(["fit", str(folder / "ref.csv")]) == 0


def test_flysight_refuses_an_impossible_density(capsys):
    # it printed density 1.0 "from the reference jump's" with exit 0 before
    rc, line = _run(capsys, "flysight", str(FS1), "--density", "0 kg/m^3")
    assert rc == 2 and line.startswith("chute flysight: error: --density:")


def test_flysight_uses_the_density_given(capsys):
    r = api.flysight(track=FS1, density="1.1 kg/m^3")
    assert r.to_dict()["inputs"]["density_kg_m3"] == pytest.approx(1.1)


@pytest.mark.parametrize("option", ["--cd0", "--cd-final"])
def test_flysight_blames_the_drag_coefficient_given(capsys, option):
    # --cd0 -1 blamed --sigma0 before
    rc, line = _run(capsys, "flysight", str(FS1), "--area", "150 ft^2", option, "-1")
    assert rc == 2 and line.startswith(f"chute flysight: error: {option}:")


def test_flysight_refuses_a_log_larger_than_one_jump(capsys, monkeypatch):
    # a cap between the two files' sizes: the track passes, the sensor log does not
    cap = (os.path.getsize(FS2 / "TRACK.CSV") + os.path.getsize(FS2 / "SENSOR.CSV")) / 2
    monkeypatch.setenv("CHUTE_MAX_LOG_MB", str(cap / 2**20))
    rc, line = _run(capsys, "flysight", str(FS2 / "TRACK.CSV"), "--sensor", str(FS2 / "SENSOR.CSV"))
    assert rc == 2 and "--sensor" in line and "MB" in line and "CHUTE_MAX_LOG_MB" in line


def test_flysight_reads_no_device():
    with pytest.raises(InputError) as exc:
        api.flysight(track=FS2 / "TRACK.CSV", sensor="/dev/zero")
    assert exc.value.field == "sensor" and "not a regular file" in exc.value.message


def test_fit_refuses_a_record_without_an_opening(capsys, tmp_path):
    # issue 17: 'foo [s], bar [N], baz [kPa]' of noise gave exit 0 and K = 3.6e-5
    rng = np.random.default_rng(1)
    t = np.arange(0.0, 10.0, 0.01)
    data = np.column_stack([t, rng.normal(500.0, 50.0, t.size), rng.normal(100.0, 1.0, t.size)])
    path = _write(tmp_path, "foo.csv", "foo [s],bar [N],baz [kPa]", data)
    rc, line = _run(capsys, "fit", str(path))
    assert rc == 2 and "REF.csv" in line and "no opening" in line
