"""``chute compare`` and the ``human`` block of ``chute simulate --json`` (issue 11 interface)."""

import json
from pathlib import Path

import pytest

from chute.cli.main import main

HUMAN_KEYS = {
    "peak_g",
    "time_above_3g_s",
    "time_above_5g_s",
    "onset_rate_g_s",
    "dri",
    "opening_time_s",
    "altitude_loss_m",
}
METHOD_KEYS = {"name", "a_max_g", "t_max_s", "opening_time_s", "force_n", "assumptions"}
FS2 = Path(__file__).parents[1] / "data" / "flysight" / "ssscoring-fs2"


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


@pytest.fixture(scope="module")
def compare_json():
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["compare", "--json"]) == 0
    return json.loads(buf.getvalue())


def test_compare_json_interface(compare_json):
    d = compare_json
    assert [m["name"] for m in d["methods"]] == ["ipm", "pflanz", "knacke", "power_law"]
    for m in d["methods"]:
        assert METHOD_KEYS <= set(m)
        assert m["assumptions"] and all(isinstance(a, str) for a in m["assumptions"])
    assert {"n_fill", "c_x", "j"} <= set(d["equivalent"])
    assert set(d["human"]) == HUMAN_KEYS


def test_compare_ipm_row_is_the_simulate_answer(compare_json, capsys):
    sim = _json(capsys, ["simulate", "--json"])
    ipm = compare_json["methods"][0]
    assert ipm["a_max_g"] == pytest.approx(sim["a_max_g"], rel=1e-12)
    assert ipm["t_max_s"] == pytest.approx(sim["t_max_s"], rel=1e-12)
    assert set(sim["human"]) == HUMAN_KEYS
    assert sim["human"] == pytest.approx(compare_json["human"], rel=1e-12)
    # opening from line stretch: t_ep + t_f (fill fraction 1)
    assert sim["human"]["opening_time_s"] == pytest.approx(
        sim["inputs"]["t_ep_s"] + sim["t_f_s"], rel=1e-9
    )


def test_compare_table_plot_and_limits(tmp_path, capsys):
    png = tmp_path / "c.png"
    rc = main(
        [
            "compare",
            "--plot",
            str(png),
            "--limit-opening-time",
            "2 s",
            "--limit-altitude-loss",
            "300 ft",
        ]
    )
    out = capsys.readouterr().out
    assert rc == 0 and png.stat().st_size > 10_000
    assert "IPM-equivalent constants" in out and "power_law" in out
    assert "opening_time_s: EXCEEDS your limit 2 s" in out  # 2.06 s on the reference
    assert "altitude_loss_m: within your limit 91.44 m" in out  # 76.9 m < 300 ft


def test_compare_riser(tmp_path, capsys):
    assert main(["synth", str(tmp_path / "j.csv"), "--seed", "5"]) == 0
    capsys.readouterr()
    d = _json(capsys, ["compare", "--riser", str(tmp_path / "j.csv"), "--json"])
    m = d["measured"]
    assert set(m["human"]) == HUMAN_KEYS
    # the synthetic jump is the reference IPM opening plus sensor noise and line dynamics
    assert m["a_max_g"] == pytest.approx(d["methods"][0]["a_max_g"], rel=0.06)


def test_compare_flysight(capsys):
    d = _json(
        capsys,
        [
            "compare",
            "--flysight",
            str(FS2 / "TRACK.CSV"),
            "--sensor",
            str(FS2 / "SENSOR.CSV"),
            "--json",
        ],
    )
    m = d["measured"]
    assert m["source"].startswith("flysight") and set(m["human"]) == HUMAN_KEYS
    assert m["human"]["altitude_loss_m"] > 0 and m["human"]["opening_time_s"] > 0


@pytest.mark.parametrize(
    "argv, field",
    [
        (["--n-fill", "-1"], "--n-fill"),
        (["--j", "0"], "--j"),
        (["--fill-fraction", "1.5"], "--fill-fraction"),
        (["--canopy-type", "kite"], "--canopy-type"),
        (["--canopy-type", "conical"], "--n-fill"),
        (["--limit-opening-time", "3"], "--limit-opening-time"),
        (["--riser", "/nonexistent.csv"], "--riser"),
    ],
)
def test_compare_bad_input_one_line(argv, field, capsys):
    assert main(["compare", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and field in err


def test_simulate_human_with_v0_and_fill_fraction(capsys):
    d = _json(capsys, ["simulate", "--json", "--v0", "38 m/s"])
    # no v_ff/t_ep: the opening is timed from the start of slider descent to Sigma_f
    assert d["human"]["opening_time_s"] == pytest.approx(d["t_f_s"], rel=1e-9)
    full = _json(capsys, ["compare", "--json"])["human"]
    part = _json(capsys, ["compare", "--json", "--fill-fraction", "0.5"])["human"]
    assert part["opening_time_s"] < full["opening_time_s"]
    assert part["altitude_loss_m"] < full["altitude_loss_m"]
    assert part["dri"] == full["dri"]  # the fraction changes the interval, not the history


def test_compare_flysight_measured_peak_is_opening_g(capsys):
    from chute import api

    argv = ["compare", "--flysight", str(FS2 / "TRACK.CSV"), "--sensor", str(FS2 / "SENSOR.CSV")]
    m = _json(capsys, [*argv, "--json"])["measured"]
    og = api.flysight(track=str(FS2 / "TRACK.CSV"), compare_models="none").to_dict()
    # the low-pass of the samples is the same; the sampling bias subtracted from it is drawn on
    # each analysis' own fit (compare's canopy inputs are not flysight's), a small part of the sd
    assert m["opening_g"] == pytest.approx(og["opening_g"], abs=0.1 * og["opening_g_sd"])
    assert m["opening_g_basis"] == og["opening_g_basis"] == "imu_lowpass_0.25s"  # issue 30 item 5
    assert m["a_max_g"] == pytest.approx(m["opening_g"] - 1.0)
    assert "opening g - 1 g (IMU |f| 0.25 s moving-mean peak" in m["a_max_g_basis"]
    assert m["a_max_g_incl_line_stretch_spike"] >= m["a_max_g"]
    assert main(argv) == 0
    assert "a_max: opening g - 1 g" in capsys.readouterr().out
