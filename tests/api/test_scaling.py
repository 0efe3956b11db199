"""chute.api.scaling: the same JSON as ``chute scaling --json``; errors name the API fields."""

from __future__ import annotations

import json

import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError


def test_to_dict_equals_cli_json(capsys):
    res = api.scaling(n=200, seed=4)
    assert main(["scaling", "--n", "200", "--seed", "4", "--json"]) == 0
    assert res.to_dict() == json.loads(capsys.readouterr().out)
    assert len(res.to_frame()) == res.fits.n


def test_input_file_like_the_cli(tmp_path, capsys):
    path = str(tmp_path / "s.csv")
    api.sweep(output=path, n=300, seed=2, progress=False)
    res = api.scaling(input=path, all_peaks=True)
    assert main(["scaling", "--input", path, "--all-peaks", "--json"]) == 0
    assert res.to_dict() == json.loads(capsys.readouterr().out)
    assert res.to_dict()["source"] == {"input": path}


def test_unknown_keyword():
    with pytest.raises(InputError) as e:
        api.scaling(designs=10)
    assert e.value.field == "designs"


@pytest.mark.parametrize("kw, field", [(dict(n=2), "n"), (dict(input="/no/such.csv"), "input")])
def test_bad_value_names_the_field(kw, field):
    with pytest.raises(InputError) as e:
        api.scaling(**kw)
    assert e.value.field == field
