"""chute.api.dispersion: the library face of ``chute dispersion``."""

import json

import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError

SCENARIO = {"weight": "normal(205 lbf, 15 lbf)", "k": "lognormal(0.0786, 0.3)"}
SMALL = {"n": 2000, "seed": 3, "sensitivity_n": 64, "human_n": 0}


def _strip(d: dict) -> dict:
    d = dict(d)
    d.pop("seconds")  # wall time
    return d


def test_to_dict_is_the_cli_json(capsys):
    res = api.dispersion(
        **SCENARIO, **SMALL, limit=["5 g", "6 g"], rank_correlation=["weight,k=0.3"]
    )
    argv = ["dispersion", "--weight", SCENARIO["weight"], "--k", SCENARIO["k"]]
    argv += ["--n", "2000", "--seed", "3", "--sensitivity-n", "64", "--human-n", "0"]
    argv += ["--limit", "5 g", "--limit", "6 g", "--rank-correlation", "weight,k=0.3", "--json"]
    assert main(argv) == 0
    assert _strip(res.to_dict()) == _strip(json.loads(capsys.readouterr().out))


def test_defaults_live_in_the_signature():
    d = api.defaults(api.dispersion)
    assert d["n"] == 10_000 and d["seed"] == 0 and d["chunk_size"] == 1 << 20
    assert d["sensitivity_n"] == 1 << 14 and d["scheduler_timeout"] == "30 s"
    assert d["limit"] == () and d["altitude_loss"] is True


def test_tables_plot_and_progress():
    seen = []
    res = api.dispersion(
        k=SCENARIO["k"], **SMALL, limit="5 g", chunk_size=500, progress=seen.append
    )
    assert seen == [500] * 4
    pct = res.to_frame()
    assert list(pct.columns) == [50.0, 90.0, 99.0, 99.9] and "a_max_g" in pct.index
    assert pct.loc["a_max_g", 50] == res.percentiles["a_max_g"]["50"]
    assert pct.loc["a_max_g", 99.9] == res.percentiles["a_max_g"]["99.9"]
    exc = res.to_frame("exceedance")
    assert exc["limit_g"].tolist() == [5.0] and exc["n"].iloc[0] == res.counts["ok"]
    assert res.to_frame("sensitivity").index.tolist() == ["k"]
    axs = res.plot()
    assert len(axs) == 3 and axs[0].get_xlabel() == "a_max [g]"
    with pytest.raises(InputError) as e:
        res.to_frame("nope")
    assert e.value.field == "table"


def test_config_file_gives_what_the_call_does_not(tmp_path):
    cfg = tmp_path / "d.toml"
    cfg.write_text(
        'n = 500\nseed = 5\nlimits = ["5 g"]\nsensitivity_n = 0\nhuman_n = 0\n'
        '[scenario]\nweight = "normal(205 lbf, 15 lbf)"\nk = "lognormal(0.0786, 0.3)"\n'
    )
    d = api.dispersion(config=str(cfg), seed=7, k="0.07").to_dict()
    assert d["n"] == 500 and d["seed"] == 7 and list(d["inputs"]) == ["weight"]
    assert d["exceedance"][0]["limit_g"] == 5.0 and d["sensitivity"] == {}
    cfg.write_text("m = 3\n")
    with pytest.raises(InputError) as e:
        api.dispersion(config=str(cfg))
    assert e.value.field == "config" and "'m'" in e.value.message


def test_unknown_keyword_is_an_input_error():
    with pytest.raises(InputError) as e:
        api.dispersion(wieght="205 lbf")
    assert e.value.field == "wieght"


@pytest.mark.parametrize(
    "kwargs,field",
    [
        ({"weight": "normal(205 lbf)"}, "weight"),
        ({"weight": "normal(205 lbf, 15 lbf, lo=250)"}, "weight"),
        ({"canopy": "normal(1, 2)"}, "canopy"),
        ({"n": 0}, "n"),
        ({"n": "many"}, "n"),
        ({"seed": -1}, "seed"),
        ({"limit": ["5 m"]}, "limit"),
        ({"chunk_size": -1}, "chunk_size"),
        ({"sensitivity_n": -1}, "sensitivity_n"),
        ({"human_n": -1}, "human_n"),
        ({"rank_correlation": ["k,weight=0.2"]}, "rank_correlation"),
        ({"scheduler_timeout": "3"}, "scheduler_timeout"),
        ({"dsigma0": "1 m^2/s"}, "dsigma0"),
        ({"v_ff": "uniform(35 m/s, 42 m/s)", "v0": "40 m/s"}, "v0"),
        ({"density": "1.1 kg/m^3", "altitude": "1000 m"}, "density"),
    ],
)
def test_bad_values_name_the_api_field(kwargs, field):
    kwargs = {"k": "normal(0.08, 0.01)", "n": 10, "human_n": 0, **kwargs}
    with pytest.raises(InputError) as e:
        api.dispersion(**kwargs)
    assert e.value.field == field, e.value
    assert not e.value.field.startswith("-")
