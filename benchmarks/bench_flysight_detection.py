"""Accuracy of FlySight opening detection and of the same-jump fit on seeded synthetic jumps.

Usage: ``python benchmarks/bench_flysight_detection.py [--n 300] [--n-fit 40] [--out FILE]``.

Every jump is drawn by ``chute.flysight.synth.config.random_config(seed)`` (free falls
and hop-and-pops, 5/10 Hz GNSS, start-up rows, malformed timestamps, 13 Hz IMU with body motion, a
clock offset and drift and an outlying $TIME row, pilot-chute jerks, the snatch spike, the
horizontal-speed dip at line stretch, the mid-opening drag dip, line oscillation, the surge to
glide), written as FlySight 2 files, read back and analysed. Errors are against the generator's
truth. Speed is reported as a ratio: detection time per jump over the time to read its files,
both measured in this run.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path


def _speed(n: int = 20) -> dict:
    from chute.flysight.detect import detect_opening
    from chute.flysight.synth.config import random_config
    from chute.flysight.synth.generate import generate_jump
    from chute.io.flysight import read_sensor, read_track
    from chute.io.flysight_write import write_fs2_sensor, write_fs2_track

    t_read = t_detect = 0.0
    with tempfile.TemporaryDirectory() as d:
        for seed in range(n):
            j = generate_jump(random_config(10_000 + seed))
            write_fs2_track(Path(d) / "TRACK.CSV", j.gnss)
            write_fs2_sensor(Path(d) / "SENSOR.CSV", j.imu, j.time_rows)
            t0 = time.perf_counter()
            tr, imu = read_track(Path(d) / "TRACK.CSV"), read_sensor(Path(d) / "SENSOR.CSV")
            t1 = time.perf_counter()
            detect_opening(tr, imu=imu)
            t2 = time.perf_counter()
            t_read += t1 - t0
            t_detect += t2 - t1
    return {
        "read_s_per_jump": t_read / n,
        "detect_s_per_jump": t_detect / n,
        "detect_over_read": t_detect / t_read,
    }


def main() -> None:
    from chute.flysight.synth.accuracy import detection_accuracy, fit_accuracy

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=300, help="jumps for detection (default 300)")
    ap.add_argument("--n-fit", type=int, default=40, help="jumps for the fit (default 40)")
    ap.add_argument(
        "--first-seed",
        type=int,
        default=300_000,
        help="first seed (default 300000: seeds 0-299 and 100000-100299 were used while "
        "developing the detection, so the figures come from jumps it was never tuned on)",
    )
    ap.add_argument("--out", default="benchmarks/flysight_detection.json", help="JSON output")
    a = ap.parse_args()
    t0 = time.perf_counter()
    det = detection_accuracy(range(a.first_seed, a.first_seed + a.n))
    t1 = time.perf_counter()
    fit = fit_accuracy(range(a.first_seed, a.first_seed + a.n_fit)) if a.n_fit else {}
    t2 = time.perf_counter()
    out = {
        "detection": det,
        "fit": fit,
        "first_seed": a.first_seed,
        "speed": _speed(),
        "wall_s": {"detection": t1 - t0, "fit": t2 - t1},
    }
    text = json.dumps(out, indent=2, default=float)
    Path(a.out).write_text(text + "\n")
    s = det["all"]
    print(
        f"detection on {det['n']} jumps: deployment within 0.3 s {s['deployment_within_0.3_s']:.3f}"
        f", v_ff within 1.5 m/s {s['v_ff_within_1.5_m_s']:.3f}, IMU peak within 0.1 g "
        f"{s['imu_peak_within_0.1_g']:.3f}, kind {s['kind_correct']:.3f}"
    )
    if fit:
        print(
            f"fit on {fit['n']} jumps: main peak |error| median {fit['main_peak_abs_error_median']:.3f}"
            f", within 20 % {fit['main_peak_within_20pct']:.3f}, K ratio median "
            f"{fit['k_ratio_median']:.3f}"
        )
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
