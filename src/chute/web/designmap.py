"""Design-map tab: routes -> :func:`chute.api.design_map` / :func:`chute.api.scaling_view`
-> ``to_dict()``.

Routes
------
``GET /api/map?x=weight&x_range=500%20N,1400%20N&y=v0&y_range=20%20m/s,60%20m/s&n=100[&z=t_f]``
    plus the scenario fields (the design around which the map is drawn) ->
    ``{"x": [...], "y": [...], "a_max_g": [[...]]}`` (or ``"t_f_s"`` with ``z=t_f``), SI axis
    values, row ``j`` of the grid at ``y[j]``; designs that fail are ``null``. Also ``design``
    (the scenario's own point and value), ``x_name``, ``y_name``, ``units``.
``GET /api/scaling?...`` the scenario -> Eq. 11's law and the exact a_max over R_p at the
    design's Z0 and Sigma_f/Sigma0, and the design's point.
"""

from __future__ import annotations

from starlette.requests import Request
from starlette.responses import Response
from starlette.routing import Route

from chute.web.http import SCENARIO_FIELDS, check_known, json_response, scenario_kwargs

#: query names of the map itself (besides the scenario's)
MAP_FIELDS = ("x", "x_range", "y", "y_range", "n", "z")


def api_map(request: Request) -> Response:
    from chute import api

    params = request.query_params
    check_known(params, SCENARIO_FIELDS + MAP_FIELDS)
    grid = {k: params[k] for k in MAP_FIELDS if k in params}
    return json_response(api.design_map(**grid, **scenario_kwargs(params)).to_dict())


def api_scaling(request: Request) -> Response:
    from chute import api

    params = request.query_params
    check_known(params, SCENARIO_FIELDS)
    return json_response(api.scaling_view(**scenario_kwargs(params)).to_dict())


ROUTES = [Route("/api/map", api_map), Route("/api/scaling", api_scaling)]
