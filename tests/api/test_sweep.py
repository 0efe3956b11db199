"""chute.api.sweep: the same summary as ``chute sweep``; errors name the API fields."""

from __future__ import annotations

import json

import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError

TIMED = ("seconds", "designs_per_s")


def test_to_dict_equals_cli_json(tmp_path, capsys):
    out = str(tmp_path / "s.csv")
    inputs = dict(n=50, seed=3, weight="110 lbf,315 lbf", k="0.05,0.2", chunk_size=20)
    res = api.sweep(output=out, progress=False, **inputs).to_dict()
    argv = ["sweep", "--output", out, "--n", "50", "--seed", "3", "--weight", "110 lbf,315 lbf"]
    assert main([*argv, "--k", "0.05,0.2", "--chunk-size", "20", "--no-progress"]) == 0
    cli = json.loads(capsys.readouterr().out)
    assert list(res) == list(cli)
    assert {k: v for k, v in res.items() if k not in TIMED} == {
        k: v for k, v in cli.items() if k not in TIMED
    }


def test_result_reads_the_file_back(tmp_path):
    res = api.sweep(output=str(tmp_path / "g.csv"), grid="weight=3,k=2", progress=False)
    assert res.to_dict()["designs"] == 6 and res.to_dict()["mode"] == "grid"
    df = res.to_frame()
    assert len(df) == 6 and sorted(set(df.weight_n)) == pytest.approx([500.0, 950.0, 1400.0])


def test_unknown_keyword(tmp_path):
    with pytest.raises(InputError) as e:
        api.sweep(output=str(tmp_path / "x.csv"), n=3, colour="red")
    assert e.value.field == "colour"


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(n=5, weight="500,1400"), "weight"),  # bare numbers for a force
        (dict(n=5, sigma_f="1 m^2,5 m^2", sigma0="6 m^2,7 m^2"), "sigma_f"),
        (dict(n=5, v0="20 kg,30 kg"), "v0"),
        (dict(grid="weight=0"), "grid"),
        (dict(n=0), "n"),
        (dict(), "n"),
        (dict(n=5, chunk_size=0), "chunk_size"),
        (dict(n=5, density="1 kg/m^3", altitude="0 m,1 m"), "altitude"),
        (dict(n=5, log="mass"), "log"),
        (dict(n=5, scheduler_timeout="0 s"), "scheduler_timeout"),
    ],
)
def test_bad_value_names_the_field(tmp_path, kw, field):
    out = tmp_path / "bad.csv"
    with pytest.raises(InputError) as e:
        api.sweep(output=str(out), **kw)
    assert e.value.field == field
    assert not out.exists()


def test_config_errors_name_the_key(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("n = 10\n[ranges]\nv0 = ['1e9 m/s']\n")
    with pytest.raises(InputError) as e:
        api.sweep(output=str(tmp_path / "o.csv"), config=str(cfg))
    assert e.value.field == "config.ranges.v0"


def test_output_is_checked_first(tmp_path):
    with pytest.raises(InputError) as e:
        api.sweep(output=str(tmp_path / "o.txt"), n=3)
    assert e.value.field == "output"
