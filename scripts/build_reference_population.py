"""Regenerate src/chute/flysight/reference_population.json: the reference population of the
opening-g attribution of a single jump (chute.flysight.attribution).

One command, from the repository root::

    PYTHONPATH=src python scripts/build_reference_population.py [--n 200] [--seed 30000] [--workers 2]

It writes ``--n`` real-like synthetic jumps (one jumper, one canopy) as ``chute synth --flysight
DIR --n N --seed S --population real --same-canopy`` does, analyses the folder as ``chute
flysight DIR --json`` does, and keeps the summary of its usable jumps
(:func:`chute.flysight.attribution.usable`) on each opening-g basis: the medians of the six
factors and the percentiles 0-100 of opening g, with the IMU (``imu_raw_main_peak``) and of the
same tracks analysed without their SENSOR.CSV (``gnss_specific_force``: a GNSS-only jump is
compared with GNSS-only fits), with n, seed, generator, date and chute's commit.
"""

from __future__ import annotations

import argparse
import datetime
import json
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "src" / "chute" / "flysight" / "reference_population.json"


def _commit() -> str:
    try:
        return subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def build(n: int, seed: int, workers: int | None) -> dict:
    """The reference population's summary (module docstring)."""
    from chute import __version__
    from chute.flysight.attribution import NAMES, own_reference
    from chute.flysight.population import analyse_flysight_folder
    from chute.flysight.synth.write import synth_flysight

    with tempfile.TemporaryDirectory(prefix="chute-refpop-") as tmp:
        imu_dir, gnss_dir = Path(tmp) / "imu", Path(tmp) / "gnss"
        synth_flysight(imu_dir, seed=seed, n=n, same_canopy=True, population="real")
        gnss_dir.mkdir()
        for track in sorted(imu_dir.glob("jump_*/TRACK.CSV")):  # the track alone: GNSS only
            shutil.copyfile(track, gnss_dir / f"{track.parent.name}.CSV")
        refs = [
            own_reference(analyse_flysight_folder(d, workers=workers, progress=False).jumps)
            for d in (imu_dir, gnss_dir)
        ]
    q = np.linspace(0.0, 100.0, 101)
    medians, percentiles, counts = {}, {}, {}
    for ref in refs:
        for b, values in ref.opening_g.items():
            medians[b] = {k: ref.medians[b][k] for k in NAMES}
            percentiles[b] = np.percentile(values, q).tolist()
            counts[b] = len(values)
    generator = f"chute synth --flysight DIR --n {n} --seed {seed} --population real --same-canopy"
    return {
        "text": "reference population ({n} real-like synthetic jumps, seed " + str(seed)
        + "; not your own)",
        "generator": generator,
        "analysis": "chute flysight DIR --json (default options: the reference deployment's "
        "weight, the Sabre 150 canopy); the GNSS basis from the same tracks analysed without "
        "their SENSOR.CSV",
        "n_jumps": n,
        "n_used": max(counts.values()),
        "n_by_basis": counts,
        "seed": seed,
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d"),
        "chute_version": __version__,
        "chute_commit": _commit(),
        "used": "analysed, plausible, usable_for_prediction not false, K not at a bound",
        "medians": medians,
        "medians_units": {"v0": "m/s", "k": "-", "sigma0": "m^2", "t_ep": "s",
                          "density": "kg/m^3", "weight": "N"},
        "opening_g_percentiles": percentiles,
    }  # fmt: skip


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=200)
    p.add_argument("--seed", type=int, default=30000)
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--out", type=Path, default=OUT)
    a = p.parse_args()
    d = build(a.n, a.seed, a.workers)
    a.out.write_text(json.dumps(d, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {a.out}: {d['n_used']} of {d['n_jumps']} jumps used")


if __name__ == "__main__":
    main()
