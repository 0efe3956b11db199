"""Speed of one whole-opening solve relative to the two-stage model, measured in the same run.

    python benchmarks/bench_sequence.py [--repeat 50] [--out FILE.json]

Times ``chute.core.opening.solve.solve_opening`` (the Sabre 150 reference deployment with the sequence
defaults: elastic lines at 6 Hz, line stretch to 4 s of glide, RK45 at rtol 1e-6) and the existing
two-stage ``chute.core.two_stage.opening_history`` (rtol 1e-11, its default) on the same scenario,
best of ``--repeat`` interleaved runs after one warm-up each; also the rigid-line variant and a 200-solve batch
with random K (seeded), the load of a fit. The issue's target is <= 20 ms per sequence solve.
Prints one JSON document (and writes it with --out).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time

import numpy as np


def _best_interleaved(fns, repeat):
    """Best time of each function, the runs interleaved so that a change of machine load
    (other jobs on a shared machine) hits all of them alike."""
    for fn in fns:
        fn()  # warm-up
    best = [np.inf] * len(fns)
    for _ in range(repeat):
        for i, fn in enumerate(fns):
            t0 = time.perf_counter()
            fn()
            best[i] = min(best[i], time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=50)
    ap.add_argument("--n-fit", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", help="also write the JSON here")
    args = ap.parse_args()
    from chute.core.opening.solve import solve_opening
    from chute.core.two_stage import opening_history
    from chute.io.atomic import atomic_path
    from chute.opening_scenario import resolve_opening

    inputs, p, _, _ = resolve_opening()
    w = p.weight
    m = p.m_p + p.m_c

    def baseline():
        return opening_history(p.v_ff, p.t_ep, w, p.density, p.k, p.sigma0, p.sigma_f, mass=m)

    rigid = dataclasses.replace(p, line_stiffness=None)
    t_base, t_seq, t_rigid = _best_interleaved(
        (baseline, lambda: solve_opening(p), lambda: solve_opening(rigid)), args.repeat
    )
    rng = np.random.default_rng(args.seed)
    ks = p.k * rng.uniform(0.5, 2.0, args.n_fit)
    t0 = time.perf_counter()
    n_rhs = [solve_opening(dataclasses.replace(p, k=float(k))).n_rhs for k in ks]
    t_fit = (time.perf_counter() - t0) / args.n_fit
    sol = solve_opening(p)
    out = {
        "scenario": f"{inputs.canopy} reference deployment, sequence defaults",
        "baseline": "chute.core.two_stage.opening_history (two-stage, rtol 1e-11)",
        "baseline_s": t_base,
        "sequence_s": t_seq,
        "sequence_over_baseline": t_seq / t_base,
        "sequence_rigid_s": t_rigid,
        "sequence_rigid_over_baseline": t_rigid / t_base,
        "fit_batch_mean_s": t_fit,
        "fit_batch_n": args.n_fit,
        "fit_batch_mean_n_rhs": float(np.mean(n_rhs)),
        "n_rhs": sol.n_rhs,
        "simulated_s": sol.stages[-1].t_end,
        "target_s": 0.020,
        "meets_target": bool(t_seq <= 0.020),
        "repeat": args.repeat,
    }
    text = json.dumps(out, indent=2)
    print(text)
    if args.out:
        with atomic_path(args.out, "--out") as tmp:
            tmp.write_text(text + "\n")


if __name__ == "__main__":
    main()
