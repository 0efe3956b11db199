"""Speed of the universal-map lookup relative to the batch solver, measured in the same run.

    /work/venv/bin/python benchmarks/bench_universal.py [--n 1000000] [--seed 1]

Draws random points over the map's declared domain (seeded), times ``universal_lookup`` (after a
warm-up that compiles the numba kernel), times the batch solver ``chute.core.batch.solve_batch``
on the equivalent dimensional designs if it exists (else a ``solve_ipm`` loop on a few hundred
designs, and says so), and measures the lookup error against ``solve_dimensionless(rtol=1e-13)``
on a random subset. Prints one JSON document.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import time

import numpy as np


def _points(rng, n):
    from chute.core import universal as U

    r_p = 10.0 ** rng.uniform(U.U_MIN, U.U_MAX, n)
    z0 = np.exp(rng.uniform(U.LZ_MIN, U.LZ_MAX, n))
    sr = 1.0 + np.exp(rng.uniform(U.LV_MIN, U.LV_MAX, n))
    return r_p, z0, sr


def _designs(r_p, z0, sr):
    """Dimensional designs with the given (R_p, Z0, sigma_ratio): W = 900 N, rho = 1, v0 = 40."""
    from chute.core.constants import G0

    w, rho, v0 = 900.0, 1.0, 40.0
    sigma0 = 2.0 * w * z0 / (rho * v0**2)
    k = r_p * 2.0 * w * G0**2 / (rho * v0**6)
    return w, rho, v0, sigma0, sigma0 * sr, k


def _best_time(fn, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--n-solver", type=int, default=200_000, help="designs for solve_batch")
    ap.add_argument("--n-check", type=int, default=500)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    from chute.core.dimensionless import solve_dimensionless
    from chute.core.solve import IPMParameters, solve_ipm
    from chute.core.universal import universal_lookup

    rng = np.random.default_rng(args.seed)
    pts = _points(rng, args.n)
    t0 = time.perf_counter()
    universal_lookup(*(p[:10] for p in pts))
    compile_s = time.perf_counter() - t0
    t_lookup = _best_time(lambda: universal_lookup(*pts))
    lookup_rate = args.n / t_lookup

    out = {"n_lookup": args.n, "lookup_per_s": lookup_rate, "lookup_compile_s": compile_s}
    if importlib.util.find_spec("chute.core.batch") is not None:
        from chute.core.batch import solve_batch

        m = args.n_solver
        w, rho, v0, s0, sf, k = _designs(*(p[:m] for p in pts))
        solve_batch(w, rho, v0, s0[:10], sf[:10], k[:10])  # warm-up / JIT
        t_b = _best_time(lambda: solve_batch(w, rho, v0, s0, sf, k), repeat=2)
        out.update(baseline="chute.core.batch.solve_batch", n_baseline=m, baseline_per_s=m / t_b)
    else:
        m = 300
        w, rho, v0, s0, sf, k = _designs(*(p[:m] for p in pts))
        t0 = time.perf_counter()
        for i in range(m):
            solve_ipm(IPMParameters(w, rho, v0, k[i], s0[i], sf[i]), n_samples=2)
        t_b = time.perf_counter() - t0
        out.update(
            baseline="chute.solve_ipm loop (solve_batch not available)",
            n_baseline=m,
            baseline_per_s=m / t_b,
        )
    out["speedup"] = lookup_rate / out["baseline_per_s"]

    c = args.n_check
    sub = [p[:c] for p in pts]
    res = universal_lookup(*sub)
    ref = [
        solve_dimensionless(a, b, s, rtol=1e-13, n_samples=2) for a, b, s in zip(*sub, strict=True)
    ]
    a = np.array([s.a_max for s in ref])
    tm = np.array([s.tau_max for s in ref])
    tf = np.array([s.tau_f for s in ref])
    same = res.a_max_location == np.array([s.a_max_location for s in ref])
    e_a = np.abs((1 + res.a_max_g) / (1 + a) - 1)
    ok_t = same & (tm > 0)
    e_t = np.abs(res.tau_max[ok_t] / tm[ok_t] - 1)
    e_f = np.abs(res.tau_f / tf - 1)
    out["error"] = {
        "n_check": c,
        "a_max_1plus_rel_max": float(e_a.max()),
        "a_max_1plus_rel_p99": float(np.quantile(e_a, 0.99)),
        "tau_max_rel_max": float(e_t.max()),
        "tau_f_rel_max": float(e_f.max()),
        "location_agreement": float(same.mean()),
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
