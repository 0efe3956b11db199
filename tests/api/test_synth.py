"""chute.api.synth: the library face of ``chute synth`` (riser-load and FlySight jumps)."""

from __future__ import annotations

import json

import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError
from chute.io.jsonout import dumps


def as_json(result) -> dict:
    """``result.to_dict()`` as ``--json`` prints it (NaN is null in JSON)."""
    return json.loads(dumps(result.to_dict()))


def _cli_json(capsys, *argv) -> dict:
    capsys.readouterr()
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_riser_synth_is_the_cli_json(tmp_path, capsys):
    kw = dict(rate="200 Hz", seed=3, t_ep="0.9 s", units="N", hand_switch=True)
    want = _cli_json(
        capsys, "synth", str(tmp_path / "cli.csv"), "--rate", "200 Hz", "--seed", "3",
        "--t-ep", "0.9 s", "--units", "N", "--hand-switch",
    )  # fmt: skip
    r = api.synth(output=str(tmp_path / "api.csv"), **kw)
    got = as_json(r)
    assert got.pop("file").endswith("api.csv") and want.pop("file").endswith("cli.csv")
    assert got.pop("truth_file").endswith("api.truth.json")
    want.pop("truth_file")
    assert got == want
    assert (tmp_path / "api.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    frame = r.to_frame()
    assert list(frame.columns) == ["t_s", "force_n", "model_force_n", "switch"]
    assert len(frame) == len(r.jump.t)


def test_flysight_synth_is_the_cli_json(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    want = _cli_json(capsys, "synth", "--flysight", "cli", "--seed", "4", "--kind", "hop_and_pop")
    r = api.synth(output="api", format="flysight", seed=4, kind="hop_and_pop")
    got = as_json(r)
    assert got["folder"] == "api" and want["folder"] == "cli"
    for j in got["jumps"] + want["jumps"]:
        j.pop("folder")
    assert got["jumps"] == want["jumps"]
    assert (tmp_path / "api" / "TRACK.CSV").read_bytes() == (
        tmp_path / "cli" / "TRACK.CSV"
    ).read_bytes()
    assert r.to_frame()["seed"].tolist() == [4]


def test_defaults_live_in_the_signature():
    d = api.defaults(api.synth)
    assert d["rate"] == "1000 Hz" and d["noise"] == "20 N" and d["seed"] == 0
    assert d["units"] == "lbf" and d["n"] == 1


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(output="x.csv", foo=1), "foo"),
        (dict(output="x.csv", fluctuation="-1"), "fluctuation"),  # SynthConfig's drag_fluctuation
        (dict(output="x.csv", rate="1000"), "rate"),
        (dict(output="x.csv", seed=-1), "seed"),
        (dict(output="x.csv", payload_mass="-1 kg"), "payload_mass"),
        (dict(output="x.csv", units="kg"), "units"),
        (dict(output="x.txt"), "output"),
        (dict(), "output"),
        (dict(output="d", format="flysight", n=0), "n"),
        (dict(output="d", format="flysight", seed=-1), "seed"),
        (dict(output="d", format="flysight", kind="wingsuit"), "kind"),
        (dict(output="d", format="tar"), "format"),
        (dict(flysight="d", output="x.csv"), "flysight"),
    ],
)
@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # the flysight= case: an old name
def test_bad_inputs_name_the_api_field(tmp_path, monkeypatch, kw, field):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(InputError) as exc:
        api.synth(**kw)
    assert exc.value.field == field
    assert not (tmp_path / "x.csv").exists()


def test_positional_inputs_are_refused():
    with pytest.raises(InputError):
        api.synth("x.csv")


def test_renamed_keywords_still_work_with_a_deprecation_warning(tmp_path):
    """``out`` and ``flysight=DIR`` are the old names of ``output`` (and ``format="flysight"``):
    kept for one release, each with a DeprecationWarning, giving the same files."""
    with pytest.warns(DeprecationWarning, match="use output="):
        old = api.synth(out=str(tmp_path / "old.csv"), seed=3)
    new = api.synth(output=str(tmp_path / "new.csv"), seed=3)
    assert (tmp_path / "old.csv").read_bytes() == (tmp_path / "new.csv").read_bytes()
    assert old.to_dict()["a_max_g"] == new.to_dict()["a_max_g"]
    with pytest.warns(DeprecationWarning, match="format=.flysight."):
        api.synth(flysight=str(tmp_path / "fs"), seed=3)
    assert (tmp_path / "fs" / "TRACK.CSV").exists()
