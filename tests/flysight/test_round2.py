"""Issue 21 round 2: measured stages held in the fit, opening_g, plausibility, prediction."""

import json

import numpy as np
import pytest

from chute.flysight.plausibility import check
from chute.flysight.prediction import crps_ensemble, interval, prediction

FS2 = "tests/data/flysight/ssscoring-fs2"


def test_crps_and_interval():
    m = np.linspace(0.0, 1.0, 101)
    assert crps_ensemble(np.full(5, 2.0), 2.0) == pytest.approx(0.0)
    assert crps_ensemble(m, 0.5) < crps_ensemble(m, 2.0)
    lo, hi = interval(np.arange(1.0, 40.0), 0.9)
    assert lo == pytest.approx(2.0) and hi == pytest.approx(38.0)


def test_plausibility_flags():
    ok = check(k=0.05, r_p=1500, sigma0=20 * 0.0929, t_ep=1.5, canopy_label="Sabre 150",
               sigma_f=28.0)  # fmt: skip
    assert ok.plausible and not ok.failed
    bad = check(k=0.0005, r_p=4.8, sigma0=1.0, t_ep=0.0, canopy_label="Sabre 150", sigma_f=28.0)
    assert not bad.plausible
    assert set(bad.failed) == {"k", "r_p", "t_ep"}
    assert len(bad.notes) == 3


def test_fs2_json_keys():
    from chute import api

    d = api.flysight(track=f"{FS2}/TRACK.CSV", sensor=f"{FS2}/SENSOR.CSV", weight="190 lbf",
                     area="120 ft^2").to_dict()  # fmt: skip
    for key in ("opening_g", "opening_g_basis", "model_opening_g", "main_peak_time_error_s",
                "stages", "plausible", "plausibility", "main_peak_error_sensor",
                "main_peak_error", "imu_main_peak_g_smoothed"):  # fmt: skip
        assert key in d
    assert d["opening_g_basis"] == "imu_raw_main_peak"
    assert d["opening_g"] == pytest.approx(d["imu_main_peak_g"])
    assert d["stages"]["basis"] == "imu"
    assert abs(d["main_peak_time_error_s"]) < 0.6


@pytest.mark.slow
def test_prediction_calibrated_on_real_like_population(tmp_path):
    from chute import api

    api.synth(flysight=str(tmp_path), n=40, population="real", seed=2100)
    out = api.flysight(track=str(tmp_path), weight="190 lbf", area="150 ft^2", workers=2)
    d = json.loads(json.dumps(out.to_dict()))
    p = d["prediction"]
    assert p["n"] >= 38
    s = p["scores"]["model"]
    assert 0.85 <= s["coverage_90"] <= 0.95
    assert 0.40 <= s["coverage_50"] <= 0.60
    assert s["crps_g"] < p["scores"]["climatology"]["crps_g"]
    assert prediction(d["jumps"])["n"] == p["n"]
    # the fit held to the measured stages (issue 21): the model's largest load in slider descent
    # (19 of 40 before), K near the generator's (the catalog's 0.08 at the median; it was 0.004)
    jumps = [j for j in d["jumps"] if not j.get("error")]
    assert np.mean([j["model_peak_at"] == "slider_descent" for j in jumps]) >= 0.8
    assert 0.04 <= d["summary"]["k"]["median"] <= 0.16
    ms = d["summary"]["model_selection"]
    assert ms["overall_winner"] == "ipm" and ms["reproduces_main_peak"]["ipm"] >= 10
