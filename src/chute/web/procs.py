"""The lanes of ``chute serve`` in worker processes, the heavy lane's at a lower CPU priority.

Every route's work runs in a :class:`ProcessLane`'s worker processes instead of threads of
the server (:attr:`Settings.processes <chute.web.limits.Settings.processes>`): the server's
event loop then shares its GIL with no solve (with the solves in its threads, each socket
``send``/``recv`` of the loop waited up to the GIL's switch interval for a solving thread,
which made the loop late by 50-300 ms under load), and the heavy lane's workers
(comparisons, maps, dispersions with their numba threads, uploads) run at ``nice``
:attr:`Settings.heavy_nice <chute.web.limits.Settings.heavy_nice>` (default 2: 64 % of the
CPU weight of the event loop and of the light lane, the explorer's every change, which win
ties for the CPU while a long study runs; 10 starved the studies on the loaded project
machine, no dispersion ending within the 30 s of the load test; figures in docs/serve.md).

Each worker is a ``spawn`` child (no fork of a threaded server) that does its lane's tabs'
warm-up (:mod:`chute.web.warmup`), says it is ready, then runs one request at a time: the
endpoint gets a :class:`~starlette.requests.Request` rebuilt from the picklable part of the
ASGI scope (and the upload's body, already read and bounded by the server), under the
request's deadline (:mod:`chute.budget`); its :class:`~starlette.responses.Response` comes
back as status, headers and body, its :class:`~chute.errors.ChuteError` as the same class of
error (the app's 400/422 handlers, the guard's 504).

Cancellation: at the deadline the worker stops at its next budget check; one still busy
:data:`GRACE_S` later is killed and a fresh worker spawned in its place. At shutdown every
worker gets SIGTERM at once (the default action: it ends without a word). A worker ignores
SIGINT (a terminal's Ctrl-C is the server's to handle) and dies with the server however that
ends: its pipe's end-of-file when idle, :func:`chute.workers.die_with_parent` while busy.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import queue
import signal
import threading
import time
from collections.abc import Callable
from typing import Any

from chute import budget
from chute.errors import ChuteError, InputError

#: seconds a worker gets past a request's deadline to stop by itself before it is killed
GRACE_S = 1.0
#: ASGI scope keys a worker rebuilds a request from (the rest are the server's objects)
SCOPE_KEYS = (
    "type",
    "asgi",
    "http_version",
    "method",
    "scheme",
    "path",
    "raw_path",
    "root_path",
    "query_string",
    "headers",
    "server",
    "client",
)


class RemoteError(Exception):
    """An unexpected error in a worker (the guard answers 500 with one log line naming it)."""

    def __init__(self, name: str, message: str) -> None:
        super().__init__(message)
        self.remote_name = name


class WorkerGone(Exception):
    """The worker process ended while computing a request (killed or crashed)."""


def picklable_scope(scope: dict) -> dict:
    """The part of an ASGI ``scope`` a worker needs to rebuild the request."""
    out = {k: scope[k] for k in SCOPE_KEYS if k in scope}
    out["headers"] = [(bytes(k), bytes(v)) for k, v in scope.get("headers", ())]
    out["path_params"] = {}
    return out


def _settle(fut: concurrent.futures.Future, result: Any = None, exc: Exception | None = None):
    """Set ``fut``'s result (or exception) unless it is already set."""
    try:
        if exc is None:
            fut.set_result(result)
        else:
            fut.set_exception(exc)
    except concurrent.futures.InvalidStateError:
        pass


class _Worker:
    """One worker process, its pipe, and the thread reading its answers."""

    def __init__(self, ctx, nice: int, warm: tuple[str, ...]) -> None:
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(
            target=worker_main, args=(child, nice, warm), name="chute-heavy", daemon=True
        )
        self.proc.start()
        child.close()
        self.ready = threading.Event()
        self.times: dict[str, float] = {}
        self.failures: list[str] = []
        self.pending: concurrent.futures.Future | None = None
        self.alive = True
        threading.Thread(target=self._read, name="chute-heavy-reader", daemon=True).start()

    def _read(self) -> None:
        while True:
            try:
                msg = self.conn.recv()
            except (EOFError, OSError):
                break
            if msg[0] == "ready":
                self.times, self.failures = msg[1], msg[2]
                self.ready.set()
            elif msg[0] == "done" and self.pending is not None:
                _settle(self.pending, msg[1])
        self.alive = False
        self.ready.set()
        if self.pending is not None:
            _settle(self.pending, exc=WorkerGone())

    def run(self, task: tuple, deadline: float, cancelled: threading.Event) -> tuple:
        """The worker's answer to ``task``; budget.Expired when cancelled, or when the worker
        is still busy :data:`GRACE_S` after ``deadline`` (it is then killed)."""
        fut: concurrent.futures.Future = concurrent.futures.Future()
        self.pending = fut
        try:
            self.conn.send(task)
        except (OSError, ValueError):
            self.alive = False
        while True:
            if not self.alive:
                _settle(fut, exc=WorkerGone())
            try:
                return fut.result(timeout=0.05)
            except concurrent.futures.TimeoutError:
                pass
            except WorkerGone:
                if cancelled.is_set():
                    raise budget.Expired("cancelled: the server is shutting down") from None
                raise
            if cancelled.is_set():
                self.kill()
                raise budget.Expired("cancelled: the server is shutting down")
            # kill only a worker that runs the task (one still warming up takes it later and
            # refuses it at once: its deadline has passed)
            if self.ready.is_set() and time.monotonic() > deadline + GRACE_S:
                self.kill()
                raise budget.Expired("deadline passed: the request took too long and was abandoned")

    def kill(self, sig: int = signal.SIGTERM) -> None:
        """Signal the process (async-signal-safe: one ``kill``)."""
        self.alive = False
        pid = self.proc.pid
        if pid is not None:
            try:
                os.kill(pid, sig)
            except (ProcessLookupError, PermissionError):
                pass


class ProcessLane:
    """``workers`` worker processes at ``nice``, each warmed up with the steps ``warm``."""

    def __init__(self, workers: int, nice: int, warm: tuple[str, ...]) -> None:
        self.nice = nice
        self.warm = warm
        self.ctx = multiprocessing.get_context("spawn")
        self.workers: list[_Worker] = []
        self.idle: queue.Queue[_Worker] = queue.Queue()
        self.stopped = threading.Event()
        self.lock = threading.Lock()
        for _ in range(workers):
            self.idle.put(self._spawn())

    def _spawn(self) -> _Worker:
        w = _Worker(self.ctx, self.nice, self.warm)
        with self.lock:
            self.workers = [x for x in self.workers if x.alive] + [w]
        return w

    def call(self, task: tuple, deadline: float, cancelled: threading.Event) -> tuple:
        """``task`` run by the next idle worker (waits for one; budget.Expired if the server
        stops meanwhile)."""
        while True:
            try:
                w = self.idle.get(timeout=0.1)
                break
            except queue.Empty:
                if cancelled.is_set() or self.stopped.is_set():
                    raise budget.Expired("cancelled: the server is shutting down") from None
        try:
            return w.run(task, deadline, cancelled)
        finally:
            if not w.alive and not (cancelled.is_set() or self.stopped.is_set()):
                w = self._spawn()  # it warms up while the next request waits for it
            self.idle.put(w)

    def wait_ready(self, stop: threading.Event | None = None) -> tuple[dict[str, float], list]:
        """Block until every first worker has warmed up: its step times and failures."""
        times: dict[str, float] = {}
        failures: list[str] = []
        with self.lock:
            workers = list(self.workers)
        for w in workers:
            while not w.ready.wait(0.1):
                if stop is not None and stop.is_set():
                    return times, failures
            for k, v in w.times.items():
                times[k] = max(times.get(k, 0.0), v)
            failures += [f for f in w.failures if f not in failures]
        return times, failures

    def pids(self) -> list[int]:
        with self.lock:
            return [w.proc.pid for w in self.workers if w.proc.pid is not None]

    def stop(self) -> None:
        """SIGTERM to every worker (thread- and signal-safe)."""
        self.stopped.set()
        for w in list(self.workers):
            w.kill()

    def close(self, timeout: float = 1.0) -> None:
        """:meth:`stop`, then wait up to ``timeout`` for the workers to end, then SIGKILL."""
        self.stop()
        end = time.monotonic() + timeout
        for w in list(self.workers):
            w.proc.join(max(end - time.monotonic(), 0.0))
            if w.proc.is_alive():
                w.kill(signal.SIGKILL)
                w.proc.join(1.0)
            w.conn.close()


# ----------------------------------------------------------------------------- worker side


def worker_main(conn, nice: int, warm: tuple[str, ...]) -> None:
    """A worker's life: lower priority, watchdogs, warm-up, then one task after another."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if nice:
        os.nice(nice)  # first: the threads started below (numba's, the watchdog) inherit it
    from chute.web.limits import limit_blas_threads
    from chute.web.warmup import run_steps
    from chute.workers import die_with_parent

    die_with_parent()
    limit_blas_threads()
    times, failures = run_steps(warm)
    try:
        conn.send(("ready", times, failures))
        while True:
            task = conn.recv()
            conn.send(("done", _answer(*task)))
    except (EOFError, OSError):
        os._exit(0)  # the server is gone


def _answer(
    endpoint: Callable, scope: dict, body: bytes | None, deadline: float, settings
) -> tuple:
    """``endpoint``'s response to the request as ``("response", status, headers, body)``, or
    the error it raised as a picklable tuple (see :func:`reraise`)."""
    from starlette.requests import Request

    from chute.web.limits import run_async_endpoint

    try:
        with budget.limit(max(deadline - time.monotonic(), 0.0)):
            budget.check()  # waited past the deadline: do not start
            if body is None:
                resp = endpoint(Request(scope))
            else:
                resp = run_async_endpoint(endpoint, scope, body, settings)
        return ("response", resp.status_code, list(resp.raw_headers), bytes(resp.body))
    except InputError as exc:
        return ("input", exc.field, exc.message, tuple(exc.warnings))
    except budget.Expired as exc:
        return ("expired", str(exc))
    except ChuteError as exc:
        return ("chute", str(exc), tuple(exc.warnings))
    except Exception as exc:  # noqa: BLE001 - the server logs it and answers 500
        return ("error", type(exc).__name__, str(exc))


def reraise(answer: tuple) -> Any:
    """A worker's answer as the server's: a Response, or the error raised again."""
    from starlette.responses import Response

    kind = answer[0]
    if kind == "response":
        r = Response(answer[3], answer[1])
        r.raw_headers = list(answer[2])
        return r
    if kind == "input":
        exc: Exception = InputError(answer[1], answer[2])
        exc.warnings = answer[3]
    elif kind == "expired":
        exc = budget.Expired(answer[1])
    elif kind == "chute":
        exc = ChuteError(answer[1])
        exc.warnings = answer[2]
    else:
        exc = RemoteError(answer[1], answer[2])
    raise exc
