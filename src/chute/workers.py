"""Worker processes that die with their parent.

A process pool's workers outlive a parent that is killed (SIGKILL, the OOM killer, a closed
terminal's session): they are re-parented and keep computing, holding memory and cores.
:func:`die_with_parent` is a pool ``initializer`` that starts a watchdog thread in the worker:
every :data:`POLL_S` seconds it compares ``os.getppid()`` with the parent it started under and
ends the worker (``os._exit``) when they differ. (Linux's ``PR_SET_PDEATHSIG`` is not used: it
fires when the *thread* that forked the worker ends, which a pool's management thread may do
while the parent lives on.)

:func:`dask_client` is the Dask client of the parallel studies (sweeps, FlySight folders).
"""

from __future__ import annotations

import contextlib
import os
import threading
import time
from collections.abc import Iterator
from typing import Any

from chute.errors import InputError

#: Seconds between the watchdog's checks of the parent (a worker outlives it by at most this,
#: plus scheduling delays).
POLL_S = 0.5


def _watch(parent: int, poll: float) -> None:
    while True:
        time.sleep(poll)
        if os.getppid() != parent:
            os._exit(1)


def die_with_parent(poll: float = POLL_S) -> None:
    """Pool initializer: end this process soon after its parent dies (see the module doc)."""
    parent = os.getppid()
    threading.Thread(
        target=_watch, args=(parent, poll), name="chute-die-with-parent", daemon=True
    ).start()


@contextlib.contextmanager
def dask_client(scheduler: Any, timeout: float = 30.0) -> Iterator[Any]:
    """A ``distributed.Client`` on ``scheduler`` (an address, closed at the end) or the client
    given (left open); an unreachable scheduler is an InputError naming ``scheduler``.

    Parameters
    ----------
    scheduler : str or distributed.Client  Dask scheduler address [e.g. "tcp://host:8786"].
    timeout : float  Time to connect [s].
    """
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - distributed is a dependency
        raise InputError(
            "scheduler", "needs the 'distributed' package (pip install distributed)"
        ) from None
    own = not isinstance(scheduler, Client)
    if own:
        try:
            client = Client(scheduler, timeout=timeout)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(
                "scheduler", f"cannot connect to Dask scheduler {scheduler!r}: {exc}"
            ) from None
    else:
        client = scheduler
    try:
        yield client
    finally:
        if own:
            client.close()
