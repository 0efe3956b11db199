"""Folder mode at scale: Dask tasks on a real LocalCluster, the per-jump table with --resume after
a real SIGKILL, and duplicate files (issue 20, items 4 and 5)."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError
from chute.io.flysight_output import read_rows
from chute.io.jsonout import dumps, json_ready

#: per-stage timings of the run itself: the only values that differ between two runs
TIMINGS = ("stage_times_s", "stage_wall_times_s")
N_JUMPS = 4


def _untimed(d):
    if isinstance(d, dict):
        return {k: _untimed(v) for k, v in d.items() if k not in TIMINGS}
    if isinstance(d, list):
        return [_untimed(v) for v in d]
    return d


def as_json(result) -> dict:
    return _untimed(json.loads(dumps(result.to_dict())))


def _comparable(rows: list[dict]) -> list[dict]:
    """Rows without what depends on the run (timings inside ``json``) or on the folder's place."""
    out = []
    for r in rows:
        r = dict(r)
        r["json"] = _untimed(json.loads(r["json"]))
        out.append(r)
    return out


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    root = tmp_path_factory.mktemp("season")
    api.synth(output=root / "jumps", format="flysight", n=N_JUMPS, seed=20)
    return root / "jumps"


@pytest.fixture(scope="module")
def clean(folder, tmp_path_factory):
    """An uninterrupted local run with a CSV table: (result, rows)."""
    out = tmp_path_factory.mktemp("clean") / "rows.csv"
    r = api.flysight(track=folder, workers=1, output=out)
    return r, read_rows(out)


def test_table_is_one_row_a_jump_with_every_scalar(clean):
    r, rows = clean
    assert len(rows) == N_JUMPS == len(r.to_dict()["jumps"])
    for row, jump in zip(rows, r.to_dict()["jumps"], strict=True):
        assert row["file"] == jump["file"] and row["error"] is None
        scalars = {k: v for k, v in jump.items() if not isinstance(v, dict | list)}
        for k, v in scalars.items():
            if isinstance(v, float) and v != v:
                v = None  # NaN is JSON's null, and the table's empty cell
            assert row[k] == pytest.approx(v) if isinstance(v, float) else row[k] == v
        # as printed (NaN, an uncertainty not reported, is null there)
        assert json_ready(_untimed(json.loads(row["json"]))) == json_ready(_untimed(jump))
        assert row["file_size_bytes"] == Path(jump["file"]).stat().st_size
    assert r.to_dict()["summary"]["duplicates"] == []


def test_dask_local_cluster_gives_the_local_rows(folder, clean, tmp_path):
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "dask.parquet"
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        r = api.flysight(track=folder, scheduler=cluster.scheduler_address, output=out)
    assert as_json(r) == as_json(clean[0])
    assert len(r.reports) == N_JUMPS
    assert _comparable(read_rows(out)) == _comparable(clean[1])


def test_sigkill_mid_folder_then_resume(folder, clean, tmp_path):
    out = tmp_path / "season.csv"
    journal = tmp_path / ".season.csv.parts" / "rows.jsonl"
    env = {**os.environ, "PYTHONPATH": str(Path(api.__file__).parents[1])}
    cmd = [sys.executable, "-m", "chute.cli.main", "flysight", str(folder), "--workers", "1"]
    proc = subprocess.Popen(
        [*cmd, "--output", str(out)], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
    try:
        deadline = time.monotonic() + 120
        while not (journal.exists() and journal.read_bytes().count(b"\n") >= 1):
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "no row journaled in 120 s"
            time.sleep(0.01)
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)
    finally:
        if proc.poll() is None:
            proc.kill()
    killed_rows = journal.read_bytes().count(b"\n")
    assert 1 <= killed_rows < N_JUMPS, "killed mid-folder"
    assert not out.exists()  # the table appears only complete
    r = api.flysight(track=folder, workers=1, output=out, resume=True)
    assert len(r.reports) == N_JUMPS - killed_rows  # the journaled jumps were not redone
    rows = read_rows(out)
    assert sorted(row["file"] for row in rows) == sorted({row["file"] for row in rows})
    assert _comparable(rows) == _comparable(clean[1])
    assert as_json(r) == as_json(clean[0])
    assert not journal.parent.exists()
    # resumed again: nothing left to do, same table
    again = api.flysight(track=folder, workers=1, output=out, resume=True)
    assert again.reports == [] and as_json(again) == as_json(clean[0])
    assert _comparable(read_rows(out)) == _comparable(clean[1])


def test_duplicates_analysed_and_reported_once(folder, tmp_path):
    dup = tmp_path / "dups"
    shutil.copytree(folder / "jump_000", dup / "a")
    shutil.copytree(folder / "jump_000", dup / "b")
    out = tmp_path / "dups.parquet"
    d = api.flysight(track=dup, workers=1, output=out).to_dict()
    a, b = str(dup / "a" / "TRACK.CSV"), str(dup / "b" / "TRACK.CSV")
    assert [j["file"] for j in d["jumps"]] == [a]
    assert d["summary"]["duplicates"] == [[a, b]] and d["summary"]["n_duplicates"] == 1
    assert any("duplicate" in n for n in d["summary"]["notes"])
    assert any(b in n for n in d["jumps"][0]["notes"])
    (row,) = read_rows(out)
    assert json.loads(row["duplicates"]) == [b] and len(json.loads(row["resume_keys"])) == 2
    # a resume recognises both files by path + size + mtime: nothing is analysed
    again = api.flysight(track=dup, workers=1, output=out, resume=True)
    assert again.reports == [] and again.to_dict()["summary"]["duplicates"] == [[a, b]]


def test_resume_ignores_rows_of_other_options(folder, tmp_path):
    one = tmp_path / "one"
    shutil.copytree(folder / "jump_001", one / "j")
    out = tmp_path / "one.csv"
    api.flysight(track=one, workers=1, output=out)
    r = api.flysight(track=one, workers=1, output=out, resume=True, half_width="0.3 s")
    assert len(r.reports) == 1  # analysed again: the rows were of another half-width


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(resume=True), "resume"),
        (dict(output="x.txt"), "output"),
        (dict(scheduler="tcp://127.0.0.1:1", scheduler_timeout="1 s"), "scheduler"),
        (dict(scheduler_timeout="soon"), "scheduler_timeout"),
    ],
)
def test_bad_folder_inputs_name_the_api_field(folder, tmp_path, kw, field):
    if "output" in kw:
        kw = {**kw, "output": tmp_path / kw["output"]}
    with pytest.raises(InputError) as e:
        api.flysight(track=folder, workers=1, **kw)
    assert e.value.field == field


@pytest.mark.parametrize("name", ["scheduler", "output", "resume"])
def test_folder_options_refused_for_one_jump(folder, name):
    value = True if name == "resume" else "x.csv"
    with pytest.raises(InputError) as e:
        api.flysight(track=folder / "jump_000" / "TRACK.CSV", **{name: value})
    assert e.value.field == name


def test_cli_output_and_progress(folder, clean, tmp_path, capsys):
    out = tmp_path / "cli.csv"
    argv = ["flysight", str(folder), "--workers", "1", "--output", str(out)]
    assert main([*argv, "--progress", "--json"]) == 0
    captured = capsys.readouterr()
    assert f"/{N_JUMPS} [" in captured.err  # the bar (total N_JUMPS), asked for off a terminal
    assert _untimed(json.loads(captured.out)) == as_json(clean[0])
    assert _comparable(read_rows(out)) == _comparable(clean[1])
    assert main([*argv, "--resume", "--no-progress"]) == 0
    assert "jump/s" not in capsys.readouterr().err
    assert main(["flysight", str(folder), "--output", str(tmp_path / "x.txt")]) == 2
    assert "--output" in capsys.readouterr().err
