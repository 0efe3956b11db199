"""Jump-analysis tab: a FlySight log or riser-load CSVs uploaded, the IPM fitted to them.

Routes
------
``POST /api/flysight`` (multipart: ``track``, optional ``sensor``, and the keywords of
    :func:`chute.api.flysight`, e.g. ``weight=190 lbf``) -> ``chute flysight --json``'s object, with
    ``file`` the uploaded file's name (the CLI prints the path it was given).
``POST /api/flysight/view`` the same form -> ``{"result": <that object>, "result_json": <its
    text as the CLI prints it>, "plot_png": <data URI>, "series": <the figure's curves>}``: the
    CLI's ``--plot`` figure of model over data, and its curves in SI (:func:`jump_series`) for the
    page to draw in the chosen unit system.
``POST /api/fit`` (multipart: ``reference``, any number of ``predict``, and keywords of
    :func:`chute.api.fit`) -> ``chute fit --json``'s object; ``POST /api/fit/view`` the same
    with ``result_json`` and the ``--plot`` figure, whose titles give v0 in the unit system of the
    optional ``units`` field (``si``, default, or ``imperial``; the view only).

Uploads are limited to :data:`MAX_UPLOAD_BYTES`, read into memory, parsed there (stdlib email
parser) and written only into a private ``tempfile.TemporaryDirectory`` that is removed when the
request ends.
"""

from __future__ import annotations

import asyncio
import base64
import io
import re
import tempfile
from email.parser import BytesParser
from email.policy import HTTP
from pathlib import Path

from starlette.requests import Request
from starlette.responses import Response
from starlette.routing import Route

from chute.api import FIT_SCENARIO_KEYWORDS
from chute.errors import InputError
from chute.io.jsonout import dumps
from chute.web.http import check_known, error_response, json_response

#: the largest request body accepted [bytes] (a FlySight 2 SENSOR.CSV of a jump is a few MB)
MAX_UPLOAD_BYTES = 20 * 1024 * 1024


def analyse_upload(track_path: Path, sensor_path: Path | None, options: dict[str, str]):
    """One uploaded jump through :func:`chute.api.flysight`: ``(json object, [jump])``."""
    from chute import api

    rep = api.flysight(track=track_path, sensor=sensor_path, **options)
    return rep.to_dict(), [rep.jump]


def plot_png(jumps, attributions=None) -> str:
    """The CLI's ``--plot`` figure as a PNG data URI (``attributions``: each jump's
    ``attribution`` text or None, as :func:`chute.plotting.flysight.plot_jumps` takes)."""
    import matplotlib.pyplot as plt

    from chute.plotting.flysight import plot_jumps

    fig = plot_jumps(jumps, attributions)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _finite(a) -> list:
    """A float array as a JSON list, non-finite values as None (JSON has no NaN)."""
    import numpy as np

    a = np.asarray(a, dtype=float)
    return [float(v) if np.isfinite(v) else None for v in a]


def jump_series(j, imu_points: int = 1500) -> dict:
    """The curves of :func:`chute.plotting.flysight.plot_jump` in SI, for the page to draw.

    Times are seconds since the detected deployment [s]: ``t_s`` (GNSS samples) with
    ``speed_m_s`` (the fitted speed kind), ``f_g`` (GNSS |dV/dt - g| [g]); ``model_t_s`` with
    ``model_speed_m_s`` and ``model_f_g``; ``imu_t_s`` with ``imu_f_g`` (IMU |f| averaged over
    +/- half_width, at most ``imu_points`` samples) or empty lists without a SENSOR.CSV; stage
    times ``t_ls_s``, ``t_sd_s`` (start of slider descent), ``t_full_s`` (model's end) and
    ``t_end_s`` (detected end of the opening).
    """

    from chute.flysight.jump import jump_series

    op, f = j.opening, j.fit
    sr = jump_series(j)
    t0 = sr["t0"]
    out = {
        "speed_kind": op.speed_kind,
        "model": f.model,
        "t_s": _finite(sr["t"] - t0),
        "speed_m_s": _finite(sr["v"]),
        "f_g": _finite(sr["f_gnss"]),
        "model_t_s": _finite(sr["tm"] - t0),
        "model_speed_m_s": _finite(sr["v_model"]),
        "model_f_g": _finite(sr["f_model"]),
        "imu_t_s": [],
        "imu_f_g": [],
        "half_width_s": float(op.half_width),
        "t_ls_s": float(f.t_ls - t0),
        "t_sd_s": float(f.t_ls + f.t_ep - t0),
        "t_full_s": float(f.t_ls + f.history.t_end - t0),
        "t_end_s": float(op.t_end - t0),
    }
    if j.imu is not None:
        ti, fi = sr["imu_t"], sr["imu_f_mean"]
        step = max(1, -(-ti.size // imu_points))
        out["imu_t_s"] = _finite(ti[::step] - t0)
        out["imu_f_g"] = _finite(fi[::step])
    return out


async def read_form(
    request: Request, field: str = "track"
) -> tuple[dict[str, list[tuple[str, bytes]]], dict[str, str]]:
    """The multipart form, in memory: ``({name: [(filename, bytes), ...]}, {name: text})``."""
    size = request.headers.get("content-length")
    if size is not None and int(size) > MAX_UPLOAD_BYTES:
        raise _TooLarge()
    body = bytearray()
    async for chunk in request.stream():
        body += chunk
        if len(body) > MAX_UPLOAD_BYTES:
            raise _TooLarge()
    ctype = request.headers.get("content-type", "")
    if not ctype.startswith("multipart/form-data"):
        raise InputError(field, f"send a multipart/form-data form with the file in {field!r}")
    msg = BytesParser(policy=HTTP).parsebytes(
        b"Content-Type: " + ctype.encode("latin-1") + b"\r\n\r\n" + bytes(body)
    )
    files: dict[str, list[tuple[str, bytes]]] = {}
    fields: dict[str, str] = {}
    for part in msg.iter_parts():
        name = part.get_param("name", header="content-disposition")
        if not name:
            continue
        data = part.get_payload(decode=True) or b""
        filename = part.get_filename()
        if filename is not None:
            if data:
                files.setdefault(name, []).append((filename, data))
        else:
            fields[name] = data.decode("utf-8", "replace").strip()
    return files, fields


class _TooLarge(Exception):
    pass


def _safe_name(name: str) -> str:
    base = re.split(r"[\\/]", name)[-1]
    return re.sub(r"[^A-Za-z0-9._-]", "_", base)[:100] or "TRACK.CSV"


def flysight_from_form(files, fields, with_plot: bool = False) -> dict:
    """Analyse the uploaded jump (see the module docstring) in a private temporary folder."""
    from chute.flysight.report import OPTION_KEYS

    check_known({**files, **fields}, ("track", "sensor") + tuple(OPTION_KEYS))
    if "track" not in files:
        raise InputError("track", "upload a FlySight TRACK.CSV (or FlySight 1 track) as 'track'")
    for name in ("track", "sensor"):
        if len(files.get(name, ())) > 1:
            raise InputError(name, "one file only (a folder of jumps: use the CLI)")
    options = {k: v for k, v in fields.items() if v != ""}
    track_name = _safe_name(files["track"][0][0])
    with tempfile.TemporaryDirectory(prefix="chute-serve-") as tmp:
        track = Path(tmp) / "TRACK.CSV"
        track.write_bytes(files["track"][0][1])
        sensor = None
        if "sensor" in files:
            sensor = Path(tmp) / "SENSOR.CSV"
            sensor.write_bytes(files["sensor"][0][1])
        try:
            out, jumps = analyse_upload(track, sensor, options)
        except InputError as exc:  # the field as the form names it, no private temp path
            msg = exc.message.replace(str(track), track_name)
            if sensor is not None:
                msg = msg.replace(str(sensor), _safe_name(files["sensor"][0][0]))
            field = "k" if exc.field == "k_start" else exc.field  # as the form names it
            raise InputError(field, msg.replace(tmp, "")) from None
        out["file"] = track_name
        if not with_plot:
            return out
        return {
            "result": out,
            "result_json": dumps(out),
            "plot_png": plot_png(jumps, [(out.get("attribution") or {}).get("text")]),
            "series": jump_series(jumps[0]),
        }


#: form fields of the riser-load fit besides the files: ``chute fit`` options (its scenario
#: keywords but gravity, and the riser fit's own)
FIT_FIELDS: tuple[str, ...] = tuple(n for n in FIT_SCENARIO_KEYWORDS if n != "gravity") + (
    "payload_mass",
    "stage_source",
    "line_frequency",
)


def fit_from_form(files, fields, with_plot: bool = False) -> dict:
    """:func:`chute.api.fit` on uploaded riser-load CSVs: ``reference`` and any ``predict``."""
    from chute import api
    from chute.web.explorer import UNIT_SYSTEMS

    fields = dict(fields)
    system = fields.pop("units", "si") if with_plot else "si"
    if system not in UNIT_SYSTEMS:
        raise InputError("units", f"expected one of {sorted(UNIT_SYSTEMS)}, got {system!r}")
    check_known({**files, **fields}, ("reference", "predict") + FIT_FIELDS)
    if len(files.get("reference", ())) != 1:
        raise InputError("reference", "upload one riser-load CSV as 'reference'")
    options = {k: v for k, v in fields.items() if v != ""}
    if "k" in options:  # the form's K field is the fit's start value, api.fit's k_start
        options["k_start"] = options.pop("k")
    with tempfile.TemporaryDirectory(prefix="chute-serve-") as tmp:
        paths = []
        for i, (name, data) in enumerate(files["reference"] + files.get("predict", [])):
            folder = Path(tmp) / str(i)  # one folder each: the files keep their own names
            folder.mkdir()
            paths.append(folder / _safe_name(name))
            paths[-1].write_bytes(data)
        try:
            result = api.fit(reference=paths[0], predict=paths[1:], **options)
        except InputError as exc:  # the field as the form names it, no private temp path
            msg = exc.message
            for path in paths:
                msg = msg.replace(f"{str(path)!r}: ", "")
            field = "k" if exc.field == "k_start" else exc.field  # as the form names it
            raise InputError(field, msg.replace(tmp, "")) from None
        out = result.to_dict()
        if not with_plot:
            return out
        from chute.plotting.jump import save_jump_plots

        image = Path(tmp) / "fit.png"
        save_jump_plots(result.comparisons, image, speed_unit=UNIT_SYSTEMS[system]["speed"])
        uri = "data:image/png;base64," + base64.b64encode(image.read_bytes()).decode("ascii")
        return {"result": out, "result_json": dumps(out), "plot_png": uri}


async def _upload(request: Request, analyse, with_plot: bool, field: str) -> Response:
    try:
        files, fields = await read_form(request, field)
    except _TooLarge:
        return error_response(
            InputError(field, f"upload larger than {MAX_UPLOAD_BYTES // 2**20} MB"), 413
        )
    out = await asyncio.to_thread(analyse, files, fields, with_plot)
    return json_response(out)


async def api_flysight(request: Request) -> Response:
    return await _upload(request, flysight_from_form, False, "track")


async def api_flysight_view(request: Request) -> Response:
    return await _upload(request, flysight_from_form, True, "track")


async def api_fit(request: Request) -> Response:
    return await _upload(request, fit_from_form, False, "reference")


async def api_fit_view(request: Request) -> Response:
    return await _upload(request, fit_from_form, True, "reference")


ROUTES = [
    Route("/api/flysight", api_flysight, methods=["POST"]),
    Route("/api/flysight/view", api_flysight_view, methods=["POST"]),
    Route("/api/fit", api_fit, methods=["POST"]),
    Route("/api/fit/view", api_fit_view, methods=["POST"]),
]
