"""Cost of the human-factors block (chute.methods.human) against the IPM solve it describes.

    python benchmarks/bench_human.py [--repeat N]

Prints one JSON object: best wall times of ``solve_ipm`` on the reference deployment (the
baseline, measured in the same run), of ``Simulation.human()`` (early pressurization prepended,
DRI, onset filter, opening time) and of ``chute.studies.compare.compare`` (four methods and the
equivalent-constant root finding), and their ratios to the baseline. Compare ratios, not
absolute times, across runs.
"""

from __future__ import annotations

import argparse
import json
import time


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args()
    from chute.core.solve import solve_ipm
    from chute.scenario import resolve_inputs
    from chute.simulation import diagnose
    from chute.studies.compare import compare

    inputs = resolve_inputs()
    sim = diagnose(inputs, solve_ipm(inputs.params))
    sim.human()  # warm-up (imports)
    compare(inputs)
    t_solve = _best(lambda: solve_ipm(inputs.params), args.repeat)
    t_human = _best(sim.human, args.repeat)
    t_compare = _best(lambda: compare(inputs), max(3, args.repeat // 5))
    print(
        json.dumps(
            {
                "solve_ipm_s": t_solve,
                "human_s": t_human,
                "compare_s": t_compare,
                "human_over_solve": t_human / t_solve,
                "compare_over_solve": t_compare / t_solve,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
