"""Writing synthetic FlySight jumps: TRACK.CSV, SENSOR.CSV and truth.json per jump.

:func:`write_synthetic_flysight` draws each jump with
:func:`chute.flysight.synth.config.random_config`, generates it with
:func:`chute.flysight.synth.generate.generate_jump` and writes it atomically with the FlySight 2
writers of :mod:`chute.io.flysight_write` (``chute synth --flysight``).
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from chute.core.results import Result, one_axes
from chute.errors import InputError
from chute.flysight.synth.config import random_config
from chute.flysight.synth.generate import generate_jump

#: most jumps one call writes
MAX_JUMPS = 10000


@dataclass(frozen=True)
class FlysightSynthResult(Result):
    """``chute synth --flysight DIR``: the synthetic FlySight 2 jumps written.

    Attributes
    ----------
    folder : str  The folder, as given.
    jumps : tuple of dict  The truth of each jump (its folder, seed, kind, v_ff, peaks, ...).
    """

    folder: str
    jumps: tuple[dict, ...]

    def to_dict(self) -> dict:
        """The ``chute synth --flysight DIR --json`` object: ``{"folder", "jumps"}``."""
        return {"folder": self.folder, "jumps": list(self.jumps)}

    def to_frame(self):
        """One row a jump: its scalar truth values."""
        import pandas as pd

        return pd.DataFrame(
            [{k: v for k, v in t.items() if not isinstance(v, dict | list)} for t in self.jumps]
        )

    def plot(self, ax=None):
        """Each jump's true IMU main peak [g] against its free-fall speed v_ff [m/s], one marker
        style a kind of jump, on ``ax`` (one Axes; new if None); returns the Axes."""
        ax = one_axes(ax, figsize=(6.5, 4.5))
        for i, kind in enumerate(sorted({str(t.get("kind")) for t in self.jumps})):
            sel = [t for t in self.jumps if str(t.get("kind")) == kind]
            ax.plot(
                [t["v_ff"] for t in sel],
                [t["imu_main_peak_g"] for t in sel],
                "os^"[i % 3],
                color=f"C{i}",
                ms=5,
                label=f"{kind.replace('_', ' ')} ({len(sel)})",
            )
        ax.set_xlabel("v_ff [m/s]")
        ax.set_ylabel("true IMU main peak [g]")
        ax.set_title(f"synthetic FlySight jumps in {self.folder}", fontsize="medium")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
        return ax


def synth_flysight(
    folder: str | os.PathLike,
    *,
    seed: int = 0,
    n: int = 1,
    kind: str | None = None,
    same_canopy: bool = False,
    population: str = "default",
    imu_rate=None,
) -> FlysightSynthResult:
    """:func:`write_synthetic_flysight` with its inputs checked (errors name the keywords);
    ``imu_rate`` a frequency (``"416 Hz"``, or a number [Hz]; None: the default ~13 Hz)."""
    from chute.flysight.synth.config import IMU_RATE_RANGE, POPULATIONS

    if population not in POPULATIONS:
        raise InputError(
            "population", f"must be one of {', '.join(POPULATIONS)}, got {population!r}"
        )
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_JUMPS:
        raise InputError("n", f"must be between 1 and {MAX_JUMPS}, got {n}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**32:
        raise InputError("seed", f"must be between 0 and 2^32 - 1, got {seed}")
    if kind not in (None, "free_fall", "hop_and_pop"):
        raise InputError("kind", f"must be 'free_fall' or 'hop_and_pop', got {kind!r}")
    rate_hz = None
    if imu_rate is not None:
        from chute.units import parse_quantity

        rate_hz = parse_quantity(imu_rate, "imu_rate", "frequency")
        lo, hi = IMU_RATE_RANGE
        if not lo <= rate_hz <= hi:
            raise InputError(
                "imu_rate", f"must be between {lo:g} Hz and {hi:g} Hz, got {rate_hz:g} Hz"
            )
    truths = write_synthetic_flysight(
        folder, seed, n=n, kind=kind, same_canopy=same_canopy, population=population,
        imu_rate=rate_hz,
    )  # fmt: skip
    return FlysightSynthResult(os.fspath(folder), tuple(truths))


def write_synthetic_flysight(
    folder: str | os.PathLike,
    seed: int,
    *,
    n: int = 1,
    kind: str | None = None,
    same_canopy: bool = False,
    population: str = "default",
    imu_rate: float | None = None,
) -> list[dict]:
    """Write ``n`` seeded jumps as FlySight 2 files with their truth; returns the truths.

    One jump goes to ``folder/TRACK.CSV``, ``folder/SENSOR.CSV`` and ``folder/truth.json``;
    several to ``folder/jump_NNN/`` with seeds ``seed, seed + 1, ...`` (each file written
    atomically). With ``same_canopy`` all jumps share the jumper and canopy drawn from ``seed``
    (weight, S, Sigma0, Sigma_f, K). ``population``: :func:`random_config`'s (``"real"``: built
    to issue 21's statistics of real openings). ``imu_rate``: the IMU's sample rate [Hz] (None:
    the default ~13 Hz; the same seed is the same physical jump at every rate). The truth's times
    are UTC POSIX seconds.
    """
    from chute.io.atomic import atomic_open
    from chute.io.flysight_write import write_fs2_sensor, write_fs2_track

    root = Path(folder)
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError("flysight", f"cannot create {str(root)!r}: {exc.strerror}") from None
    out = []
    for i in range(n):
        sub = root if n == 1 else root / f"jump_{i:03d}"
        sub.mkdir(exist_ok=True)
        cfg = random_config(seed + i, kind, seed if same_canopy else None, population)
        if imu_rate is not None:
            cfg = replace(cfg, imu_rate=float(imu_rate))
        jump = generate_jump(cfg)
        write_fs2_track(sub / "TRACK.CSV", jump.gnss, "flysight")
        write_fs2_sensor(sub / "SENSOR.CSV", jump.imu, jump.time_rows, "flysight")
        truth = {"folder": str(sub), "seed": seed + i, **asdict(jump.truth)}
        with atomic_open(sub / "truth.json", "w", "flysight") as fh:
            json.dump(truth, fh, indent=2)
        out.append(truth)
    return out
