"""Tests of chute.core.atomic, the atomic write shared by chute.io.atomic and Result.save.

References: the folder listing (what is left beside the target), the file's bytes, and the
operating system's process table (a pid above the kernel's pid_max names no process).
"""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from chute.core import atomic  # noqa: E402
from chute.core.results import write_figure  # noqa: E402
from chute.errors import InputError  # noqa: E402
from chute.io import atomic as io_atomic  # noqa: E402

DEAD_PID = 2**22 + 1  # above Linux's largest pid_max (2^22): no process has it


def test_atomic_path_replaces_the_file_only_when_the_block_succeeds(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic.atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("failed")
    assert target.read_text() == "old" and os.listdir(tmp_path) == ["out.txt"]
    with atomic.atomic_path(target) as tmp:
        assert tmp.parent == tmp_path and tmp.name.startswith(f".out.txt.{os.getpid()}.")
        tmp.write_text("new")
    assert target.read_text() == "new" and os.listdir(tmp_path) == ["out.txt"]


def test_atomic_path_refuses_a_missing_folder_naming_the_field(tmp_path):
    with pytest.raises(InputError, match="does not exist") as exc:
        with atomic.atomic_path(tmp_path / "nope" / "f.txt", "output"):
            pass
    assert exc.value.field == "output"


def test_stale_parts_of_dead_runs_are_removed_those_of_live_ones_kept(tmp_path):
    target = tmp_path / "f.png"
    dead = tmp_path / f".f.png.{DEAD_PID}.abc.part"
    mine = tmp_path / f".f.png.{os.getpid()}.abc.part"
    other = tmp_path / f".g.png.{DEAD_PID}.abc.part"  # another target's
    for p in (dead, mine, other):
        p.write_bytes(b"x")
    fig, ax = plt.subplots()
    ax.plot([0, 1])
    write_figure(fig, target)  # Result.save's writer cleans up as io.atomic's does
    assert sorted(os.listdir(tmp_path)) == sorted(["f.png", mine.name, other.name])


def test_io_atomic_is_the_same_writer(tmp_path):
    assert io_atomic.atomic_path is atomic.atomic_path
    # and so cleans up as it does: io's atomic_open removes a dead run's part beside its target
    dead = tmp_path / f".t.txt.{DEAD_PID}.abc.part"
    dead.write_bytes(b"x")
    with io_atomic.atomic_open(tmp_path / "t.txt") as fh:
        fh.write("new")
    assert sorted(os.listdir(tmp_path)) == ["t.txt"]
