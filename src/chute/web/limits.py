"""The limits of one ``chute serve`` and the checks below the guard that both the server and its
worker processes apply: :class:`Settings`, the text of a query or form value
(:func:`check_text`), a multipart form (:func:`check_multipart`), an async endpoint run on a
body already received (:func:`run_async_endpoint`) and one BLAS thread a process
(:func:`limit_blas_threads`).

The web's modules import in one direction: :mod:`chute.web.http` and this module at the bottom,
then :mod:`chute.web.procs` (the worker processes), :mod:`chute.web.guard` (the pool and the
middleware), and :mod:`chute.web.app` at the top.
"""

from __future__ import annotations

import asyncio
import re
from dataclasses import dataclass

from starlette.requests import Request
from starlette.responses import Response

from chute.errors import InputError

#: names every server answers to, whatever its --host (loopback)
LOOPBACK_NAMES: tuple[str, ...] = ("127.0.0.1", "localhost", "[::1]")
#: what no query or form value (nor a query name) may hold: control characters, a NUL, a BOM
BAD_CHARS = re.compile(r"[\x00-\x08\x0b-\x1f\x7f\ufeff\ufffe]")


@dataclass(frozen=True)
class Settings:
    """Limits of one ``chute serve``.

    Attributes
    ----------
    host : str  The bound host (allowed in the Host header unless it is a wildcard address).
    allow_hosts : tuple of str  More names allowed in the Host header (``--allow-host``).
    request_timeout : float  Deadline of a request [s]; then 504 and the work is abandoned.
    light_workers, heavy_workers : int  Workers of each lane (threads, or processes with
        ``processes``).
    processes : bool  Run both lanes in worker processes (:mod:`chute.web.procs`), started
        with the app's lifespan, instead of threads of the server: the event loop then shares
        its GIL with no solve (``chute serve`` does; the default keeps an in-process app,
        e.g. a test client's, in one process).
    heavy_nice : int  Niceness added to the heavy lane's worker processes: the event loop and
        the explorer's requests win the CPU over a long study (2: 64 % of their weight).
    queue : int  Requests that may wait in the heavy lane beyond its workers; more answer 503.
    light_queue : int  The same for the light lane: none by default, since an explorer update
        that waits behind others is stale by the time it runs (the page sends the next one),
        and a far-out design may hold a worker for the whole 1 s solve budget: the light
        lane's three workers take as many requests as two workers and a queue of one did,
        and none of them waits.
    max_uploads : int  Uploads read at once; more answer 503.
    max_upload_bytes : int  Largest request body [bytes].
    max_parts : int  Largest number of parts of a multipart form.
    max_field_bytes : int  Largest text field of a form or value of a query [bytes].
    max_params : int  Largest number of query parameters.
    max_query_bytes : int  Longest query string [bytes].
    """

    host: str = "127.0.0.1"
    allow_hosts: tuple[str, ...] = ()
    request_timeout: float = 30.0
    light_workers: int = 3
    heavy_workers: int = 1
    processes: bool = False
    heavy_nice: int = 2
    queue: int = 4
    light_queue: int = 0
    max_uploads: int = 2
    max_upload_bytes: int = 20 * 1024 * 1024
    max_parts: int = 64
    max_field_bytes: int = 16 * 1024
    max_params: int = 64
    max_query_bytes: int = 16 * 1024

    def allowed_hosts(self) -> frozenset[str]:
        """Lower-case names (``[..]`` around IPv6) accepted in the Host header."""
        names = set(LOOPBACK_NAMES)
        own = self.host.strip("[]").lower()
        if own not in ("0.0.0.0", "::", ""):
            names.add(f"[{own}]" if ":" in own else own)
        for h in self.allow_hosts:
            h = h.strip().lower()
            names.add(f"[{h.strip('[]')}]" if ":" in h.strip("[]") else h)
        return frozenset(names)


def check_text(name: str, value: str, max_bytes: int) -> None:
    """Refuse a form or query value holding a NUL, a byte-order mark or a control character,
    or longer than ``max_bytes``."""
    if len(value) > max_bytes:
        raise InputError(name, f"value longer than {max_bytes} bytes")
    m = BAD_CHARS.search(value)
    if m:
        what = {"\x00": "a NUL byte", "\ufeff": "a byte-order mark"}.get(m.group(), "")
        raise InputError(name, f"the value holds {what or f'the control character {m.group()!r}'}")


def check_multipart(content_type: str, body: bytes, s: Settings) -> None:
    """Refuse a multipart form with too many parts, or a text field too long or holding a NUL
    or a byte-order mark (the files themselves are the parsers' business)."""
    m = re.search(r'boundary="?([^";]+)"?', content_type)
    if not content_type.startswith("multipart/form-data") or m is None:
        return None  # the endpoint says what it expects
    delim = b"--" + m.group(1).encode("latin-1")
    if body.count(delim) - 1 > s.max_parts:
        raise InputError("form", f"more than {s.max_parts} parts in the form")
    for part in body.split(delim)[1:]:
        head, sep, value = part.partition(b"\r\n\r\n")
        if not sep:
            continue
        head_text = head.decode("latin-1")
        if "filename=" in head_text:
            continue
        nm = re.search(r'name="([^"]*)"', head_text)
        name = nm.group(1) if nm else "form"
        value = value[:-2] if value.endswith(b"\r\n") else value
        if value.startswith(b"\xef\xbb\xbf"):
            raise InputError(name, "the value holds a byte-order mark")
        text = value.decode("utf-8", "replace")
        check_text(name, text, s.max_field_bytes)
    return None


def run_async_endpoint(endpoint, scope: dict, body: bytes, s: Settings) -> Response:
    """An async endpoint run to completion on its own event loop (in a worker thread or
    process), its request's body ``body`` already received: the multipart checks first."""
    content_type = ""
    for k, v in scope.get("headers", ()):
        if k == b"content-type":
            content_type = v.decode("latin-1")
    check_multipart(content_type, body, s)
    sent = False

    async def receive():
        nonlocal sent
        if sent:
            return {"type": "http.disconnect"}
        sent = True
        return {"type": "http.request", "body": body, "more_body": False}

    return asyncio.run(endpoint(Request(scope, receive)))


def limit_blas_threads() -> None:
    """One BLAS thread for this process: the server's work is many small solves, and OpenBLAS's
    thread pool makes e.g. the 4x4 ``expm`` of the human-factors DRI ~200x slower (2.3 ms instead
    of 11 us measured on the project's 2-core machine under load), which dominated an explorer
    update."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1, user_api="blas")
