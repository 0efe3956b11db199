"""`chute serve`'s JSON API, in process (Starlette's test client).

The contract of issue 12: every endpoint answers exactly what the CLI prints for the same inputs
(the bytes of ``--json``, ``--csv``), a bad value answers 400 ``{"error": {"field", "message"}}``
with the CLI's message and the query name as field. The design map and the scaling view are
checked against independent single solves (``solve_ipm`` at a tight tolerance) and against the
paper's Eq. 11 written out here from the paper's text (a_max/g = 0.360 R_p^0.332).
"""

from __future__ import annotations

import json
from pathlib import Path
from urllib.parse import urlencode

import numpy as np
import pytest
from starlette.testclient import TestClient

from chute.cli.main import main
from chute.core.solve import IPMParameters, solve_ipm
from chute.web.app import create_app

FS2 = Path(__file__).resolve().parents[1] / "data" / "flysight" / "ssscoring-fs2"


@pytest.fixture(scope="module")
def client():
    return TestClient(create_app(), base_url="http://127.0.0.1")


def cli(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def argv_of(params: dict) -> list[str]:
    out = []
    for k, v in params.items():
        out += [f"--{k.replace('_', '-')}", v]
    return out


SCENARIOS = [
    {},
    {"weight": "205 lbf", "altitude": "4000 ft", "v_ff": "176 ft/s", "t_ep": "1.18 s"},
    {
        "weight": "93 kg",
        "density": "1.1 kg/m^3",
        "v0": "38 m/s",
        "k": "0.1",
        "sigma0": "1.9 m^2",
        "sigma_f": "30 m^2",
    },
    {
        "canopy": "Sabre 120",
        "weight": "190 lbf",
        "altitude": "1500 m",
        "temperature_offset": "10 K",
    },
    {"canopy": "Sabre 150", "area": "150 ft^2", "cd_final": "2.2", "slider_area": "3 ft^2"},
]


@pytest.mark.parametrize("params", SCENARIOS)
def test_simulate_is_the_cli_json(client, capsys, params):
    r = client.get("/api/simulate", params=params)
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("application/json")
    rc, out, _ = cli(capsys, "simulate", *argv_of(params), "--json")
    assert rc == 0
    assert r.text == out  # the same bytes: one serializer


def test_simulate_csv_is_the_cli_file(client, capsys, tmp_path):
    params = SCENARIOS[2]
    target = tmp_path / "run.csv"
    rc, _, _ = cli(capsys, "simulate", *argv_of(params), "--csv", str(target))
    assert rc == 0
    r = client.get("/api/simulate.csv", params={**params, "download": "1"})
    assert r.status_code == 200
    assert r.text == target.read_text()
    assert "attachment" in r.headers["content-disposition"]


def test_explore_carries_the_same_result_and_the_series(client):
    params = SCENARIOS[1]
    a = client.get("/api/explore", params=params).json()
    b = client.get("/api/simulate", params=params).json()
    assert a["result"] == b
    s = a["series"]
    assert len(s["t_s"]) == len(s["a_g"]) == len(s["v_m_s"]) == len(s["sigma_m2"]) > 50
    # the series reaches the reported peak and end
    assert max(s["a_g"]) == pytest.approx(b["a_max_g"], rel=1e-3)
    assert s["t_s"][-1] == pytest.approx(b["t_f_s"], rel=1e-9)


@pytest.mark.parametrize(
    "params,field",
    [
        ({"weight": "205"}, "weight"),  # no unit
        ({"v_ff": "176 kg"}, "v_ff"),  # wrong dimension
        ({"k": "-1"}, "k"),
        ({"canopy": "Nope 99"}, "canopy"),
        ({"t_ep": "abc"}, "t_ep"),
    ],
)
def test_bad_value_is_400_with_the_cli_message(client, capsys, params, field):
    r = client.get("/api/simulate", params=params)
    assert r.status_code == 400
    err = r.json()["error"]
    assert set(err) == {"field", "message"}
    assert err["field"] == field
    rc, _, cli_err = cli(capsys, "simulate", *argv_of(params))
    assert rc == 2
    # the CLI prints the same message under the option's spelling
    assert cli_err.strip().endswith(err["message"])


def test_density_and_altitude_together_are_refused(client):
    # (the CLI's argparse refuses this pair itself, with its own message)
    r = client.get("/api/simulate", params={"density": "1 kg/m^3", "altitude": "100 m"})
    assert r.status_code == 400
    assert r.json()["error"] == {
        "field": "density",
        "message": "give density or altitude, not both",
    }


def test_unknown_parameter_is_refused(client):
    r = client.get("/api/simulate", params={"wieght": "205 lbf"})
    assert r.status_code == 400
    assert r.json()["error"]["field"] == "wieght"


def test_model_error_is_422(client):
    # dSigma/dt(0) > 0 with K = 0 would reach Sigma_f; K = 0 alone is an InputError.
    # Sigma_f below Sigma0 is refused by the core as an input; a model that cannot reach its end
    # state answers 422 with the message (checked through the handler's wiring).
    from chute.errors import ModelError
    from chute.web import app as web_app

    handler = web_app._model_error
    import asyncio

    resp = asyncio.run(handler(None, ModelError("Sigma_f never reached")))
    assert resp.status_code == 422
    assert json.loads(resp.body) == {"error": {"field": None, "message": "Sigma_f never reached"}}


def test_canopies_is_the_cli_json(client, capsys):
    r = client.get("/api/canopies")
    rc, out, _ = cli(capsys, "canopies", "--json")
    assert rc == 0 and r.status_code == 200
    assert r.text == out


def test_units_factors_are_the_definitions(client):
    f = client.get("/api/units").json()["si_per_unit"]["imperial"]
    # exact definitions: international foot, pound-force = 0.45359237 kg x 9.80665 m/s^2
    assert f["length"] == pytest.approx(0.3048, rel=1e-15)
    assert f["speed"] == pytest.approx(0.3048, rel=1e-15)
    assert f["area"] == pytest.approx(0.3048**2, rel=1e-15)
    assert f["force"] == pytest.approx(0.45359237 * 9.80665, rel=1e-15)
    assert f["density"] == pytest.approx(0.45359237 * 9.80665 / 0.3048 / 0.3048**3, rel=1e-12)


def _map(client, **q):
    return client.get("/api/map", params=q)


@pytest.mark.slow
def test_map_against_single_solves(client):
    base = {
        "weight": "200 lbf",
        "density": "1.05 kg/m^3",
        "v0": "40 m/s",
        "sigma0": "1.9 m^2",
        "sigma_f": "33 m^2",
        "k": "0.08",
    }
    r = _map(client, x="weight", x_range="600 N,1400 N", y="k", y_range="0.02,0.3", n="7", **base)
    assert r.status_code == 200
    m = r.json()
    assert m["x"] == pytest.approx(np.linspace(600, 1400, 7).tolist(), rel=1e-15)
    assert m["y"] == pytest.approx(np.linspace(0.02, 0.3, 7).tolist(), rel=1e-15)
    z = np.array(m["a_max_g"])
    assert z.shape == (7, 7)  # row j at y[j]
    for i, j in [(0, 0), (6, 0), (3, 4), (6, 6), (1, 5)]:
        p = IPMParameters(m["x"][i], 1.05, 40.0, m["y"][j], 1.9, 33.0)
        ref = solve_ipm(p, rtol=1e-12)
        assert z[j][i] == pytest.approx(ref.a_max_g, rel=1e-8)
    assert m["x_name"] == "weight" and m["y_name"] == "k"


@pytest.mark.slow
def test_map_design_point_is_the_explorer_value(client):
    scen = SCENARIOS[1]
    m = _map(
        client, x="v_ff", x_range="30 m/s,70 m/s", y="t_ep", y_range="0.5 s,2 s", n="5", **scen
    ).json()
    sim = client.get("/api/simulate", params=scen).json()
    # v0 follows Eq. 8 at every point of a v_ff x t_ep map, so the design's value is the explorer's
    assert m["design"]["x"] == pytest.approx(sim["inputs"]["v_ff_m_s"], rel=1e-12)
    assert m["design"]["y"] == pytest.approx(sim["inputs"]["t_ep_s"], rel=1e-12)
    assert m["design"]["a_max_g"] == pytest.approx(sim["a_max_g"], rel=1e-8)
    # a corner of the grid against the explorer with those inputs
    corner = client.get("/api/simulate", params={**scen, "v_ff": "70 m/s", "t_ep": "2 s"}).json()
    assert m["a_max_g"][-1][-1] == pytest.approx(corner["a_max_g"], rel=1e-8)


def test_map_altitude_axis_and_t_f(client):
    scen = {"weight": "190 lbf"}
    m = _map(
        client,
        x="altitude",
        x_range="0 ft,10000 ft",
        y="weight",
        y_range="150 lbf,250 lbf",
        n="3",
        z="t_f",
        **scen,
    ).json()
    assert "t_f_s" in m and "a_max_g" not in m
    one = client.get("/api/simulate", params={"altitude": "10000 ft", "weight": "250 lbf"}).json()
    assert m["t_f_s"][-1][-1] == pytest.approx(one["t_f_s"], rel=1e-8)


@pytest.mark.parametrize(
    "q,field",
    [
        ({"x": "colour", "x_range": "1,2", "y": "k", "y_range": "0.1,0.2"}, "x"),
        ({"x": "weight", "y": "k", "y_range": "0.1,0.2"}, "x_range"),
        ({"x": "weight", "x_range": "600,1400", "y": "k", "y_range": "0.1,0.2"}, "x_range"),
        ({"x": "weight", "x_range": "600 N,1400 N", "y": "weight", "y_range": "1 N,2 N"}, "y"),
        (
            {"x": "weight", "x_range": "600 N,1400 N", "y": "k", "y_range": "0.1,0.2", "n": "5000"},
            "n",
        ),
        ({"x": "weight", "x_range": "600 N,1400 N", "y": "k", "y_range": "0.1,0.2", "z": "q"}, "z"),
        (
            {
                "x": "v_ff",
                "x_range": "30 m/s,60 m/s",
                "y": "k",
                "y_range": "0.1,0.2",
                "v0": "40 m/s",
            },
            "x",
        ),
        (
            {
                "x": "weight",
                "x_range": "600 N,1400 N",
                "y": "k",
                "y_range": "0.1,0.2",
                "weight": "12",
            },
            "weight",
        ),
    ],
)
def test_map_bad_input(client, q, field):
    r = _map(client, **q)
    assert r.status_code == 400
    assert r.json()["error"]["field"] == field


def test_map_failed_designs_are_null(client):
    # Sigma_f below Sigma0 over part of the grid: those designs fail, the rest are solved
    m = _map(
        client,
        x="sigma_f",
        x_range="1 m^2,40 m^2",
        y="k",
        y_range="0.05,0.1",
        n="4",
        sigma0="2 m^2",
    ).json()
    assert m["failed"] == 4
    assert all(row[0] is None for row in m["a_max_g"])
    assert all(v is not None for row in m["a_max_g"] for v in row[1:])


def test_scaling_view(client):
    scen = SCENARIOS[1]
    s = client.get("/api/scaling", params=scen).json()
    r_p = np.array(s["r_p"])
    # the paper's Fig. 9 law, Eq. 11, as printed: a_max/g = 0.360 R_p^0.332
    assert s["a_max_g_eq11"] == pytest.approx((0.360 * r_p**0.332).tolist(), rel=1e-12)
    sim = client.get("/api/simulate", params=scen).json()
    assert s["design"]["r_p"] == pytest.approx(sim["r_p"], rel=1e-12)
    assert s["design"]["a_max_g"] == pytest.approx(sim["a_max_g"], rel=1e-12)
    # the exact curve varies K only: a point of it is the explorer's answer with that K
    i = 40
    k_i = sim["inputs"]["k"] * r_p[i] / sim["r_p"]
    one = client.get("/api/simulate", params={**scen, "k": repr(float(k_i))}).json()
    assert one["r_p"] == pytest.approx(r_p[i], rel=1e-9)
    assert s["a_max_g_exact"][i] == pytest.approx(one["a_max_g"], rel=1e-8)


def test_page_and_static_files(client):
    r = client.get("/")
    assert r.status_code == 200 and "text/html" in r.headers["content-type"]
    assert "/static/js/app.js" in r.text
    for name in ("app.js", "plot.js", "tabs/explorer.js", "tabs/designmap.js", "tabs/jump.js"):
        js = client.get(f"/static/js/{name}")
        assert js.status_code == 200 and "javascript" in js.headers["content-type"]
    # no file outside the static folder
    assert client.get("/static/../app.py").status_code == 404


def _upload(client, url, data=None, sensor=True):
    files = {"track": ("TRACK.CSV", (FS2 / "TRACK.CSV").read_bytes(), "text/csv")}
    if sensor:
        files["sensor"] = ("SENSOR.CSV", (FS2 / "SENSOR.CSV").read_bytes(), "text/csv")
    return client.post(url, files=files, data=data or {})


def test_flysight_is_the_cli_json(client, capsys):
    r = _upload(client, "/api/flysight", {"weight": "190 lbf", "canopy": "Sabre 150"})
    assert r.status_code == 200, r.text
    rc, out, _ = cli(
        capsys,
        "flysight",
        str(FS2 / "TRACK.CSV"),
        "--sensor",
        str(FS2 / "SENSOR.CSV"),
        "--weight",
        "190 lbf",
        "--canopy",
        "Sabre 150",
        "--json",
    )
    assert rc == 0
    want = json.loads(out)
    got = r.json()
    # the CLI prints the path it was given; the API the uploaded file's name
    assert got.pop("file") == "TRACK.CSV"
    want.pop("file")
    for timing in ("stage_times_s", "stage_wall_times_s"):  # the run's own clock
        assert set(got.pop(timing)) == set(want.pop(timing)) == {"read", "detect", "fit", "report"}
    assert got == want


def test_flysight_view_has_the_plot_and_the_cli_text(client):
    r = _upload(client, "/api/flysight/view", {"weight": "190 lbf"}, sensor=False)
    assert r.status_code == 200
    body = r.json()
    assert body["plot_png"].startswith("data:image/png;base64,")
    assert json.loads(body["result_json"]) == body["result"]
    assert body["result"]["a_max_g_measured_source"] == "GNSS -d|V|/dt"
    # the figure's curves for the page, in SI: model over data, stage times [s]
    s = body["series"]
    assert len(s["t_s"]) == len(s["speed_m_s"]) == len(s["f_g"]) > 10
    assert len(s["model_t_s"]) == len(s["model_speed_m_s"]) == len(s["model_f_g"]) == 600
    assert s["imu_t_s"] == s["imu_f_g"] == []  # no SENSOR.CSV
    assert s["t_s"][0] < 0 < s["t_end_s"] <= s["t_s"][-1]
    assert s["t_ls_s"] <= s["t_sd_s"] <= s["t_full_s"]
    v0 = body["result"]["v0_m_s"]
    assert min(s["model_speed_m_s"]) < v0 < max(s["model_speed_m_s"])  # m/s, not ft/s


def test_flysight_bad_inputs(client):
    r = client.post("/api/flysight", files={"sensor": ("S.CSV", b"x", "text/csv")})
    assert r.status_code == 400 and r.json()["error"]["field"] == "track"
    r = _upload(client, "/api/flysight", {"weight": "190"}, sensor=False)
    assert r.status_code == 400 and r.json()["error"]["field"] == "weight"
    r = _upload(client, "/api/flysight", {"half_width": "5 s"}, sensor=False)
    assert r.status_code == 400 and r.json()["error"]["field"] == "half_width"
    r = _upload(client, "/api/flysight", {"colour": "red"}, sensor=False)
    assert r.status_code == 400 and r.json()["error"]["field"] == "colour"
    r = client.post(
        "/api/flysight", files={"track": ("T.CSV", b"not,a\nflysight,file\n", "text/csv")}
    )
    assert r.status_code == 400 and r.json()["error"]["field"] == "track"
    assert "chute-serve-" not in r.json()["error"]["message"]  # no private temp path shown


def test_flysight_upload_size_limit(client, monkeypatch):
    from chute.web import jump

    monkeypatch.setattr(jump, "MAX_UPLOAD_BYTES", 1000)
    r = _upload(client, "/api/flysight", sensor=False)
    assert r.status_code == 413
    assert r.json()["error"]["field"] == "track"


def test_flysight_leaves_no_file_behind(client, monkeypatch, tmp_path):
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    r = _upload(client, "/api/flysight", {"weight": "190 lbf"}, sensor=False)
    assert r.status_code == 200
    assert list(tmp_path.iterdir()) == []


def test_serve_refuses_a_busy_port(capsys):
    import socket

    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(1)
    port = s.getsockname()[1]
    try:
        rc, _, err = cli(capsys, "serve", "--port", str(port))
    finally:
        s.close()
    assert rc == 2
    assert err.startswith("chute serve: error: --port: cannot listen on 127.0.0.1:")


def test_serve_binds_loopback_by_default():
    from chute.cli.main import build_parser

    args = build_parser("serve").parse_args(["serve"])
    assert args.host == "127.0.0.1" and args.port == 8765 and not args.open
    assert urlencode({"a": 1})  # keep the import honest


@pytest.fixture(scope="module")
def riser_files(tmp_path_factory):
    """Two synthetic riser-load jumps (chute synth; their truth is in *.truth.json)."""
    folder = tmp_path_factory.mktemp("riser")
    assert main(["synth", str(folder / "ref.csv"), "--seed", "1"]) == 0
    assert main(["synth", str(folder / "j1.csv"), "--t-ep", "0.9 s", "--seed", "2"]) == 0
    return folder / "ref.csv", folder / "j1.csv"


def test_fit_is_the_cli_json(client, capsys, riser_files):
    ref, j1 = riser_files
    capsys.readouterr()
    files = [
        ("reference", ("ref.csv", ref.read_bytes(), "text/csv")),
        ("predict", ("j1.csv", j1.read_bytes(), "text/csv")),
    ]
    r = client.post("/api/fit", files=files, data={"weight": "205 lbf"})
    assert r.status_code == 200, r.text
    rc, out, _ = cli(capsys, "fit", str(ref), "--predict", str(j1), "--weight", "205 lbf", "--json")
    assert rc == 0
    assert r.text == out
    view = client.post("/api/fit/view", files=files, data={"weight": "205 lbf"}).json()
    assert view["result_json"] == out
    assert view["plot_png"].startswith("data:image/png;base64,")
    imperial = client.post(
        "/api/fit/view", files=files, data={"weight": "205 lbf", "units": "imperial"}
    ).json()
    assert imperial["result_json"] == out and imperial["plot_png"] != view["plot_png"]
    bad = client.post("/api/fit/view", files=files, data={"units": "furlongs"})
    assert bad.status_code == 400 and bad.json()["error"]["field"] == "units"
    bad = client.post("/api/fit", files=files, data={"units": "si"})  # the view's only
    assert bad.status_code == 400 and bad.json()["error"]["field"] == "units"


def test_the_fit_form_s_k_is_the_start_value(client, capsys, riser_files):
    """The form's K field is ``chute fit --k`` (api.fit's k_start): the same answer as the CLI,
    no deprecated name on the way, and a bad value named as the form names it."""
    import warnings

    ref, _ = riser_files
    files = [("reference", ("ref.csv", ref.read_bytes(), "text/csv"))]
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        r = client.post("/api/fit", files=files, data={"k": "0.1"})
    assert r.status_code == 200, r.text
    rc, out, _ = cli(capsys, "fit", str(ref), "--k", "0.1", "--json")
    assert rc == 0 and r.text == out
    bad = client.post("/api/fit", files=files, data={"k": "-1"})
    assert bad.status_code == 400 and bad.json()["error"]["field"] == "k"


def test_fit_figure_gives_v0_in_the_unit_asked(riser_files):
    import matplotlib.pyplot as plt

    from chute import api
    from chute.plotting.jump import jump_figure

    ref, j1 = riser_files
    res = api.fit(reference=ref, predict=[j1], weight="205 lbf")
    fig = jump_figure(res.comparisons, "ft/s")
    titles = [a.get_title() for a in fig.axes if a.get_visible()]
    plt.close(fig)
    assert f"v0 {res.comparisons[0].v0_m_s / 0.3048:.1f} ft/s" in titles[0]
    assert f"v0 {res.comparisons[1].v0_m_s / 0.3048:.1f} ft/s" in titles[1]
    assert not any("m/s" in t for t in titles)


def test_fit_bad_inputs(client, riser_files):
    ref, _ = riser_files
    r = client.post("/api/fit", data={"weight": "205 lbf"})
    assert r.status_code == 400 and r.json()["error"]["field"] == "reference"
    files = {"reference": ("ref.csv", ref.read_bytes(), "text/csv")}
    r = client.post("/api/fit", files=files, data={"v_ff": "176"})
    assert r.status_code == 400 and r.json()["error"]["field"] == "v_ff"
    r = client.post("/api/fit", files={"reference": ("x.csv", b"a,b\n1,2\n", "text/csv")})
    assert r.status_code == 400 and r.json()["error"]["field"] == "reference"
    assert "chute-serve-" not in r.json()["error"]["message"]  # no private temp path shown


def test_serve_open_starts_the_browser(monkeypatch, capsys):
    import threading
    import webbrowser

    import uvicorn

    opened, served = [], []
    monkeypatch.setattr(webbrowser, "open", opened.append)
    monkeypatch.setattr(
        threading, "Timer", lambda delay, fn, args: type("T", (), {"start": lambda s: fn(*args)})()
    )
    monkeypatch.setattr(uvicorn.Server, "run", lambda self, sockets: served.append(sockets))
    rc, out, _ = cli(capsys, "serve", "--port", "0", "--open")
    assert rc == 0
    url = out.split()[2]
    assert url.startswith("http://127.0.0.1:") and opened == [url]
    (sock,) = served[0]
    assert sock.getsockname()[0] == "127.0.0.1"
    sock.close()


@pytest.mark.parametrize(
    "params",
    [{}, {"weight": "190 lbf", "n_fill": "6", "j": "1.5"}, {"canopy": "Sabre 120", "c_x": "1.2"}],
)
def test_compare_is_the_cli_json(client, capsys, params):
    r = client.get("/api/compare", params=params)
    assert r.status_code == 200, r.text
    rc, out, _ = cli(capsys, "compare", *argv_of(params), "--json")
    assert rc == 0
    assert r.text == out
    view = client.get("/api/compare/view", params=params).json()
    assert view["result"] == json.loads(out)
    ipm = view["series"]["ipm"]
    assert max(ipm["a_g"]) == pytest.approx(view["result"]["methods"][0]["a_max_g"], rel=1e-3)


def test_compare_bad_input(client):
    r = client.get("/api/compare", params={"n_fill": "-1"})
    assert r.status_code == 400 and r.json()["error"]["field"] == "n_fill"
    r = client.get("/api/compare", params={"weight": "190"})
    assert r.status_code == 400 and r.json()["error"]["field"] == "weight"
    r = client.get("/api/compare", params={"riser": "x.csv"})  # files: the jump tab's
    assert r.status_code == 400 and r.json()["error"]["field"] == "riser"


def test_app_runs_one_blas_thread(client):
    from threadpoolctl import threadpool_info

    blas = [p for p in threadpool_info() if p["user_api"] == "blas"]
    assert blas and all(p["num_threads"] == 1 for p in blas)


def test_dispersion_is_the_cli_json(client, capsys):
    params = {
        "weight": "normal(205 lbf, 15 lbf)",
        "k": "lognormal(0.0786, 0.3)",
        "n": "3000",
        "seed": "1",
        "sensitivity_n": "256",
    }
    r = client.get("/api/dispersion", params=[*params.items(), ("limit", "5 g"), ("limit", "6 g")])
    assert r.status_code == 200, r.text
    rc, out, _ = cli(
        capsys, "dispersion", *argv_of(params), "--limit", "5 g", "--limit", "6 g", "--json"
    )
    assert rc == 0
    got, want = r.json(), json.loads(out)
    got.pop("seconds"), want.pop("seconds")  # wall time of the run
    assert got == want  # same seed, same samples
    assert [e["limit_g"] for e in got["exceedance"]] == [5.0, 6.0]
    view = client.get(
        "/api/dispersion/view", params=[*params.items(), ("limit", "5 g"), ("limit", "6 g")]
    ).json()
    assert list(view["result"]) == list(r.json())  # every key of the JSON, in order
    hist = view["figure"]["a_max_hist"]  # the bins the page's histogram is drawn from
    assert sum(hist["counts"]) == view["result"]["counts"]["ok"]
    assert len(hist["edges_g"]) == len(hist["counts"]) + 1
    assert (
        hist["edges_g"][0] <= view["result"]["percentiles"]["a_max_g"]["50"] <= hist["edges_g"][-1]
    )


def test_dispersion_bad_input_and_cap(client):
    r = client.get("/api/dispersion", params={"weight": "normal(205 lbf)"})
    assert r.status_code == 400 and r.json()["error"]["field"] == "weight"
    r = client.get("/api/dispersion", params={"n": "10000000"})
    assert r.status_code == 400 and r.json()["error"]["field"] == "n"


@pytest.mark.parametrize("form", ["empirical({path}, k)", "flysight({path})"])
def test_dispersion_reads_no_file_a_request_names(client, tmp_path, form):
    path = tmp_path / "ks.csv"
    path.write_bytes(b"k\n0.07\n0.08\n")  # readable on the server's disk: refused all the same
    value = form.format(path=path)
    r = client.get("/api/dispersion", params={"n": "100", "k": value})
    assert r.status_code == 400 and r.json()["error"]["field"] == "k"
    assert "reads no files named in a request" in r.json()["error"]["message"]
    # an upload of the same base name does not open the path either
    files = {"file": ("ks.csv", b"k\n0.07\n0.08\n")}
    r = client.post("/api/dispersion", files=files, data={"n": "100", "k": value})
    assert r.status_code == 400 and r.json()["error"]["field"] == "k"
    r = client.get("/api/dispersion", params={"n": "100", "config": str(path)})
    assert r.status_code == 400 and r.json()["error"]["field"] == "config"


def test_dispersion_with_an_upload_is_the_cli_json_of_that_file(client, capsys, tmp_path):
    data = b"k\n0.06\n0.07\n0.09\n0.11\n"
    (tmp_path / "ks.csv").write_bytes(data)
    form = {"k": "empirical(ks.csv, k)", "n": "500", "seed": "3", "sensitivity_n": "0"}
    r = client.post("/api/dispersion", files={"file": ("dir/ks.csv", data)}, data=form)
    assert r.status_code == 200, r.text
    argv = ["--k", f"empirical({tmp_path / 'ks.csv'}, k)", "--n", "500", "--seed", "3"]
    rc, out, _ = cli(capsys, "dispersion", *argv, "--sensitivity-n", "0", "--json")
    assert rc == 0
    got, want = r.json(), json.loads(out)
    for d in (got, want):
        d.pop("seconds"), d.pop("inputs")  # wall time; the file's name as written
    assert got == want  # the same samples from the upload as from the file on disk
