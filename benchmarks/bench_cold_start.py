"""Cold-start wall time of `chute simulate --json` beside `python -c "import scipy.integrate"`.

Both are measured in the same run, interleaved, as fresh processes; the ratio is the figure of
merit (the solve itself is ~5 ms; the rest is interpreter start-up and imports). Prints JSON.

    python benchmarks/bench_cold_start.py [--repeat N]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time


def _wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=10)
    n = ap.parse_args().repeat
    chute = [sys.executable, "-m", "chute.cli.main", "simulate", "--json"]
    scipy = [sys.executable, "-c", "import scipy.integrate"]
    _wall(chute), _wall(scipy)  # warm the OS file cache and bytecode caches
    a, b = [], []
    for _ in range(n):
        a.append(_wall(chute))
        b.append(_wall(scipy))
    med_a, med_b = statistics.median(a), statistics.median(b)
    print(
        json.dumps(
            {
                "repeat": n,
                "chute_simulate_json_s": med_a,
                "import_scipy_integrate_s": med_b,
                "ratio": med_a / med_b,
                "chute_min_s": min(a),
                "scipy_min_s": min(b),
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
