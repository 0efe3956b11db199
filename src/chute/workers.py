"""Worker processes that die with their parent.

A process pool's workers outlive a parent that is killed (SIGKILL, the OOM killer, a closed
terminal's session): they are re-parented and keep computing, holding memory and cores.
:func:`die_with_parent` is a pool ``initializer`` that starts a watchdog thread in the worker:
every :data:`POLL_S` seconds it compares ``os.getppid()`` with the parent it started under and
ends the worker (``os._exit``) when they differ. (Linux's ``PR_SET_PDEATHSIG`` is not used: it
fires when the *thread* that forked the worker ends, which a pool's management thread may do
while the parent lives on.)
"""

from __future__ import annotations

import os
import threading
import time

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
