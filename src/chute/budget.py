"""Wall-clock budgets: every single solve ends in bounded time, not only in bounded steps.

The core solvers stay pure: they take an absolute ``deadline`` [s, :func:`time.monotonic`] as a
float parameter and raise :class:`chute.errors.ModelError` when a run passes it. This module
gives the callers that deadline:

- :data:`SOLVE_SECONDS`: the budget of one single solve (:func:`chute.core.solve.solve_ipm`),
  1 s unless ``CHUTE_SOLVE_SECONDS`` says otherwise. A design inside the envelope's usual range
  solves in ~5-50 ms even on a loaded machine; a run still going after 1 s is one whose inputs
  are far out (e.g. a 1 N payload under a 150 ft^2 canopy), refused with a clear message;
- :func:`limit`: an overall deadline for a block of work (the server's request deadline); the
  solves inside it get the earlier of the two, and :func:`check` raises :class:`Expired` once it
  has passed, so that long studies stop between chunks.

The deadline lives in a :class:`contextvars.ContextVar`, so it follows a request into the worker
thread that computes it (``contextvars.copy_context``).
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import os
import time
from collections.abc import Iterator

from chute.errors import ChuteError


def _seconds_from_env(name: str, default: float) -> float:
    try:
        value = float(os.environ.get(name, default))
    except ValueError:
        return default
    return value if math.isfinite(value) and value > 0.0 else default


#: wall-clock budget of one single solve [s]
SOLVE_SECONDS: float = _seconds_from_env("CHUTE_SOLVE_SECONDS", 1.0)

_DEADLINE: contextvars.ContextVar[float | None] = contextvars.ContextVar(
    "chute_deadline", default=None
)
_CANCELLED: contextvars.ContextVar[object | None] = contextvars.ContextVar(
    "chute_cancelled", default=None
)


class Expired(ChuteError):
    """The overall deadline of a block of work (:func:`limit`) has passed, or it was cancelled."""


@contextlib.contextmanager
def limit(seconds: float | None, cancelled=None) -> Iterator[None]:
    """Run the block under an overall deadline ``seconds`` from now (None: none).

    ``cancelled`` : object with ``is_set()`` (a :class:`threading.Event`), optional; once set,
    :func:`check` raises :class:`Expired` (the server's shutdown).
    """
    when = None if seconds is None else time.monotonic() + seconds
    outer = _DEADLINE.get()
    if outer is not None and (when is None or outer < when):
        when = outer
    tok = _DEADLINE.set(when)
    tok2 = _CANCELLED.set(cancelled if cancelled is not None else _CANCELLED.get())
    try:
        yield
    finally:
        _DEADLINE.reset(tok)
        _CANCELLED.reset(tok2)


def deadline() -> float | None:
    """The overall deadline in force [s, monotonic], or None."""
    ev = _CANCELLED.get()
    if ev is not None and ev.is_set():
        return time.monotonic() - 1.0
    return _DEADLINE.get()


def solve_deadline() -> float:
    """The deadline of one single solve starting now [s, monotonic]: now + :data:`SOLVE_SECONDS`,
    or the overall deadline when that comes first."""
    own = time.monotonic() + SOLVE_SECONDS
    outer = deadline()
    return own if outer is None else min(own, outer)


def check() -> None:
    """Raise :class:`Expired` when the overall deadline has passed (or the work was cancelled)."""
    ev = _CANCELLED.get()
    if ev is not None and ev.is_set():
        raise Expired("cancelled: the server is shutting down")
    when = _DEADLINE.get()
    if when is not None and time.monotonic() > when:
        raise Expired("deadline passed: the request took too long and was abandoned")


def expired() -> bool:
    """Whether :func:`check` would raise."""
    try:
        check()
    except Expired:
        return True
    return False
