"""What the library face costs per call: ``chute.api.simulate`` beside the function it wraps.

``api.simulate(**kw)`` checks its keywords (unknown, missing, positional, deprecated names),
merges them onto a ``Scenario`` record and calls :func:`chute.simulation.simulate` with the same
inputs. Both are timed in the same run, interleaved, on the paper's reference deployment given
as strings with units; the ratio is the figure of merit (1.00: the face is free). Prints JSON.

    python benchmarks/bench_api.py [--repeat N]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from chute import api
from chute.simulation import simulate

KW = {
    "weight": "205 lbf",
    "altitude": "4000 ft",
    "v_ff": "176 ft/s",
    "t_ep": "1.18 s",
    "sigma0": "20 ft^2",
    "sigma_f": "375 ft^2",
    "k": 0.0786,
}


def _per_call(func, n: int) -> float:
    t0 = time.perf_counter()
    for _ in range(n):
        func(**KW)
    return (time.perf_counter() - t0) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=7, help="rounds (each: 50 calls of both)")
    n = ap.parse_args().repeat
    assert api.simulate(**KW).to_dict() == simulate(**KW).to_dict()  # the same answer
    _per_call(api.simulate, 20), _per_call(simulate, 20)  # warm: imports, caches
    a, b = [], []
    for _ in range(n):
        a.append(_per_call(api.simulate, 50))
        b.append(_per_call(simulate, 50))
    med_a, med_b = statistics.median(a), statistics.median(b)
    print(
        json.dumps(
            {
                "repeat": n,
                "calls_per_round": 50,
                "api_simulate_ms": round(med_a * 1e3, 4),
                "simulation_simulate_ms": round(med_b * 1e3, 4),
                "ratio_api_over_direct": round(med_a / med_b, 4),
            }
        )
    )


if __name__ == "__main__":
    main()
