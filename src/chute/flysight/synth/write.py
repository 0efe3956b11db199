"""Writing synthetic FlySight jumps: TRACK.CSV, SENSOR.CSV and truth.json per jump.

:func:`write_synthetic_flysight` draws each jump with
:func:`chute.flysight.synth.config.random_config`, generates it with
:func:`chute.flysight.synth.generate.generate_jump` and writes it atomically with the FlySight 2
writers of :mod:`chute.io.flysight_write` (``chute synth --flysight``).
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict
from pathlib import Path

from chute.errors import InputError
from chute.flysight.synth.config import random_config
from chute.flysight.synth.generate import generate_jump


def write_synthetic_flysight(
    folder: str | os.PathLike,
    seed: int,
    *,
    n: int = 1,
    kind: str | None = None,
    same_canopy: bool = False,
) -> list[dict]:
    """Write ``n`` seeded jumps as FlySight 2 files with their truth; returns the truths.

    One jump goes to ``folder/TRACK.CSV``, ``folder/SENSOR.CSV`` and ``folder/truth.json``;
    several to ``folder/jump_NNN/`` with seeds ``seed, seed + 1, ...`` (each file written
    atomically). With ``same_canopy`` all jumps share the jumper and canopy drawn from ``seed``
    (weight, S, Sigma0, Sigma_f, K). The truth's times are UTC POSIX seconds.
    """
    from chute.io.atomic import atomic_open
    from chute.io.flysight_write import write_fs2_sensor, write_fs2_track

    root = Path(folder)
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError("--flysight", f"cannot create {str(root)!r}: {exc.strerror}") from None
    out = []
    for i in range(n):
        sub = root if n == 1 else root / f"jump_{i:03d}"
        sub.mkdir(exist_ok=True)
        jump = generate_jump(random_config(seed + i, kind, seed if same_canopy else None))
        write_fs2_track(sub / "TRACK.CSV", jump.gnss, "--flysight")
        write_fs2_sensor(sub / "SENSOR.CSV", jump.imu, jump.time_rows, "--flysight")
        truth = {"folder": str(sub), "seed": seed + i, **asdict(jump.truth)}
        with atomic_open(sub / "truth.json", "w", "--flysight") as fh:
            json.dump(truth, fh, indent=2)
        out.append(truth)
    return out
