"""Opening explorer tab: one scenario solved, its numbers, diagnostics and time series.

Routes
------
``GET /api/simulate?weight=205%20lbf&...``  ``chute simulate --json`` (same serializer).
``GET /api/simulate.csv?...``  ``chute simulate --csv FILE``'s file.
``GET /api/explore?...``  ``{"result": <the /api/simulate object>, "series": {...}}``: what the
    page draws on every change, in one request.
``GET /api/canopies``  ``chute canopies --json``.
``GET /api/units``  SI and imperial display units of each dimension and their SI factors (pint).
"""

from __future__ import annotations

import functools

from starlette.requests import Request
from starlette.responses import Response
from starlette.routing import Route

from chute.web.http import SCENARIO_FIELDS, check_known, json_response, scenario_kwargs

#: display units of the page's SI/imperial toggle, per dimension of chute.units
UNIT_SYSTEMS: dict[str, dict[str, str]] = {
    "si": {
        "force": "N",
        "length": "m",
        "density": "kg/m^3",
        "speed": "m/s",
        "time": "s",
        "area": "m^2",
    },
    "imperial": {
        "force": "lbf",
        "length": "ft",
        "density": "slug/ft^3",
        "speed": "ft/s",
        "time": "s",
        "area": "ft^2",
    },
}


def simulation(params) -> object:
    """Solve the scenario of a query with :func:`chute.api.simulate` (``chute simulate``)."""
    from chute import api

    check_known(params, SCENARIO_FIELDS + ("download",))
    return api.simulate(**scenario_kwargs(params))


def series(sim) -> dict[str, list[float]]:
    """The time series the page plots: t [s], v [m/s], a [g], Sigma [m^2]."""
    s = sim.solution
    return {
        "t_s": s.t.tolist(),
        "v_m_s": s.v.tolist(),
        "a_g": s.a_g.tolist(),
        "sigma_m2": s.sigma.tolist(),
    }


def api_simulate(request: Request) -> Response:
    sim = simulation(request.query_params)
    name = "chute-simulate.json" if request.query_params.get("download") else None
    return json_response(sim.to_dict(), download=name)


def api_simulate_csv(request: Request) -> Response:
    from chute.io.timeseries import timeseries_csv_text

    sim = simulation(request.query_params)
    headers = None
    if request.query_params.get("download"):
        headers = {"Content-Disposition": 'attachment; filename="chute-simulate.csv"'}
    return Response(timeseries_csv_text(sim.solution), headers=headers, media_type="text/csv")


def api_explore(request: Request) -> Response:
    sim = simulation(request.query_params)
    return json_response({"result": sim.to_dict(), "series": series(sim)})


@functools.cache
def canopies_json() -> bytes:
    """``chute canopies --json``'s bytes, computed once: the built-in catalog does not change
    while the server runs, and its size-law checks simulate two openings a canopy (~0.4 s of
    the light lane's CPU a request, before this was cached)."""
    from chute import api
    from chute.core.results import json_document

    return json_response(json_document(api.canopies())).body


def api_canopies(request: Request) -> Response:
    check_known(request.query_params, ())
    return Response(canopies_json(), media_type="application/json")


def api_units(request: Request) -> Response:
    from chute.units import from_si

    check_known(request.query_params, ())
    factors = {
        system: {dim: 1.0 / from_si(1.0, dim, unit) for dim, unit in units.items()}
        for system, units in UNIT_SYSTEMS.items()
    }
    return json_response({"units": UNIT_SYSTEMS, "si_per_unit": factors})


ROUTES = [
    Route("/api/simulate", api_simulate),
    Route("/api/simulate.csv", api_simulate_csv),
    Route("/api/explore", api_explore),
    Route("/api/canopies", api_canopies),
    Route("/api/units", api_units),
]
