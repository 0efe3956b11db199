"""chute.api.k_scaling: the same JSON as ``chute k-scaling --json``; errors name API fields."""

from __future__ import annotations

import json

import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError


def test_to_dict_equals_cli_json(capsys):
    res = api.k_scaling(k2=0.1572, altitude2="2000 m")
    assert main(["k-scaling", "--k2", "0.1572", "--altitude2", "2000 m", "--json"]) == 0
    assert res.to_dict() == json.loads(capsys.readouterr().out)
    assert list(res.to_frame().method) == ["power_law", "simulation"]


def test_measured_power_law_only(capsys):
    kw = dict(a_max_g=5, t_max="0.46 s", k2=0.1572, no_simulation=True)
    res = api.k_scaling(**kw)
    argv = ["k-scaling", "--a-max-g", "5", "--t-max", "0.46 s", "--k2", "0.1572"]
    assert main([*argv, "--no-simulation", "--json"]) == 0
    assert res.to_dict() == json.loads(capsys.readouterr().out)
    assert res.design_1 == "measured" and len(res.results) == 1
    assert res.results[0].a_max_ratio == pytest.approx(2.0**0.332)


def test_unknown_keyword():
    with pytest.raises(InputError) as e:
        api.k_scaling(k_2=0.1)
    assert e.value.field == "k_2"


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(a_max_g=5), "a_max_g"),
        (dict(a_max_g=-1, t_max="0.4 s"), "a_max_g"),
        (dict(a_max_g=5, t_max="0.4 m"), "t_max"),
        (dict(k2="x"), "k2"),
        (dict(density2="1.2"), "density2"),
        (dict(density2="1 kg/m^3", altitude2="0 m"), "altitude2"),
        (dict(v_ff="12"), "v_ff"),
    ],
)
def test_bad_value_names_the_field(kw, field):
    with pytest.raises(InputError) as e:
        api.k_scaling(**kw)
    assert e.value.field == field


def test_g_in_a_measured_a_max_is_standard_gravity_not_gram():
    """ "4.6 g" means 4.6 g0 (chute.units.parse_g), as in dispersion's limits; 45.11 m/s^2 is
    4.6 g0 to 4 digits (45.11 / 9.80665 = 4.5999)."""
    as_number = api.k_scaling(a_max_g=4.6, t_max="0.46 s", k2=0.1).to_dict()
    assert api.k_scaling(a_max_g="4.6 g", t_max="0.46 s", k2=0.1).to_dict() == as_number
    in_si = api.k_scaling(a_max_g="45.11 m/s^2", t_max="0.46 s", k2=0.1).to_dict()
    assert in_si["results"][0]["a_max_1_g"] == pytest.approx(4.6, rel=1e-4)
    with pytest.raises(InputError) as e:
        api.k_scaling(a_max_g="4.6 kg", t_max="0.46 s")
    assert e.value.field == "a_max_g"
