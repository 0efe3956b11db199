"""chute.api.universal: the same JSON as ``chute universal --json``; errors name API fields."""

from __future__ import annotations

import json

import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError


def test_to_dict_equals_cli_json(capsys):
    res = api.universal(r_p="1e3,1e4", z0="0.5,2", sigma_ratio=20, check=True)
    argv = ["universal", "--r-p", "1e3,1e4", "--z0", "0.5,2", "--sigma-ratio", "20"]
    assert main([*argv, "--check", "--json"]) == 0
    assert res.to_dict() == {"rows": json.loads(capsys.readouterr().out)}
    df = res.to_frame()
    assert list(df.r_p) == [1e3, 1e4] and "direct_a_max_g" in df


def test_numbers_and_lists_like_strings():
    a = api.universal(r_p=[1e3, 1e4], z0=0.5, sigma_ratio=20.0).to_dict()
    assert a == api.universal(r_p="1e3,1e4", z0="0.5", sigma_ratio="20").to_dict()


def test_unknown_keyword():
    with pytest.raises(InputError) as e:
        api.universal(r_p=1e3, z0=1, sigma_ratio=10, rp=3)
    assert e.value.field == "rp"


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(r_p="1,2", z0="1,2,3", sigma_ratio=10), "r_p"),
        (dict(r_p="1e3", z0="x", sigma_ratio=10), "z0"),
        (dict(r_p="1e3", z0=1, sigma_ratio=1000), "sigma_ratio"),
    ],
)
def test_bad_value_names_the_field(kw, field):
    with pytest.raises(InputError) as e:
        api.universal(**kw)
    assert e.value.field == field
