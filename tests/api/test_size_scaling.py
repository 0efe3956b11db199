"""chute.api.size_scaling: the same JSON as ``chute size-scaling --json``; errors name the API
fields."""

from __future__ import annotations

import json

import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError


def test_to_dict_equals_cli_json(capsys):
    res = api.size_scaling(scale="0.8,1.2", opening="nominal", weight="190 lbf")
    argv = ["size-scaling", "--sigma", "0.8,1.2", "--opening", "nominal", "--weight", "190 lbf"]
    assert main([*argv, "--json"]) == 0
    assert res.to_dict()["points"] == json.loads(capsys.readouterr().out)
    assert len(res.to_frame()) == 4  # 2 sizes x 2 methods


def test_defaults_are_the_papers_sabre_120_150():
    res = api.size_scaling()
    assert {p.scale for p in res.points} == {0.89}
    assert {p.opening for p in res.points} == {"nominal", "instant"}


def test_unknown_keyword():
    with pytest.raises(InputError) as e:
        api.size_scaling(scales=0.9)
    assert e.value.field == "scales"


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(scale="0,1"), "scale"),
        (dict(scale="1e308"), "scale"),
        (dict(opening="slow"), "opening"),
        (dict(weight="12"), "weight"),
    ],
)
def test_bad_value_names_the_field(kw, field):
    with pytest.raises(InputError) as e:
        api.size_scaling(**kw)
    assert e.value.field == field


def test_v0_is_not_an_input():
    with pytest.raises(InputError) as e:
        api.size_scaling(v0="40 m/s")
    assert e.value.field == "v0"
