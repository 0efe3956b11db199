"""The ASGI app of ``chute serve``: the static page and the JSON routes of every tab.

Each tab is one module of :data:`TABS` exposing ``ROUTES`` (Starlette routes); its page part is
``static/js/tabs/<name>.js``. A bad input answers 400 ``{"error": {"field", "message"}}`` with the
CLI's message; a model that cannot reach its end state answers 422 the same way.

Every route runs through :mod:`chute.web.guard` (Host check, query checks, a bounded work pool
off the event loop, a deadline per request, cancellation at shutdown); the tabs' work is done
once at start in the background (:mod:`chute.web.warmup`).
"""

from __future__ import annotations

import contextlib
import importlib
import logging
import sys
from pathlib import Path

from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import FileResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from chute.errors import ChuteError, InputError
from chute.web.guard import HostAndQueryGuard, WorkPool, guarded
from chute.web.http import error_response, json_response
from chute.web.limits import Settings, limit_blas_threads

log = logging.getLogger("chute.serve")

STATIC = Path(__file__).with_name("static")

#: the tabs of the page, in order: module with ROUTES (its JS is static/js/tabs/<last part>.js)
TABS: tuple[str, ...] = (
    "chute.web.explorer",
    "chute.web.designmap",
    "chute.web.compare",
    "chute.web.dispersion",
    "chute.web.jump",
)


async def _index(request: Request) -> FileResponse:
    return FileResponse(STATIC / "index.html", media_type="text/html")


async def _favicon(request: Request) -> Response:
    return Response(status_code=204)


async def _input_error(request: Request, exc: InputError):
    return error_response(exc, 400)


async def _model_error(request: Request, exc: ChuteError):
    return json_response({"error": {"field": None, "message": str(exc)}}, 422)


def _log_line(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def create_app(settings: Settings | None = None, warm_up: bool = False) -> Starlette:
    """Build the app: ``GET /`` the page, ``/static`` its files, ``/api/...`` the tabs' routes.

    Parameters
    ----------
    settings : chute.web.limits.Settings, optional  Limits (default: loopback, 30 s deadline).
    warm_up : bool  Do each tab's work once at start in a background thread (or in the
        worker processes of its lane, with ``settings.processes``; :mod:`chute.web.warmup`;
        ``chute serve`` does), logging when ready.

    Limits this process to one BLAS thread (:func:`limit_blas_threads`). The pool is
    ``app.state.pool`` (:class:`chute.web.guard.WorkPool`); ``pool.stop()`` cancels the work
    in flight, answering 503 to each request. With ``settings.processes`` the lanes' worker
    processes start with the app's lifespan and end with it.
    """
    import asyncio

    limit_blas_threads()
    settings = settings or Settings()
    pool = WorkPool(settings)
    routes = [Route("/", _index), Route("/favicon.ico", _favicon)]
    for name in TABS:
        for r in importlib.import_module(name).ROUTES:
            methods = sorted(set(r.methods or ()) - {"HEAD"}) or None
            routes.append(Route(r.path, guarded(r.endpoint, pool), methods=methods))
    routes.append(Mount("/static", StaticFiles(directory=STATIC), name="static"))

    @contextlib.asynccontextmanager
    async def lifespan(app):
        pool.stopping = asyncio.Event()
        pool.loop = asyncio.get_running_loop()
        from chute.web import warmup

        if settings.processes:  # each lane's workers warm up its tabs; this process none
            light = warmup.LIGHT_STEPS if warm_up else ()
            heavy = tuple(k for k in warmup.STEPS if k not in light) if warm_up else ()
            pool.start({"light": light, "heavy": heavy})
            if warm_up:
                warmup.start(_log_line, pool.cancelled, (), pool.wait_ready)
        elif warm_up:
            warmup.start(_log_line, pool.cancelled)
        try:
            yield
        finally:
            pool.close()

    app = Starlette(
        routes=routes,
        exception_handlers={InputError: _input_error, ChuteError: _model_error},
        lifespan=lifespan,
    )
    app.state.pool = pool
    app.add_middleware(HostAndQueryGuard, settings=settings)
    return app
