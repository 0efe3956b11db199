"""The package repeats itself in at most 40 places (issue 29: 48 pairs before the redesign).

Counted with the workplace's ``duplicates`` command (pairs of places sharing six or more lines of
the same text or shape) over ``src/chute``, leaving out the pairs with a generated file (a file
whose first line says ``GENERATED``: the batch kernel, made from its template by
scripts/gen_batch_kernel.py). A pair is a place to look, not a verdict: the cap keeps new
repetition from creeping in, and the test prints the pairs when it fails.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "src" / "chute"
CAP = 40


def _generated(relative: str) -> bool:
    path = PKG / relative
    try:
        with path.open(encoding="utf-8") as f:
            return "GENERATED" in f.readline()
    except OSError:
        return False


def _pairs(listing: str) -> list[str]:
    """The rows of a ``duplicates`` listing (``D1 a.py:1-9 ~ b.py:3-11 ...``) without a
    generated side."""
    rows = []
    for line in listing.splitlines():
        m = re.match(r"D\d+ (\S+?):\d+-\d+ ~ (\S+?):\d+-\d+", line)
        if m and not (_generated(m.group(1)) or _generated(m.group(2))):
            rows.append(line)
    return rows


def test_the_row_parser_counts_pairs_and_leaves_out_generated_files():
    listing = (
        "3 pairs of places (3 files read)\n"
        "D1 api.py:1-9 ~ units.py:3-11\n"
        "D2 core/kernels/batch_kernel.py:1-9 ~ api.py:3-11 shape\n"
        "D3 cli/fit.py:2-8 ~ cli/synth.py:4-10 shape boilerplate\n"
    )
    assert [r.split()[0] for r in _pairs(listing)] == ["D1", "D3"]


@pytest.mark.skipif(shutil.which("duplicates") is None, reason="the duplicates command is not here")
def test_at_most_40_duplicate_pairs_in_the_package():
    out = subprocess.run(
        ["duplicates", "--repo", str(PKG), "--most", "200", "--seconds", "120"],
        capture_output=True,
        text=True,
        timeout=300,
    ).stdout
    assert "incomplete" not in out, out[-2000:]
    rows = _pairs(out)
    assert len(rows) <= CAP, f"{len(rows)} pairs (cap {CAP}):\n" + "\n".join(rows)
