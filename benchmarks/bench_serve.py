"""Server time of ``chute serve``'s endpoints against the bare library calls, in the same run.

    python benchmarks/bench_serve.py [--n 200] [--repeat 7]

- explorer update: ``GET /api/explore`` (what the page requests on every change: the
  ``chute simulate --json`` object and the time series) and ``GET /api/simulate``, through the
  ASGI app in process (Starlette's test client: request parsing, solve, serialization, response;
  no network), each with a different weight, against a bare ``chute.simulation.simulate`` call with the
  same inputs, and against that call plus ``to_dict()`` and the JSON serializer (the work of
  ``chute simulate --json`` after start-up, which now includes the human-factors metrics of
  ``Simulation.to_dict``). Target: <= 50 ms.
- design map: ``GET /api/map`` with n = 100 (10^4 designs) against a bare
  ``chute.solve_batch`` of the same grid. Target: <= 0.5 s.

Medians over the requests (after a warm-up that compiles the batch kernel). Prints one JSON
document.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
import warnings

import numpy as np


def _times(fn, args_list) -> list[float]:
    out = []
    for a in args_list:
        t0 = time.perf_counter()
        fn(a)
        out.append(time.perf_counter() - t0)
    return out


def _summary(ts: list[float]) -> dict:
    return {
        "median_ms": 1e3 * statistics.median(ts),
        "p95_ms": 1e3 * float(np.percentile(ts, 95)),
        "n": len(ts),
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=200, help="explorer requests")
    ap.add_argument("--repeat", type=int, default=7, help="design maps")
    args = ap.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from starlette.testclient import TestClient
    from chute.core.batch import solve_batch
    from chute.io.jsonout import dumps
    from chute.scenario import resolve_inputs
    from chute.simulation import simulate
    from chute.web.app import create_app
    from chute.web.designmap import design_grid

    load0 = os.getloadavg()[0]  # the machine is shared: a loaded one inflates every time
    client = TestClient(create_app(), base_url="http://127.0.0.1")
    scen = {"altitude": "4000 ft", "v_ff": "176 ft/s", "t_ep": "1.18 s", "canopy": "Sabre 150"}
    weights = [f"{150 + 100 * i / args.n:.3f} lbf" for i in range(args.n)]

    def explore(w):
        r = client.get("/api/explore", params={**scen, "weight": w})
        assert r.status_code == 200

    def api_simulate(w):
        r = client.get("/api/simulate", params={**scen, "weight": w})
        assert r.status_code == 200

    def bare(w):
        simulate(**scen, weight=w)

    def cli_work(w):  # what `chute simulate --json` does after start-up: solve, to_dict, dumps
        dumps(simulate(**scen, weight=w).to_dict())

    for w in weights[:5]:  # warm-up: imports, pint, catalog
        explore(w), api_simulate(w), bare(w), cli_work(w)
    t_bare = _times(bare, weights)
    t_cli = _times(cli_work, weights)
    t_explore = _times(explore, weights)
    t_sim = _times(api_simulate, weights)

    q = {**scen, "x": "weight", "x_range": "600 N,1400 N", "y": "k", "y_range": "0.02,0.3"}
    q["n"] = "100"

    def api_map(_):
        r = client.get("/api/map", params=q)
        assert r.status_code == 200 and len(r.json()["a_max_g"]) == 100

    inputs = resolve_inputs(**scen)
    xs = np.linspace(600.0, 1400.0, 100)
    ys = np.linspace(0.02, 0.3, 100)

    def bare_map(_):
        g = design_grid(inputs, {"weight": xs[None, :], "k": ys[:, None]})
        solve_batch(g["weight"], g["density"], g["v0"], g["sigma0"], g["sigma_f"], g["k"])

    api_map(None), bare_map(None)  # warm-up: numba kernel from its cache
    t_map = _times(api_map, range(args.repeat))
    t_bare_map = _times(bare_map, range(args.repeat))

    e, s, b, c = _summary(t_explore), _summary(t_sim), _summary(t_bare), _summary(t_cli)
    m, bm = _summary(t_map), _summary(t_bare_map)
    print(
        json.dumps(
            {
                "explorer_update": {
                    "api_explore": e,
                    "api_simulate": s,
                    "bare_chute_api_simulate": b,
                    "bare_simulate_to_dict_dumps": c,
                    "ratio_explore_to_bare": e["median_ms"] / b["median_ms"],
                    "ratio_simulate_to_bare": s["median_ms"] / b["median_ms"],
                    "ratio_simulate_to_cli_work": s["median_ms"] / c["median_ms"],
                    "target_ms": 50.0,
                    "meets_target": e["median_ms"] <= 50.0,
                },
                "load_average_1min_before_after": [load0, os.getloadavg()[0]],
                "cpu_count": os.cpu_count(),
                "design_map_1e4": {
                    "api_map": m,
                    "bare_solve_batch_grid": bm,
                    "ratio_api_to_bare": m["median_ms"] / bm["median_ms"],
                    "target_ms": 500.0,
                    "meets_target": m["median_ms"] <= 500.0,
                },
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
