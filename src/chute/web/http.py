"""Request parsing and JSON responses shared by the tabs of ``chute serve``.

Every JSON body is printed by :func:`chute.io.jsonout.dumps`, the serializer of the CLI's
``--json``, so a page, a script and a shell see the same bytes.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from starlette.responses import Response

from chute.api import SCENARIO_KEYWORDS
from chute.errors import InputError
from chute.io.jsonout import dumps

#: query names of the scenario: the scenario keywords of :mod:`chute.api` (``chute simulate``'s
#: options with underscores for dashes)
SCENARIO_FIELDS: tuple[str, ...] = SCENARIO_KEYWORDS


def json_response(obj: Any, status_code: int = 200, download: str | None = None) -> Response:
    """``obj`` as the CLI prints it with ``--json``; ``download`` names an attachment."""
    headers = {"Content-Disposition": f'attachment; filename="{download}"'} if download else None
    return Response(dumps(obj), status_code, headers=headers, media_type="application/json")


def error_response(exc: InputError, status_code: int = 400) -> Response:
    """``{"error": {"field": ..., "message": ...}}`` for a bad input (the CLI's one-line text)."""
    return json_response({"error": {"field": exc.field, "message": exc.message}}, status_code)


def check_known(params: Mapping[str, str], allowed: Iterable[str]) -> None:
    """Refuse a query parameter the endpoint does not know (a typo must not pass silently)."""
    allowed = set(allowed)
    for name in params:
        if name not in allowed:
            raise InputError(name, f"unknown parameter; expected one of {sorted(allowed)}")


def scenario_kwargs(params: Mapping[str, str]) -> dict[str, str]:
    """The scenario fields given (non-empty), as keywords of :func:`chute.api.simulate`."""
    return {k: params[k] for k in SCENARIO_FIELDS if k in params and params[k].strip() != ""}
