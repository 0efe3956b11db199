"""chute.api.flysight: the library face of ``chute flysight``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError
from chute.io.jsonout import dumps

FS2 = Path(__file__).parents[1] / "data" / "flysight" / "ssscoring-fs2"


#: per-stage timings of the run itself: the only keys that differ between two runs
TIMINGS = ("stage_times_s", "stage_wall_times_s")


def _untimed(d):
    """``d`` without the run's own timings (at any depth)."""
    if isinstance(d, dict):
        return {k: _untimed(v) for k, v in d.items() if k not in TIMINGS}
    if isinstance(d, list):
        return [_untimed(v) for v in d]
    return d


def as_json(result) -> dict:
    """``result.to_dict()`` as ``--json`` prints it (NaN is null in JSON), timings left out."""
    return _untimed(json.loads(dumps(result.to_dict())))


def _cli_json(capsys, *argv) -> dict:
    capsys.readouterr()
    assert main([*argv, "--json"]) == 0
    return _untimed(json.loads(capsys.readouterr().out))


@pytest.fixture(scope="module")
def one_jump():
    kw = dict(sensor=FS2 / "SENSOR.CSV", weight="190 lbf", half_width="0.3 s")
    return kw, api.flysight(track=FS2 / "TRACK.CSV", **kw)


def test_one_jump_is_the_cli_json(one_jump, capsys):
    kw, r = one_jump
    want = _cli_json(
        capsys, "flysight", str(FS2 / "TRACK.CSV"), "--sensor", str(kw["sensor"]),
        "--weight", "190 lbf", "--half-width", "0.3 s",
    )  # fmt: skip
    want.pop("file")  # the CLI prints the path it was given
    got = as_json(r)
    assert got.pop("file").endswith("TRACK.CSV")
    assert got == want
    frame = r.to_frame()
    assert len(frame) == 1 and frame["k"].iloc[0] == want["k"]


def test_folder_is_the_cli_json(tmp_path, capsys):
    folder = tmp_path / "jumps"
    folder.mkdir()
    (folder / "TRACK.CSV").write_bytes((FS2 / "TRACK.CSV").read_bytes())  # GNSS only
    (folder / "broken.csv").write_text("not,a\nflysight,file\n")
    want = _cli_json(capsys, "flysight", str(folder), "--workers", "1", "--weight", "190 lbf")
    r = api.flysight(track=folder, workers=1, weight="190 lbf")
    assert as_json(r) == want
    frame = r.to_frame()
    assert len(frame) == 2 and frame["error"].notna().sum() == 1


def test_plot(one_jump):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ax_v, ax_a = one_jump[1].plot()
    assert ax_v.figure is ax_a.figure
    plt.close("all")


def test_defaults_live_in_the_signature():
    d = api.defaults(api.flysight)
    assert d["speed"] == "total" and d["half_width"] == "0.25 s" and d["leap_seconds"] == "0 s"
    assert d["model"] == "ipm"


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(foo=1), "foo"),
        (dict(k="-1"), "k"),
        (dict(half_width="5 s"), "half_width"),
        (dict(leap_seconds="99 s"), "leap_seconds"),
        (dict(workers=0), "workers"),
        (dict(area="150 ft^2", sigma_f="2 m^2"), "area"),
        (dict(cd0="0.1"), "cd0"),
        (dict(weight="90"), "weight"),
        (dict(speed="sideways"), "speed"),
        (dict(model="x"), "model"),
        (dict(line_frequency="6 Hz"), "line_frequency"),  # sequence only
        (dict(reference="x"), "reference"),  # one file: no reference
    ],
)
def test_bad_inputs_name_the_api_field(kw, field):
    with pytest.raises(InputError) as exc:
        api.flysight(track=FS2 / "TRACK.CSV", **kw)
    assert exc.value.field == field


def test_bad_paths_name_the_api_field(tmp_path):
    for kw, field in (
        (dict(track=tmp_path / "nope.csv"), "track"),
        (dict(track=tmp_path, sensor=FS2 / "SENSOR.CSV"), "sensor"),
    ):
        with pytest.raises(InputError) as exc:
            api.flysight(**kw)
        assert exc.value.field == field


def test_cli_spells_the_positional_as_its_metavar(tmp_path, capsys):
    assert main(["flysight", str(tmp_path / "nope.csv")]) == 2
    assert "chute flysight: error: TRACK: " in capsys.readouterr().err
