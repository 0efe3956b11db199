"""Load and abuse of a real ``chute serve`` (issue 17): a bounded loop of mixed good, bad and
hostile requests at concurrency 20 while dispersions run. No 500, no traceback in the log, the
p99 of /api/simulate <= 1 s (over at least 20 answers), the RSS of the server and its worker
processes <= 1 GB. The figures are printed (``pytest -s``) so that they can be quoted."""

from __future__ import annotations

import collections
import random
import threading
import time

import httpx
import numpy as np
import pytest

from tests.web.serve_process import Served

pytestmark = pytest.mark.slow

DURATION = 30.0  # seconds of load (the whole test stays under ~60 s after the warm-up)
CONCURRENCY = 20
SCEN = {"altitude": "4000 ft", "v_ff": "176 ft/s", "t_ep": "1.18 s"}
DISPERSION = {
    "weight": "normal(205 lbf, 15 lbf)",
    "k": "lognormal(0.08, 0.2)",
    "n": "20000",
    "sensitivity_n": "4096",
    "human_n": "50",
    "limit": "5 g",
    **SCEN,
}
MAP = {"x": "weight", "x_range": "500 N,1400 N", "y": "v0", "y_range": "20 m/s,60 m/s"}
# the hostile payloads, built once: building a 25 MB body for every request drawn held the
# client's GIL for milliseconds each time, which its other threads' latencies then counted
MANY_PARAMS = {f"p{i}": "1" for i in range(500)}
MANY_FIELDS = {f"f{i}": "1" for i in range(2000)}
LONG_FIT = b"t [s]\n" + b"1\n" * 200_000
HUGE_BODY = b"x" * (25 << 20)


def _requests(rng: random.Random):
    """(class, method, path, kwargs) drawn from the mix."""
    w = f"{rng.uniform(120, 300):.1f} lbf"
    good = [
        ("GET", "/api/simulate", {"params": {"weight": w, **SCEN}}),
        ("GET", "/api/explore", {"params": {"weight": w, **SCEN}}),
        ("GET", "/api/compare", {"params": {"weight": w}}),
        ("GET", "/api/scaling", {"params": {"weight": w}}),
        ("GET", "/api/map", {"params": {**MAP, "n": "40"}}),
        ("GET", "/api/canopies", {}),
        ("GET", "/", {}),
        ("GET", "/static/js/plot.js", {}),
    ]
    bad = [
        ("GET", "/api/simulate", {"params": {"weight": "heavy"}}),
        ("GET", "/api/simulate", {"params": {"weight": "1e-12 N"}}),
        ("GET", "/api/simulate", {"params": {"wieght": "1 N"}}),
        ("GET", "/api/dispersion", {"params": {"n": "10", "seed": "abc"}}),
        ("GET", "/api/map", {"params": {**MAP, "x_range": "-1e6 m,1e6 m", "x": "altitude"}}),
        ("GET", "/api/compare", {"params": {"c_x": "1e308"}}),
        ("GET", "/api/simulate?weight=205%20lbf&weight=1%20lbf", {}),
    ]
    hostile = [
        ("GET", "/api/dispersion", {"params": {"n": "10", "k": "empirical(/etc/passwd, x)"}}),
        ("GET", "/api/dispersion", {"params": {"n": "10", "k": "flysight(/dev/zero)"}}),
        ("GET", "/api/simulate", {"headers": {"Host": "evil.example"}}),
        ("GET", "/api/simulate", {"params": {"weight": "205\x00 lbf"}}),
        ("GET", "/api/simulate", {"params": {"weight": "9**9**9**9 N"}}),
        ("GET", "/api/simulate", {"params": MANY_PARAMS}),
        ("GET", "/api/simulate", {"params": {"sigma_f": "1e5 m^2"}}),
        ("POST", "/api/flysight", {"data": MANY_FIELDS, "files": {}}),
        ("POST", "/api/fit", {"files": {"reference": ("r.csv", LONG_FIT)}}),
        ("POST", "/api/flysight", {"content": HUGE_BODY}),
    ]
    r = rng.random()
    cls, pool = ("good", good) if r < 0.6 else ("bad", bad) if r < 0.8 else ("hostile", hostile)
    return (cls, *rng.choice(pool))


def test_load_and_abuse():
    s = Served()
    stats = collections.Counter()
    by_class = collections.defaultdict(collections.Counter)
    sim_ms: list[float] = []
    all_ms: list[float] = []
    fivehundreds: list[str] = []
    dispersing: list[float] = []  # seconds of each dispersion answered
    rss = [s.rss_mb()]
    n_procs = 1 + len(s.children())
    stop = time.monotonic() + DURATION
    lock = threading.Lock()

    def sampler():
        while time.monotonic() < stop:
            rss.append(s.rss_mb())
            time.sleep(0.25)

    def disperser():  # dispersions back to back: the load the simulate latency is measured under
        with httpx.Client(base_url=s.url, timeout=60) as c:
            while time.monotonic() < stop:
                t = time.monotonic()
                r = c.get("/api/dispersion", params=DISPERSION)
                with lock:
                    by_class["dispersion"][r.status_code] += 1
                    if r.status_code == 200:
                        dispersing.append(time.monotonic() - t)

    def worker(seed: int):
        rng = random.Random(seed)
        with httpx.Client(base_url=s.url, timeout=60) as c:
            while time.monotonic() < stop:
                cls, method, path, kw = _requests(rng)
                t = time.monotonic()
                try:
                    r = c.request(method, path, **kw)
                    code = r.status_code
                except httpx.HTTPError as exc:
                    code = type(exc).__name__
                ms = (time.monotonic() - t) * 1e3
                with lock:
                    stats[cls] += 1
                    by_class[cls][code] += 1
                    all_ms.append(ms)
                    if path == "/api/simulate" and cls == "good" and code == 200:
                        sim_ms.append(ms)
                    if code == 500:
                        fivehundreds.append(f"{method} {path} {r.text[:200]}")

    threads = [threading.Thread(target=sampler), threading.Thread(target=disperser)]
    threads += [threading.Thread(target=worker, args=(i,)) for i in range(CONCURRENCY)]
    try:
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=DURATION + 90)
    finally:
        log = s.log()
        n_procs = max(n_procs, 1 + len(s.children()))
        s.stop()
    p50, p99 = (np.percentile(sim_ms, q) for q in (50, 99))
    a50, a99 = (np.percentile(all_ms, q) for q in (50, 99))
    print(
        f"\nabuse: {sum(stats.values())} requests in {DURATION:g} s at concurrency {CONCURRENCY} "
        f"({dict(stats)}); status by class: "
        + "; ".join(f"{k}: {dict(v)}" for k, v in sorted(by_class.items()))
        + f"\n/api/simulate (200, {len(sim_ms)}): p50 {p50:.0f} ms, p99 {p99:.0f} ms; all "
        f"requests: p50 {a50:.0f} ms, p99 {a99:.0f} ms; peak RSS {max(rss):.0f} MB (summed over "
        f"{n_procs} processes: the server and its workers); dispersions answered "
        f"{sum(dispersing):.0f} s of the {DURATION:g} s"
    )
    assert not fivehundreds, fivehundreds[:5]
    assert "Traceback" not in log, log[-3000:]
    assert by_class["dispersion"][200] >= 1
    assert max(rss) <= 1024.0  # MiB, summed over the server and its worker processes
    # issue 17's latency target, while the dispersions run
    assert len(sim_ms) >= 20, f"only {len(sim_ms)} answers of /api/simulate"
    assert p99 <= 1000.0, f"/api/simulate p99 {p99:.0f} ms over {len(sim_ms)} answers"
