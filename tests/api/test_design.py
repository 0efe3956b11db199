"""chute.api.design: the library face of ``chute design``."""

import json

import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError


def test_to_dict_is_the_cli_json(capsys):
    res = api.design(vary="v_ff", range="120 ft/s,260 ft/s", target="a_max <= 4 g")
    argv = ["design", "--vary", "v_ff", "--range", "120 ft/s,260 ft/s"]
    assert main([*argv, "--target", "a_max <= 4 g", "--json"]) == 0
    assert res.to_dict() == json.loads(capsys.readouterr().out)
    again = api.design(vary="v_ff", range=("120 ft/s", "260 ft/s"), target="a_max <= 4 g")
    assert again.to_dict() == res.to_dict() and res.value.endswith(" ft/s")


def test_percentile_under_a_dispersion_is_the_cli_json(capsys):
    kw = {"weight": "normal(205 lbf, 15 lbf)", "vary": "v_ff", "n": 2000, "seed": 1}
    res = api.design(**kw, range="120 ft/s,220 ft/s", target="p99(a_max) <= 5 g")
    argv = ["design", "--weight", kw["weight"], "--vary", "v_ff", "--n", "2000", "--seed", "1"]
    argv += ["--range", "120 ft/s,220 ft/s", "--target", "p99(a_max) <= 5 g", "--json"]
    assert main(argv) == 0
    assert res.to_dict() == json.loads(capsys.readouterr().out)
    scan = res.to_frame()
    assert list(scan.columns) == ["v_ff_si", "p99_a_max_g"] and len(scan) == 9


def test_defaults_live_in_the_signature():
    d = api.defaults(api.design)
    assert d["n"] == 100_000 and d["seed"] == 0 and "vary" not in d


def test_unknown_keyword_is_an_input_error():
    with pytest.raises(InputError) as e:
        api.design(vary="v_ff", range="120 ft/s,260 ft/s", target="a_max <= 4 g", limit="5 g")
    assert e.value.field == "limit"


@pytest.mark.parametrize(
    "kwargs,field",
    [
        ({"range": "120 ft/s"}, "range"),
        ({"range": "120 ft/s,260 m"}, "range"),
        ({"target": "a_max == 4 g"}, "target"),
        ({"target": "a_max <= 4 m"}, "target"),
        ({"vary": "colour"}, "vary"),
        ({"vary": "slider_mass", "range": "0.3 lb,5 lb"}, "slider_mass_ref"),
        ({"vary": "altitude", "range": "0 ft,9000 ft", "density": "1.1 kg/m^3"}, "density"),
        ({"vary": "weight", "range": "100 lb,300 lb", "mass": "90 kg"}, "mass"),
        ({"weight": "normal(205 lbf, 15 lbf)"}, "target"),  # needs a percentile
        ({"chunk_size": 0}, "chunk_size"),
    ],
)
def test_bad_values_name_the_api_field(kwargs, field):
    kwargs = {"vary": "v_ff", "range": "120 ft/s,260 ft/s", "target": "a_max <= 4 g", **kwargs}
    with pytest.raises(InputError) as e:
        api.design(**kwargs)
    assert e.value.field == field, e.value
