"""Benchmark of chute dispersion and chute design against bare solve_batch in the same run.

Scenario: the reference canopy with W ~ normal(205 lbf, 15 lbf), v_ff ~ uniform(150, 190 ft/s),
K ~ lognormal(0.0786, 0.3), altitude ~ uniform(0, 12000 ft) (density from the ISA per sample).

- throughput: the full dispersion (uniform numbers, inverse CDFs, ISA density, Eq. 8, the
  batch solver with its distance series for the altitude loss, counts and histograms) against
  bare ``solve_batch`` (no distance) on the same designs (the same SI arrays, generated outside
  the timer), chunk by chunk with the same chunk size; also against ``solve_batch(...,
  distance=True)``, the bare solve of the same outputs, and the dispersion without the altitude
  loss. Repeats alternate and the best of each is kept (the machine is shared). Issue 10's
  target: ratio >= 0.8. Sobol' indices and the human-factors subsample are fixed-size extras,
  off in these runs and timed apart.
- human: wall time of the human-factors block (the first 500 samples through solve_ipm and
  model_opening_human), per sample and against the 4e6-sample dispersion.
- 1e7 samples: wall time of a 10^7-sample dispersion (binned percentiles), sensitivity off.
- design: wall time of ``p99(a_max) <= 5 g`` over v_ff with a 10^5-sample dispersion per
  evaluation, and the number of evaluations (<= 40).

Prints one JSON object (the load average is reported with the numbers) and writes it to
``--out`` (default benchmarks/dispersion.json; ``--out -`` only prints).

Usage: python benchmarks/bench_dispersion.py [--quick] [--n N] [--n-big N] [--repeat R] [--out F]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time

import numpy as np

SCENARIO = {
    "weight": "normal(205 lbf, 15 lbf)",
    "v_ff": "uniform(150 ft/s, 190 ft/s)",
    "k": "lognormal(0.0786, 0.3)",
    "altitude": "uniform(0 ft, 12000 ft)",
}


def main() -> None:
    from chute.core.batch import solve_batch
    from chute.studies.dispersion import run as dp
    from chute.studies.dispersion.design import design, parse_target
    from chute.studies.dispersion.human import human_summary
    from chute.studies.dispersion.inputs import spec_from_scenario
    from chute.studies.sweep import chunk_bounds

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes for CI")
    ap.add_argument("--n", type=int, help="samples of the throughput comparison (default 4e6)")
    ap.add_argument("--n-big", type=int, help="samples of the big run (default 1e7)")
    ap.add_argument("--n-design", type=int, help="samples per design evaluation (default 1e5)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--chunk-size", type=int, default=dp.DEFAULT_CHUNK)
    ap.add_argument("--out", default="benchmarks/dispersion.json", help="JSON output ('-': none)")
    args = ap.parse_args()
    n = args.n or (200_000 if args.quick else 4_000_000)
    n_big = args.n_big or (1_000_000 if args.quick else 10_000_000)
    n_design = args.n_design or (10_000 if args.quick else 100_000)
    chunk = args.chunk_size

    spec = spec_from_scenario(SCENARIO, n=n, seed=1, limits=["5 g"])
    dp.run_dispersion(dp.make_spec(spec.nominal, dict(spec.dists), n=20_000), sensitivity_n=0)
    human_n = 50 if args.quick else 500
    t0 = time.perf_counter()
    human = human_summary(spec, human_n)
    human_s = time.perf_counter() - t0
    solve_batch(912.0, 1.1, 39.0, 1.86, 34.8, 0.0786)  # warm-up: load the compiled kernels

    inputs = [dp.scenario_arrays(spec, dp.uniforms(spec, a, b)) for a, b in chunk_bounds(n, chunk)]
    no_loss = dataclasses.replace(spec, altitude_loss=False)
    bare, bare_d, full, lean = [], [], [], []
    for _ in range(args.repeat):
        for distance, times in ((False, bare), (True, bare_d)):
            t0 = time.perf_counter()
            for x in inputs:
                solve_batch(
                    *(x[k] for k in ("weight", "density", "v0", "sigma0", "sigma_f", "k")),
                    distance=distance,
                )
            times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        dp.run_dispersion(spec, chunk_size=chunk, sensitivity_n=0, human_n=0)
        full.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        dp.run_dispersion(no_loss, chunk_size=chunk, sensitivity_n=0, human_n=0)
        lean.append(time.perf_counter() - t0)
    del inputs

    big = dp.make_spec(spec.nominal, dict(spec.dists), n=n_big, seed=1, limits_g=(5.0,))
    t0 = time.perf_counter()
    res_big = dp.run_dispersion(big, chunk_size=chunk, sensitivity_n=0, human_n=0)
    big_s = time.perf_counter() - t0

    dspec = spec_from_scenario(
        {k: v for k, v in SCENARIO.items() if k != "v_ff"}, n=n_design, seed=0
    )
    t0 = time.perf_counter()
    ans = design(dspec, "v_ff", 36.0, 70.0, parse_target("p99(a_max) <= 5 g"))
    design_s = time.perf_counter() - t0

    out = {
        "scenario": SCENARIO,
        "chunk_size": chunk,
        "throughput": {
            "n": n,
            "bare_solve_batch_s": min(bare),
            "dispersion_s": min(full),
            "bare_samples_per_s": n / min(bare),
            "dispersion_samples_per_s": n / min(full),
            "ratio": min(bare) / min(full),
            "bare_solve_batch_distance_s": min(bare_d),
            "ratio_vs_solve_batch_with_distance": min(bare_d) / min(full),
            "dispersion_no_altitude_loss_s": min(lean),
            "ratio_no_altitude_loss": min(bare) / min(lean),
            "all_bare_s": bare,
            "all_bare_distance_s": bare_d,
            "all_dispersion_s": full,
            "all_dispersion_no_altitude_loss_s": lean,
        },
        "human": {
            "samples": human_n,
            "seconds": human_s,
            "ms_per_sample": 1e3 * human_s / human_n,
            "vs_dispersion_time": human_s / min(full),
            "peak_g_p99": human["peak_g"]["99"],
            "dri_p99": human["dri"]["99"],
        },
        "big_run": {
            "n": n_big,
            "seconds": big_s,
            "samples_per_s": n_big / big_s,
            "percentile_method": res_big.percentile_method,
            "a_max_p99_g": res_big.percentiles["a_max_g"]["99"],
        },
        "design": {
            "n_per_evaluation": n_design,
            "target": "p99(a_max) <= 5 g",
            "variable": "v_ff",
            "value_si": ans.value_si,
            "evaluations": ans.evaluations,
            "seconds": design_s,
        },
        "goal": {
            "throughput_ratio_min": 0.8,
            "big_run_s_max": 10.0,
            "design_s": "seconds, not minutes",
            "met": bool(min(bare) / min(full) >= 0.8 and big_s < 10.0),
        },
        "cpu_count": os.cpu_count(),
        "load_average": list(os.getloadavg()),
        "numpy": np.__version__,
    }
    text = json.dumps(out, indent=2)
    print(text)
    if args.out != "-":
        from chute.io.atomic import atomic_open

        with atomic_open(args.out, "w", field="--out") as fh:
            fh.write(text + "\n")


if __name__ == "__main__":
    main()
