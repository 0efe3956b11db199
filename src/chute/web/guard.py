"""What keeps ``chute serve`` safe to leave running: the Host check, request limits, a bounded
work pool off the event loop, a deadline per request, and cancellation at shutdown.

- :class:`HostAndQueryGuard` (ASGI middleware, every request): the ``Host`` header must name
  the bound host or a loopback name (``127.0.0.1``, ``localhost``, ``[::1]``) or one given with
  ``--allow-host``, else 400 (a DNS-rebinding page cannot read the answers); a query parameter
  may not repeat (400 naming it, except those listed in :data:`REPEATABLE`), and no value may
  hold a NUL, a byte-order mark or another control character; at most
  :attr:`Settings.max_params` parameters and :attr:`Settings.max_query_bytes` bytes of query.
- :func:`guarded` wraps every route's endpoint: the work runs in a :class:`WorkPool` (two
  lanes, ``light`` for the explorer's single solves and ``heavy`` for the rest: comparisons,
  maps, dispersion and uploads; in worker threads or, with :attr:`Settings.processes` as
  ``chute serve`` has it, in worker processes, the heavy lane's at a lower CPU priority:
  :mod:`chute.web.procs`), with a queue limit answering 503 JSON with ``Retry-After`` when
  full; a deadline (:attr:`Settings.request_timeout`) after which the
  request answers 504 JSON and its work is abandoned (:mod:`chute.budget` stops the solves and
  the dispersion chunks in the worker; a worker process still busy a moment later is killed
  and replaced); at shutdown every request in flight answers 503 JSON and its work is
  cancelled the same way (worker processes get SIGTERM). A multipart upload is read on the
  event loop (bounded in bytes, at most :attr:`Settings.max_uploads` at once) and parsed in
  the worker, with its part count and the size of its text fields bounded.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextvars
import logging
import math
import re
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from starlette.requests import Request
from starlette.responses import Response

from chute import budget
from chute.errors import ChuteError, InputError
from chute.web.http import json_response
from chute.web.limits import BAD_CHARS, Settings, check_text, run_async_endpoint

log = logging.getLogger("chute.serve")

#: query parameters that may repeat, per route path
REPEATABLE: dict[str, frozenset[str]] = {
    "/api/dispersion": frozenset({"limit", "rank_correlation"}),
    "/api/dispersion/view": frozenset({"limit", "rank_correlation"}),
}
#: routes whose work runs in the ``light`` lane (one solve each, the explorer's every change);
#: the rest (compare, map, scaling, dispersion, uploads) run in the ``heavy`` lane, so that a
#: long study never queues an explorer update behind it
LIGHT_PATHS: frozenset[str] = frozenset(
    {"/api/simulate", "/api/simulate.csv", "/api/explore", "/api/canopies", "/api/units"}
)


class Busy(Exception):
    """The lane's queue is full (503 with Retry-After)."""


class ShuttingDown(Exception):
    """The server is stopping (503)."""


class DeadlinePassed(Exception):
    """The request's deadline passed (504)."""


@dataclass
class _Lane:
    executor: concurrent.futures.ThreadPoolExecutor
    slots: int
    pending: int = 0
    lock: threading.Lock = field(default_factory=threading.Lock)

    def take(self) -> bool:
        with self.lock:
            if self.pending >= self.slots:
                return False
            self.pending += 1
            return True

    def release(self, _=None) -> None:
        with self.lock:
            self.pending -= 1


@dataclass
class WorkPool:
    """Two lanes of workers with bounded queues, and the server's stop switch.

    Each lane has a thread pool; with :attr:`Settings.processes`, its threads hand their work
    to the lane's worker processes, :attr:`procs` (started by :meth:`start`)."""

    settings: Settings
    lanes: dict[str, _Lane] = field(default_factory=dict)
    cancelled: threading.Event = field(default_factory=threading.Event)
    stopping: asyncio.Event | None = None
    loop: asyncio.AbstractEventLoop | None = None
    uploads: int = 0
    procs: dict[str, Any] = field(default_factory=dict)  # lane -> chute.web.procs.ProcessLane

    def __post_init__(self) -> None:
        s = self.settings
        for name, workers, queue in (
            ("light", s.light_workers, s.light_queue),
            ("heavy", s.heavy_workers, s.queue),
        ):
            ex = concurrent.futures.ThreadPoolExecutor(workers, thread_name_prefix=f"chute-{name}")
            self.lanes[name] = _Lane(ex, workers + queue)

    async def run(self, lane: str, fn: Callable[[], Any], seconds_left: float) -> Any:
        """``fn()`` in a worker of ``lane`` under the deadline ``seconds_left`` from now."""
        if self.cancelled.is_set():
            raise ShuttingDown
        ln = self.lanes[lane]
        if not ln.take():
            raise Busy
        ctx = contextvars.copy_context()

        def work():
            with budget.limit(seconds_left, cancelled=self.cancelled):
                budget.check()  # waited too long in the queue: do not start
                return fn()

        try:
            cf = ln.executor.submit(ctx.run, work)
        except RuntimeError:  # executor shut down
            ln.release()
            raise ShuttingDown from None
        cf.add_done_callback(ln.release)  # when the thread is done, not when the request is
        return await asyncio.wrap_future(cf)

    def start(self, warm: dict[str, tuple[str, ...]] | None = None) -> None:
        """Start the lanes' worker processes (with :attr:`Settings.processes`); those of lane
        ``name`` first do the warm-up steps ``warm[name]`` (:data:`chute.web.warmup.STEPS`)."""
        s = self.settings
        if not s.processes or self.procs or self.cancelled.is_set():
            return
        from chute.web.procs import ProcessLane

        warm = warm or {}
        for name, workers, nice in (
            ("light", s.light_workers, 0),
            ("heavy", s.heavy_workers, s.heavy_nice),
        ):
            self.procs[name] = ProcessLane(workers, nice, warm.get(name, ()))

    def wait_ready(self) -> tuple[dict[str, float], list[str]]:
        """Block until the worker processes have warmed up: the steps' times and failures."""
        times: dict[str, float] = {}
        failures: list[str] = []
        for lane in self.procs.values():
            more, bad = lane.wait_ready(self.cancelled)
            times.update(more)
            failures += bad
        return times, failures

    def in_process(
        self, lane: str, endpoint: Callable, scope: dict, body: bytes | None
    ) -> Callable[[], Any]:
        """The work of a request, run by a worker process of ``lane`` (in a lane thread)."""
        from chute.web import procs

        task_scope = procs.picklable_scope(scope)

        def fn():
            when = budget.deadline()
            task = (endpoint, task_scope, body, when, self.settings)
            return procs.reraise(self.procs[lane].call(task, when, self.cancelled))

        return fn

    def stop(self) -> None:
        """Cancel the work in flight and answer 503 to every request (thread- and signal-safe)."""
        self.cancelled.set()
        if self.loop is not None and self.stopping is not None and not self.loop.is_closed():
            self.loop.call_soon_threadsafe(self.stopping.set)
        for ln in self.lanes.values():
            ln.executor.shutdown(wait=False, cancel_futures=True)
        for lane in self.procs.values():
            lane.stop()

    def close(self) -> None:
        """:meth:`stop`, then wait (<= 1 s) for the worker processes to end."""
        self.stop()
        for lane in self.procs.values():
            lane.close()


def error_json(status: int, message: str, field: str | None = None, **headers: str) -> Response:
    """``{"error": {"field", "message"}}`` with ``status``."""
    r = json_response({"error": {"field": field, "message": message}}, status)
    r.headers.update(headers)
    return r


class HostAndQueryGuard:
    """ASGI middleware: the Host check and the query checks (see the module docstring)."""

    def __init__(self, app, settings: Settings) -> None:
        self.app = app
        self.settings = settings
        self.hosts = settings.allowed_hosts()

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        refusal = self._refusal(scope)
        if refusal is not None:
            return await refusal(scope, receive, send)
        return await self.app(scope, receive, send)

    def _refusal(self, scope) -> Response | None:
        host = None
        for k, v in scope.get("headers", ()):
            if k == b"host":
                if host is not None:
                    return error_json(400, "more than one Host header", "host")
                host = v.decode("latin-1")
        if host is None:
            return error_json(400, "a Host header is required", "host")
        name = host.strip().lower()
        name = name.rsplit(":", 1)[0] if re.search(r":\d+$", name) else name
        if name not in self.hosts:
            return error_json(
                400,
                f"host {name[:80]!r} is not served here (a DNS-rebinding guard); this server "
                f"answers to {sorted(self.hosts)}: start it with --allow-host NAME for another",
                "host",
            )
        raw = scope.get("query_string", b"")
        if len(raw) > self.settings.max_query_bytes:
            return error_json(
                400, f"query longer than {self.settings.max_query_bytes} bytes", "query"
            )
        try:
            return self._check_query(scope["path"], raw)
        except InputError as exc:
            return error_json(400, exc.message, exc.field)

    def _check_query(self, path: str, raw: bytes) -> None:
        from urllib.parse import parse_qsl

        if not raw:
            return None
        try:
            text = raw.decode("ascii")
            pairs = parse_qsl(text, keep_blank_values=True, errors="strict")
        except (UnicodeDecodeError, ValueError):
            raise InputError("query", "the query is not valid percent-encoded UTF-8") from None
        if len(pairs) > self.settings.max_params:
            raise InputError("query", f"more than {self.settings.max_params} parameters")
        seen: set[str] = set()
        repeatable = REPEATABLE.get(path, frozenset())
        for name, value in pairs:
            check_text(name, value, self.settings.max_field_bytes)
            if BAD_CHARS.search(name):
                raise InputError("query", "a parameter name holds a control character")
            if name in seen and name not in repeatable:
                raise InputError(name, "given more than once; give it once")
            seen.add(name)
        return None


def _lane(path: str) -> str:
    return "light" if path in LIGHT_PATHS else "heavy"


def guarded(endpoint: Callable, pool: WorkPool) -> Callable:
    """The endpoint run in the pool under the request's deadline (see the module docstring)."""
    is_async = asyncio.iscoroutinefunction(endpoint)

    async def wrapper(request: Request) -> Response:
        s = pool.settings
        start = time.monotonic()
        lane = _lane(request.url.path)
        body_task = None
        try:
            if is_async:  # an upload: read the body here (bounded), parse and analyse there
                body_task = _read_upload(request, pool)
                body = await asyncio.wait_for(body_task, s.request_timeout)
                if lane in pool.procs:
                    fn = pool.in_process(lane, endpoint, request.scope, body)
                else:
                    fn = _async_in_thread(endpoint, request, body, s)
            elif lane in pool.procs:
                fn = pool.in_process(lane, endpoint, request.scope, None)
            else:

                def fn():
                    return endpoint(request)

            left = s.request_timeout - (time.monotonic() - start)
            work = asyncio.ensure_future(pool.run(lane, fn, left))
            return await _until_done(work, left, pool)
        except Busy:
            return error_json(
                503, "the server is busy: try again in a moment", None, **{"Retry-After": "2"}
            )
        except ShuttingDown:
            return error_json(503, "the server is shutting down; the request was cancelled")
        except (DeadlinePassed, TimeoutError, budget.Expired) as exc:
            if pool.cancelled.is_set():
                return error_json(503, "the server is shutting down; the request was cancelled")
            why = "" if not isinstance(exc, budget.Expired) else f" ({exc})"
            return error_json(
                504,
                f"the request took longer than {s.request_timeout:g} s (the server's "
                f"--request-timeout) and was abandoned{why}",
            )
        except _TooLarge as exc:
            return error_json(413, str(exc), exc.field)
        except ChuteError:
            raise  # the app's handlers: 400 for InputError, 422 for ModelError
        except Exception as exc:  # a bug: one line in the log, JSON to the client, no traceback
            name = getattr(exc, "remote_name", type(exc).__name__)  # a worker process's
            log.error("internal error on %s: %s: %s", request.url.path, name, exc)
            return error_json(500, f"internal error ({name}); see the server log")

    wrapper.__name__ = getattr(endpoint, "__name__", "endpoint")
    wrapper.__doc__ = endpoint.__doc__
    return wrapper


async def _until_done(work: asyncio.Future, left: float, pool: WorkPool):
    """The work's result, or DeadlinePassed / ShuttingDown, whichever comes first."""
    stopping = pool.stopping
    waits = {work}
    stop_wait = None
    if stopping is not None:
        stop_wait = asyncio.ensure_future(stopping.wait())
        waits.add(stop_wait)
    try:
        done, _ = await asyncio.wait(waits, timeout=max(left, 0.0), return_when="FIRST_COMPLETED")
    finally:
        if stop_wait is not None:
            stop_wait.cancel()
    if work in done:
        return work.result()
    work.cancel()  # the worker stops at its next budget check (chute.budget)
    work.add_done_callback(_swallow)
    if stop_wait is not None and stop_wait in done:
        raise ShuttingDown
    raise DeadlinePassed


def _swallow(fut: asyncio.Future) -> None:
    if not fut.cancelled():
        fut.exception()  # retrieve it: no "exception was never retrieved" in the log


class _TooLarge(Exception):
    def __init__(self, message: str, field: str | None = None) -> None:
        super().__init__(message)
        self.field = field


async def _read_upload(request: Request, pool: WorkPool) -> bytes:
    s = pool.settings
    if pool.uploads >= s.max_uploads:
        raise Busy
    size = request.headers.get("content-length")
    mb = s.max_upload_bytes / 2**20
    if size is not None:
        try:
            declared = int(size)
        except ValueError:
            raise _TooLarge("bad Content-Length", "content-length") from None
        if declared > s.max_upload_bytes:
            raise _TooLarge(f"upload larger than {mb:g} MB")
    pool.uploads += 1
    try:
        body = bytearray()
        async for chunk in request.stream():
            body += chunk
            if len(body) > s.max_upload_bytes:
                raise _TooLarge(f"upload larger than {mb:g} MB")
        return bytes(body)
    finally:
        pool.uploads -= 1


def _async_in_thread(endpoint, request: Request, body: bytes, s: Settings) -> Callable[[], Any]:
    """An async endpoint run to completion on its own event loop in the worker thread, reading
    the body already received."""
    scope = request.scope
    return lambda: run_async_endpoint(endpoint, scope, body, s)


def seconds(text: str, field: str) -> float:
    """A positive number of seconds from an option's text."""
    try:
        value = float(text)
    except ValueError:
        raise InputError(field, f"expected seconds, got {text!r}") from None
    if not (math.isfinite(value) and 0.0 < value <= 3600.0):
        raise InputError(field, f"must be in (0, 3600] s, got {value:g}")
    return value
