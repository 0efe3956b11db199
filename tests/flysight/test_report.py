"""chute.flysight.report: the JSON of one jump (its keys, the uncertainties' legacy keys and
their _sd twins) and of a folder's per-jump rows."""

import math
import warnings
from pathlib import Path

import pytest

DATA = Path(__file__).parents[1] / "data" / "flysight"
FS2 = DATA / "ssscoring-fs2"
FS1 = DATA / "ssscoring-fs1"

#: Legacy uncertainty keys of a jump's JSON and their _sd twins.
TWINS = {
    "t_ep_sigma_s": "t_ep_sd_s",
    "v0_sigma_m_s": "v0_sd_m_s",
    "k_sigma": "k_sd",
    "t_ls_sigma_s": "t_ls_sd_s",
}


def test_fs2_json_keys():
    from chute import api

    d = api.flysight(track=str(FS2 / "TRACK.CSV"), sensor=str(FS2 / "SENSOR.CSV"), weight="190 lbf",
                     area="120 ft^2").to_dict()  # fmt: skip
    for key in ("opening_g", "opening_g_basis", "model_opening_g", "main_peak_time_error_s",
                "stages", "plausible", "plausibility", "main_peak_error_sensor",
                "main_peak_error", "imu_main_peak_g_smoothed"):  # fmt: skip
        assert key in d
    # issue 30 item 5: the basis is the 0.25 s low-pass (the raw main peak was it before); the
    # raw maximum keeps its own key, the low-pass less its sampling bias is the opening g
    assert d["opening_g_basis"] == "imu_lowpass_0.25s"
    assert d["opening_g_raw"] == pytest.approx(d["imu_main_peak_g"])
    smp = d["opening_g_sampling"]
    assert d["opening_g"] == pytest.approx(smp["estimate_g"] - smp["bias_g"])
    assert d["opening_g_sd"] == smp["sd_g"] and d["opening_g_sd"] > 0.0
    assert d["stages"]["basis"] == "imu"
    assert abs(d["main_peak_time_error_s"]) < 0.6


def _same(a, b) -> bool:
    return a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b))


def test_uncertainty_keys_have_sd_twins_beside_them():
    from chute.flysight.report import analyse_flysight

    rep = analyse_flysight(FS2 / "TRACK.CSV", FS2 / "SENSOR.CSV", weight="190 lbf")
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        d = rep.to_dict()
    f = rep.jump.fit
    keys = list(d)
    for old, new in TWINS.items():
        assert _same(d[old], d[new]) and keys.index(new) == keys.index(old) + 1
    assert (d["k_sd"], d["t_ep_sd_s"], d["v0_sd_m_s"], d["t_ls_sd_s"]) == (
        f.k_sd,
        f.t_ep_sd,
        f.v0_sd,
        f.t_ls_sd,
    )
    assert d["k_sd"] > 0 and d["t_ep_sd_s"] > 0
    assert d["stages"]["t_ep_sd_s"] == d["stages"]["t_ep_sigma_s"]


def test_half_width_default_is_the_one_constant():
    from chute.flysight.report import _parse_common
    from chute.flysight.types import HALF_WIDTH, DetectionSettings

    assert _parse_common({})[0] == HALF_WIDTH == DetectionSettings().half_width == 0.25
    assert _parse_common({"half_width": "0.4 s"})[0] == pytest.approx(0.4)


@pytest.mark.slow
def test_folder_rows_carry_the_sd_twins():
    from chute import api

    out = api.flysight(track=str(FS1), weight="190 lbf", workers=1).to_dict()
    rows = [j for j in out["jumps"] if not j.get("error")]
    assert rows
    for j in rows:
        for old, new in TWINS.items():
            assert _same(j[old], j[new])


def test_report_follows_the_result_protocol(tmp_path):
    """plot(ax) takes one Axes (the speed panel) or the (speed, specific force) pair, and save()
    writes the --plot figure in the suffix's format (file signatures) and refuses another."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from chute import api
    from chute.errors import InputError

    here = Path(__file__).resolve().parents[1] / "data" / "flysight" / "ssscoring-fs2"
    rep = api.flysight(track=str(here / "TRACK.CSV"))
    _, one = plt.subplots()
    assert rep.plot(ax=one) is one and one.get_ylabel() == "speed [m/s]"
    _, pair = plt.subplots(1, 2)
    rep.plot(ax=pair)
    assert pair[1].get_ylabel() == "specific force |f| [g]"
    with pytest.raises(InputError) as e:
        rep.plot(ax="x")
    assert e.value.field == "ax"
    rep.save(tmp_path / "j.png")
    rep.save(tmp_path / "j.svg")
    assert (tmp_path / "j.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (tmp_path / "j.svg").read_bytes()[:400]
    with pytest.raises(InputError):
        rep.save(tmp_path / "j.txt")
    assert not (tmp_path / "j.txt").exists()
    plt.close("all")


def test_description_keys_and_the_summary_counts():
    from chute.flysight.population import summary
    from chute.flysight.report import analyse_flysight

    rep = analyse_flysight(FS2 / "TRACK.CSV", FS2 / "SENSOR.CSV", weight="190 lbf")
    d = rep.to_dict()
    desc = rep.jump.description
    assert (d["described"], d["not_described"], d["described_by"], d["k_full_fit"]) == (
        desc.described, desc.not_described, desc.method, desc.k_full_fit
    )  # fmt: skip
    assert d["usable_for_prediction"] == (d["described"] and d["plausible"])
    # a described jump's model opening g is within +/- 20 % of the measured one, K inside its
    # physical range (the plausibility's stated one) and not at a bound
    if d["described"]:
        assert abs(d["model_opening_g"] / d["opening_g"] - 1.0) <= 0.2 and d["at_bound"] == []
        lo, hi = d["plausibility"]["ranges"]["k"]
        assert lo <= d["k"] <= hi
    # the summary counts what each jump says: this one, and a copy that is not described
    other = {**d, "described": False, "not_described": "x", "usable_for_prediction": False}
    s = summary([d, other, {"file": "bad", "error": "no opening"}])
    assert s["n_described"] == int(d["described"])
    assert s["n_plausible"] == 2 * int(d["plausible"])
    assert s["n_usable_for_prediction"] == int(d["usable_for_prediction"])
