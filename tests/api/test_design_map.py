"""chute.api.design_map and scaling_view: the web's /api/map and /api/scaling answers."""

from __future__ import annotations

import json

import pytest

from chute import api
from chute.errors import InputError
from chute.io.jsonout import dumps

MAP = dict(x="weight", x_range="600 N,1400 N", y="k", y_range="0.02,0.3", n=4)


def test_to_dict_equals_the_web_answer():
    from starlette.testclient import TestClient

    from chute.web.app import create_app

    client = TestClient(create_app(), base_url="http://127.0.0.1")
    q = {**MAP, "n": "4", "altitude": "1000 m"}
    web = client.get("/api/map", params=q).json()
    assert json.loads(dumps(api.design_map(**q).to_dict())) == web
    scen = {"weight": "190 lbf"}
    web = client.get("/api/scaling", params=scen).json()
    assert json.loads(dumps(api.scaling_view(**scen).to_dict())) == web


def test_map_result():
    m = api.design_map(**MAP, z="t_f")
    d = m.to_dict()
    assert d["units"] == {"x": "N", "y": "1", "t_f_s": "s"}
    assert len(d["t_f_s"]) == 4 and len(d["t_f_s"][0]) == 4
    assert len(m.to_frame()) == 16 and d["failed"] == 0


def test_unknown_keyword():
    with pytest.raises(InputError) as e:
        api.design_map(**MAP, colour="red")
    assert e.value.field == "colour"


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(x="colour"), "x"),
        (dict(x_range="600,1400"), "x_range"),
        (dict(y="weight", y_range="1 N,2 N"), "y"),
        (dict(n=5000), "n"),
        (dict(z="q"), "z"),
        (dict(x="v_ff", x_range="30 m/s,60 m/s", v0="40 m/s"), "x"),
    ],
)
def test_bad_value_names_the_field(kw, field):
    with pytest.raises(InputError) as e:
        api.design_map(**{**MAP, **kw})
    assert e.value.field == field
