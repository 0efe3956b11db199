"""Warm-up of ``chute serve``: each tab's work done once at start, in the background, so that
the first request of every tab answers in its usual time (no numba compilation, no first import
of SciPy, pandas or matplotlib inside a request).

The numba kernels are compiled with ``cache=True``: on a warm disk cache this loads the machine
code (seconds); on a cold one (a fresh clone) it compiles it once and stores it. The log says
when the server is ready.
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

    sim = api.simulate(**_SCENARIO)
    sim.to_dict()
    timeseries_csv_text(sim.solution)
    api.canopies().to_dict()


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
        res.save_figure(Path(tmp) / "warmup.png")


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


def warm_up(log: Callable[[str], None], stop: threading.Event | None = None) -> dict[str, float]:
    """Run every tab's warm-up once; ``log`` gets one line a tab and the ready line. Returns the
    seconds each took. A step that fails is logged and skipped (the request will say why)."""
    times: dict[str, float] = {}
    t0 = time.monotonic()
    for name, step in STEPS.items():
        if stop is not None and stop.is_set():
            return times
        t = time.monotonic()
        try:
            step()
        except Exception as exc:  # noqa: BLE001 - a warm-up failure must not stop the server
            log(f"chute serve: warm-up of {name} failed: {type(exc).__name__}: {exc}")
        times[name] = time.monotonic() - t
    done = ", ".join(f"{k} {v:.1f} s" for k, v in times.items())
    log(f"chute serve: ready (warm-up {time.monotonic() - t0:.1f} s: {done})")
    return times


def start(log: Callable[[str], None], stop: threading.Event | None = None) -> threading.Thread:
    """:func:`warm_up` in a daemon thread."""
    th = threading.Thread(target=warm_up, args=(log, stop), name="chute-warmup", daemon=True)
    th.start()
    return th
