"""Benchmark of chute.solve_batch against a SciPy solve_ivp loop measured in the same run.

Draws designs over the default sweep ranges (chute.studies.sweep.DEFAULT_RANGES) with a seed,
then measures:

- batch solves/s of ``solve_batch`` (after a warm-up call; best and median of repeats);
- solves/s of a loop of ``chute.solve_ipm`` (SciPy DOP853, default rtol 1e-11) on a few
  hundred of the same designs, and the ratio of the two;
- the errors of the batch against ``solve_ipm(rtol=1e-13)`` on a random subset: max and p99
  of the relative error of a_max, t_max and t_f, and the agreement of a_max_location;
- the first-call time of ``solve_batch`` in a fresh process with an empty numba cache (cold:
  compiles) and again with that cache filled (warm: loads the machine code).

Prints one JSON object. ``--quick`` is a small run for CI. Absolute speeds depend on what else
runs on the machine; the load average is reported with the numbers.

Usage: python benchmarks/bench_batch.py [--quick] [--n N] [--seed S]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

FIRST_CALL = (
    "import time; t = time.perf_counter(); from chute.core.batch import solve_batch; "
    "r = solve_batch(911.885, 1.08745, 39.064, 1.85806, 34.8387, 0.0786); "
    "assert r.status == 0; print(time.perf_counter() - t)"
)


def first_call_times() -> dict[str, float]:
    """First-call time of solve_batch in fresh processes: empty cache, then filled cache [s]."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = {}
        for name in ("cold_s", "warm_s"):
            run = subprocess.run(
                [sys.executable, "-c", FIRST_CALL], env=env, capture_output=True, text=True
            )
            if run.returncode != 0:
                raise RuntimeError(run.stderr.strip().splitlines()[-1])
            out[name] = float(run.stdout.strip())
    return out


def rel_err(x: np.ndarray, ref: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """|x - ref| / |ref|, or / scale where ref is 0 (a peak at t = 0)."""
    den = np.where(ref != 0.0, np.abs(ref), scale)
    return np.abs(x - ref) / den


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes for CI")
    ap.add_argument("--n", type=int, help="designs of the batch timing (default 4e6)")
    ap.add_argument("--n-scipy", type=int, help="designs of the SciPy loop (default 300)")
    ap.add_argument("--n-check", type=int, help="designs checked at rtol 1e-13 (default 3000)")
    ap.add_argument("--repeat", type=int, default=5, help="timed batch repeats (default 5)")
    ap.add_argument("--seed", type=int, default=2024)
    ap.add_argument("--no-first-call", action="store_true", help="skip the fresh-process timing")
    args = ap.parse_args(argv)
    n = args.n or (200_000 if args.quick else 4_000_000)
    n_scipy = args.n_scipy or (40 if args.quick else 300)
    n_check = args.n_check or (200 if args.quick else 3000)

    import numba

    import chute.core.batch as cb
    from chute.core.solve import IPMParameters, solve_ipm
    from chute.studies.sweep import designs, make_spec

    t0 = time.perf_counter()
    d = designs(make_spec(n=n, seed=args.seed), 0, n)
    t_gen = time.perf_counter() - t0
    cols = [d[c] for c in ("weight", "density", "v0", "sigma0", "sigma_f", "k")]

    t0 = time.perf_counter()
    cb.solve_batch(*(c[:1000] for c in cols))
    warmup = time.perf_counter() - t0
    times, cpu = [], []
    for _ in range(args.repeat):
        c0, t0 = time.process_time(), time.perf_counter()
        res = cb.solve_batch(*cols)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    best, median = min(times), float(np.median(times))

    params = [
        IPMParameters(weight=w, density=r, v0=u, k=kk, sigma0=s0, sigma_f=sf)
        for w, r, u, s0, sf, kk in zip(*(c[:n_scipy] for c in cols), strict=True)
    ]
    c0, t0 = time.process_time(), time.perf_counter()
    for p in params:
        solve_ipm(p, n_samples=2)
    t_scipy = time.perf_counter() - t0
    cpu_scipy = time.process_time() - c0

    rng = np.random.default_rng(args.seed + 1)
    idx = np.sort(rng.choice(n, size=min(n_check, n), replace=False))
    refs = []
    for i in idx:
        p = IPMParameters(
            weight=cols[0][i],
            density=cols[1][i],
            v0=cols[2][i],
            k=cols[5][i],
            sigma0=cols[3][i],
            sigma_f=cols[4][i],
        )
        s = solve_ipm(p, rtol=1e-13, n_samples=2)
        refs.append(
            (s.a_max_g, s.t_max_s, s.t_f_s, ("start", "interior", "end").index(s.a_max_location))
        )
    ref = np.array(refs)
    t_f_ref = ref[:, 2]
    e_a = rel_err(res.a_max_g[idx], ref[:, 0], np.ones(len(idx)))
    e_tm = rel_err(res.t_max_s[idx], ref[:, 1], t_f_ref)
    e_tf = rel_err(res.t_f_s[idx], ref[:, 2], t_f_ref)

    def stats(e: np.ndarray) -> dict[str, float]:
        return {
            "max": float(np.max(e)),
            "p99": float(np.percentile(e, 99)),
            "median": float(np.median(e)),
        }

    batch_rate = n / best
    scipy_rate = n_scipy / t_scipy
    out = {
        "benchmark": "chute.solve_batch vs scipy solve_ivp (chute.solve_ipm) loop",
        "quick": bool(args.quick),
        "seed": args.seed,
        "threads": numba.get_num_threads(),
        "cpu_count": os.cpu_count(),
        "load_average_1min": os.getloadavg()[0],
        "n_batch": n,
        "batch_solves_per_s": batch_rate,
        "batch_solves_per_s_median": n / median,
        "batch_seconds": times,
        "design_generation_s": t_gen,
        "warmup_call_s": warmup,
        "n_scipy": n_scipy,
        "scipy_solves_per_s": scipy_rate,
        "speedup_vs_scipy": batch_rate / scipy_rate,
        # CPU time used by this process (all threads); less sensitive than wall time to other
        # processes competing for the cores, but it includes the threads' spin-waiting
        "batch_solves_per_cpu_s": n / float(np.median(cpu)),
        "scipy_solves_per_cpu_s": n_scipy / cpu_scipy,
        "speedup_vs_scipy_cpu": (n / float(np.median(cpu))) / (n_scipy / cpu_scipy),
        "n_checked": int(len(idx)),
        "reference": "chute.solve_ipm(rtol=1e-13), DOP853 with root-found events",
        "status_ok_fraction": float(np.mean(res.status == 0)),
        "rel_err_a_max": stats(e_a),
        "rel_err_t_max": stats(e_tm),
        "rel_err_t_f": stats(e_tf),
        "a_max_location_agreement": float(np.mean(res.a_max_location[idx] == ref[:, 3])),
        "location_counts": {
            name: int(np.sum(res.a_max_location == j))
            for j, name in enumerate(("start", "interior", "end"))
        },
        "goal": {"solves_per_s": 3e6, "rel_err_a_max": 1e-7, "rel_err_t_max": 1e-6},
    }
    out["goal_met"] = {
        "speed": batch_rate >= 3e6,
        "a_max": out["rel_err_a_max"]["max"] <= 1e-7,
        "t_max": out["rel_err_t_max"]["max"] <= 1e-6,
    }
    if not args.no_first_call:
        out["first_call_fresh_process"] = first_call_times()
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
