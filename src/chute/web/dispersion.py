"""Dispersion tab: a Monte Carlo of the scenario with distributions (``chute dispersion``).

Routes
------
``GET /api/dispersion?weight=normal(205%20lbf,%2015%20lbf)&...&n=10000&seed=1&limit=5%20g``
    (the scenario fields may hold distributions; ``limit`` may repeat) -> ``chute dispersion
    --json`` (the same bytes).
``GET /api/dispersion/view?...`` -> ``{"result": <that object>, "result_json": <its text>,
    "plot_png": <data URI>, "figure": {"a_max_hist": {"edges_g", "counts"} or null}}``: the CLI's
    ``--plot`` figure (histogram, exceedance, sensitivity), and the a_max histogram it is drawn
    from, for the page's own SVG figure.

``POST /api/dispersion`` (and ``/view``) take the same fields as a multipart form, with the
files that ``empirical(NAME, COLUMN)`` and ``flysight(NAME)`` name as ``file`` parts (NAME is the
uploaded file's name): a request never reads the server's files (a GET naming a file is refused
with 400 naming the field).

Sample counts are capped (:data:`MAX_SAMPLES`) so that one request cannot hold the server.
"""

from __future__ import annotations

import base64
import re
import tempfile
from collections.abc import Mapping
from pathlib import Path

from starlette.requests import Request
from starlette.responses import Response
from starlette.routing import Route

from chute import api
from chute.errors import InputError
from chute.io.files import Uploads
from chute.io.jsonout import dumps
from chute.web.http import check_known, json_response

#: query fields of the scenario (the keywords of chute.api.dispersion's scenario)
SCENARIO_FIELDS: tuple[str, ...] = api.SCENARIO_KEYWORDS
#: query fields besides the scenario
DISPERSION_FIELDS: tuple[str, ...] = (
    "n",
    "seed",
    "limit",
    "rank_correlation",
    "sensitivity_n",
    "human_n",
    "no_altitude_loss",
)
#: the largest ``n`` and ``sensitivity_n`` a request may ask for (the CLI has no cap)
MAX_SAMPLES = 200_000
#: the largest ``human_n`` (single solves, ~10 ms each) a request may ask for
MAX_HUMAN = 500


def _integer(name: str, text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise InputError(name, f"must be an integer, got {text!r}") from None


def dispersion(request: Request):
    """:func:`chute.api.dispersion` of a query (no progress bar, no Dask)."""
    return dispersion_of(request.query_params)


def dispersion_of(q, uploads: Mapping[str, bytes] | None = None):
    """:func:`chute.api.dispersion` of query or form fields ``q`` (``get``, ``getlist``); the
    distribution forms that name a file read only ``uploads`` (the file source
    :class:`chute.io.files.Uploads`: never the server's disk)."""
    check_known(q, SCENARIO_FIELDS + DISPERSION_FIELDS)
    kwargs: dict = {k: q[k] for k in SCENARIO_FIELDS if k in q and q[k].strip()}
    for name in ("n", "seed", "sensitivity_n", "human_n"):
        if q.get(name, "").strip():
            kwargs[name] = _integer(name, q[name])
    for name in ("n", "sensitivity_n"):
        if name in kwargs and not 0 <= kwargs[name] <= MAX_SAMPLES:
            raise InputError(name, f"must be 0-{MAX_SAMPLES} here (the CLI takes more)")
    if "human_n" in kwargs and not 0 <= kwargs["human_n"] <= MAX_HUMAN:
        raise InputError("human_n", f"must be 0-{MAX_HUMAN} here (the CLI takes more)")
    kwargs["limit"] = [v for v in q.getlist("limit") if v.strip()]
    rc = [v for v in q.getlist("rank_correlation") if v.strip()]
    if rc:
        kwargs["rank_correlation"] = rc
    if q.get("no_altitude_loss", "").lower() in ("1", "true", "yes"):
        kwargs["altitude_loss"] = False
    # chunks of 2^15 samples: the request deadline (chute.budget) is checked between them
    return api.dispersion(
        **kwargs, progress=False, chunk_size=1 << 15, files=Uploads(uploads or {})
    )


class _Form(dict):
    """Form fields with the query's ``getlist``."""

    def getlist(self, name: str) -> list[str]:
        return [self[name]] if name in self else []


async def _posted(request: Request):
    """The multipart form of ``POST /api/dispersion``: fields as the query's, files by name."""
    from chute.web.jump import read_form

    files, fields = await read_form(request, "file")
    uploads: dict[str, bytes] = {}
    for name, items in files.items():
        if name != "file":
            raise InputError(name, "send the sample files as 'file' parts")
        for filename, data in items:
            uploads[re.split(r"[\\/]", filename)[-1]] = data
    return dispersion_of(_Form(fields), uploads)


async def api_dispersion_post(request: Request) -> Response:
    return json_response((await _posted(request)).to_dict())


async def api_dispersion_view_post(request: Request) -> Response:
    return _view(await _posted(request))


def api_dispersion(request: Request) -> Response:
    return json_response(dispersion(request).to_dict())


def api_dispersion_view(request: Request) -> Response:
    return _view(dispersion(request))


def _view(res) -> Response:
    with tempfile.TemporaryDirectory(prefix="chute-serve-") as tmp:
        image = Path(tmp) / "dispersion.png"
        res.save(image)
        uri = "data:image/png;base64," + base64.b64encode(image.read_bytes()).decode("ascii")
    out = res.to_dict()
    return json_response(
        {"result": out, "result_json": dumps(out), "plot_png": uri, "figure": figure_data(res)}
    )


def figure_data(res) -> dict:
    """What the page draws beside the JSON: ``{"a_max_hist": {"edges_g": [...] [g], "counts":
    [...]}}`` (the bins of ``chute dispersion --plot``), or ``None`` for no solved sample."""
    hist = (res.values or {}).get("a_max_hist")
    if hist is None:
        return {"a_max_hist": None}
    edges, counts = hist
    return {
        "a_max_hist": {
            "edges_g": [float(e) for e in edges],
            "counts": [int(c) for c in counts],
        }
    }


ROUTES = [
    Route("/api/dispersion", api_dispersion, methods=["GET"]),
    Route("/api/dispersion", api_dispersion_post, methods=["POST"]),
    Route("/api/dispersion/view", api_dispersion_view, methods=["GET"]),
    Route("/api/dispersion/view", api_dispersion_view_post, methods=["POST"]),
]
