"""``chute.api.compare``: the library face of ``chute compare``."""

import json

import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError
from chute.units import ureg


@pytest.fixture(scope="module")
def default():
    return api.compare()


@pytest.mark.parametrize(
    "kwargs, argv",
    [
        ({}, []),
        (
            {
                "weight": "190 lbf",
                "n_fill": "6",
                "j": 1.5,
                "fill_fraction": 0.5,
                "onset_filter": "5 Hz",
                "limit_opening_time": "2 s",
                "limit_altitude_loss": "300 ft",
            },
            [
                "--weight=190 lbf",
                "--n-fill=6",
                "--j=1.5",
                "--fill-fraction=0.5",
                "--onset-filter=5 Hz",
                "--limit-opening-time=2 s",
                "--limit-altitude-loss=300 ft",
            ],
        ),
        (
            {"canopy": "Sabre 120", "canopy_type": "conical", "n_fill": 7, "c_x": "1.2"},
            ["--canopy=Sabre 120", "--canopy-type=conical", "--n-fill=7", "--c-x=1.2"],
        ),
    ],
)
def test_to_dict_is_the_cli_json(kwargs, argv, capsys, default):
    result = default if not kwargs else api.compare(**kwargs)
    assert main(["compare", *argv, "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    # through the CLI's serializer, so that nan -> null compares equal
    from chute.io.jsonout import dumps

    assert json.loads(dumps(result.to_dict())) == cli


def test_to_frame_and_plot(default):
    df = default.to_frame()
    assert list(df.index) == ["ipm", "pflanz", "knacke", "power_law"]
    assert list(df.columns) == ["a_max_g", "t_max_s", "opening_time_s", "force_n"]
    assert df.loc["ipm", "a_max_g"] == default.method("ipm").a_max_g
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    assert default.plot(ax=ax) is ax
    assert ax.get_lines()
    plt.close(fig)


def test_quantities_and_imperial_agree():
    si = api.compare(weight="912 N", n_fill=9)
    imp = api.compare(weight=ureg().Quantity(205.03, "lbf"), n_fill="9")
    for a, b in zip(si.methods, imp.methods, strict=True):
        assert a.a_max_g == pytest.approx(b.a_max_g, rel=1e-4)
    assert si.classical["n_fill"] == 9.0


def test_unknown_keyword_names_it():
    with pytest.raises(InputError) as exc:
        api.compare(nfill=8)
    assert exc.value.field == "nfill"
    with pytest.raises(InputError) as exc:
        api.compare({"n_fill": 8})
    assert exc.value.field == "scenario"


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"n_fill": 1e308}, "n_fill"),  # t_f = n D_0 / v_s overflows
        ({"n_fill": -1}, "n_fill"),
        ({"j": 0}, "j"),
        ({"c_x": "1 m"}, "c_x"),
        ({"fill_fraction": 1.5}, "fill_fraction"),
        ({"onset_filter": 3}, "onset_filter"),
        ({"limit_opening_time": "3 m"}, "limit_opening_time"),
        ({"canopy_type": "kite"}, "canopy_type"),
        ({"canopy_type": 3}, "canopy_type"),
        ({"canopy_type": "conical"}, "n_fill"),  # the table has no n for it
        ({"weight": "190"}, "weight"),
        ({"riser": "/nonexistent.csv"}, "riser"),
        ({"flysight": "/nonexistent.csv"}, "flysight"),
        ({"riser": "a.csv", "flysight": "b.csv"}, "flysight"),
        ({"v0": "38 m/s", "riser": "a.csv"}, "v_ff"),
    ],
)
def test_bad_value_names_the_api_field(kwargs, field):
    with pytest.raises(InputError) as exc:
        api.compare(**kwargs)
    assert exc.value.field == field
    assert not exc.value.message.startswith("--")


def test_compare_method_options_are_compare_keywords_besides_scenario_and_measured():
    import inspect

    from chute import api

    params = inspect.signature(api.compare).parameters
    assert set(api.COMPARE_METHOD_OPTIONS) <= set(params)
    measured = {"riser", "flysight", "sensor", "payload_mass"}
    assert not measured & set(api.COMPARE_METHOD_OPTIONS)
    assert {"n_fill", "j", "c_x", "onset_filter", "limit_altitude_loss"} <= set(
        api.COMPARE_METHOD_OPTIONS
    )
