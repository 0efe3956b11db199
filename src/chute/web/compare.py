"""Methods tab: the IPM beside Pflanz, Knacke and the power-law inflation (``chute compare``).

Routes
------
``GET /api/compare?weight=205%20lbf&...[&n_fill=..&j=..&c_x=..&canopy_type=..]`` the scenario
    (``chute simulate``'s fields) and the classical and human-factors options of ``chute
    compare`` (:func:`chute.api.compare`'s keywords) -> ``chute compare --json`` (the same bytes).
``GET /api/compare/view?...`` -> ``{"result": <that object>, "series": {method: {"t_s", "a_g"}}}``
    for the overlay of a(t) (Pflanz and Knacke give a peak only, no history).
"""

from __future__ import annotations

from starlette.requests import Request
from starlette.responses import Response
from starlette.routing import Route

from chute import api
from chute.web.http import SCENARIO_FIELDS, check_known, json_response

#: query fields besides the scenario: ``chute compare``'s classical and human-factors options
#: (no measured opening here: that is the jump tab's)
COMPARE_FIELDS: tuple[str, ...] = api.COMPARE_METHOD_OPTIONS


def comparison(params):
    """:func:`chute.api.compare` of a query (no measured opening: that is the jump tab's)."""

    check_known(params, SCENARIO_FIELDS + COMPARE_FIELDS)
    return api.compare(**{k: v for k, v in params.items() if v.strip() != ""})


def api_compare(request: Request) -> Response:
    return json_response(comparison(request.query_params).to_dict())


def api_compare_view(request: Request) -> Response:
    c = comparison(request.query_params)
    series = {
        m.name: {"t_s": m.t.tolist(), "a_g": m.a_g.tolist()} for m in c.methods if m.t is not None
    }
    return json_response({"result": c.to_dict(), "series": series})


ROUTES = [Route("/api/compare", api_compare), Route("/api/compare/view", api_compare_view)]
