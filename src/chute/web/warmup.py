"""Warm-up of ``chute serve``: each tab's work done once at start, in the background, so that
the first request of every tab answers in its usual time (no numba compilation, no first import
of SciPy, pandas or matplotlib inside a request).

The numba kernels are compiled with ``cache=True``: on a warm disk cache this loads the machine
code (seconds); on a cold one (a fresh clone) it compiles it once and stores it. The log says
when the server is ready. With the lanes in worker processes (:mod:`chute.web.procs`), each
worker does its lane's steps (the light lane's: :data:`LIGHT_STEPS`) and the ready line waits
for all of them.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

#: the page's defaults (the paper's Sabre 150 reference deployment)
_SCENARIO = {"canopy": "Sabre 150", "altitude": "4000 ft", "v_ff": "176 ft/s", "t_ep": "1.18 s"}


def _explorer() -> None:
    from chute import api
    from chute.io.timeseries import timeseries_csv_text
    from chute.web.explorer import canopies_json

    sim = api.simulate(**_SCENARIO)
    sim.to_dict()
    timeseries_csv_text(sim.solution)
    canopies_json()  # computed once, then served from memory


def _designmap() -> None:
    from chute import api

    api.design_map(
        x="weight", x_range="500 N,1400 N", y="v0", y_range="20 m/s,60 m/s", n=4, **_SCENARIO
    ).to_dict()
    api.design_map(
        x="altitude", x_range="0 m,3000 m", y="k", y_range="0.05,0.1", n=3, z="t_f", **_SCENARIO
    ).to_dict()
    api.scaling_view(**_SCENARIO).to_dict()


def _compare() -> None:
    from chute import api

    api.compare(**_SCENARIO).to_dict()


def _dispersion() -> None:
    import matplotlib

    matplotlib.use("Agg")
    from chute import api

    res = api.dispersion(
        weight="normal(205 lbf, 15 lbf)",
        k="lognormal(0.08, 0.2)",
        n=256,
        sensitivity_n=64,
        human_n=2,
        limit=["5 g"],
        progress=False,
        **{k: v for k, v in _SCENARIO.items() if k != "canopy"},
    )
    res.to_dict()
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory(prefix="chute-warmup-") as tmp:
        res.save(Path(tmp) / "warmup.png")


def _jump() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import chute.flysight.report  # noqa: F401
    import chute.plotting.flysight  # noqa: F401
    import chute.plotting.jump  # noqa: F401


#: tab -> its warm-up
STEPS: dict[str, Callable[[], None]] = {
    "explorer": _explorer,
    "designmap": _designmap,
    "compare": _compare,
    "dispersion": _dispersion,
    "jump": _jump,
}


#: the steps of the tabs whose work runs in the light lane (in the server's own process)
LIGHT_STEPS: tuple[str, ...] = ("explorer",)


def run_steps(names, stop: threading.Event | None = None) -> tuple[dict[str, float], list[str]]:
    """The warm-up steps ``names`` (keys of :data:`STEPS`) once each: the seconds each took,
    and a line for each that failed (skipped: the request will say why)."""
    times: dict[str, float] = {}
    failures: list[str] = []
    for name in names:
        if stop is not None and stop.is_set():
            break
        t = time.monotonic()
        try:
            STEPS[name]()
        except Exception as exc:  # noqa: BLE001 - a warm-up failure must not stop the server
            failures.append(f"chute serve: warm-up of {name} failed: {type(exc).__name__}: {exc}")
        times[name] = time.monotonic() - t
    return times, failures


def warm_up(
    log: Callable[[str], None],
    stop: threading.Event | None = None,
    names=tuple(STEPS),
    elsewhere: Callable[[], tuple[dict[str, float], list[str]]] | None = None,
) -> dict[str, float]:
    """Run the warm-up steps ``names`` once (every tab's by default); ``elsewhere``, if given,
    waits for the steps done in other processes (the heavy lane's workers) and gives their
    times and failures. ``log`` gets a line per failure and the ready line. Returns the
    seconds each step took."""
    t0 = time.monotonic()
    times, failures = run_steps(names, stop)
    if elsewhere is not None:
        more, bad = elsewhere()
        times.update(more)
        failures += bad
    for line in failures:
        log(line)
    if stop is not None and stop.is_set():
        return times
    done = ", ".join(f"{k} {times[k]:.1f} s" for k in STEPS if k in times)
    log(f"chute serve: ready (warm-up {time.monotonic() - t0:.1f} s: {done})")
    return times


def start(
    log: Callable[[str], None],
    stop: threading.Event | None = None,
    names=tuple(STEPS),
    elsewhere: Callable[[], tuple[dict[str, float], list[str]]] | None = None,
) -> threading.Thread:
    """:func:`warm_up` in a daemon thread."""
    th = threading.Thread(
        target=warm_up, args=(log, stop, names, elsewhere), name="chute-warmup", daemon=True
    )
    th.start()
    return th
