"""chute.flysight.prediction: the leave-one-out prediction of each jump's opening g (ensembles,
intervals, CRPS, the common basis of a mixed population, calibration on real-like populations)."""

import json

import numpy as np
import pytest

from chute.flysight.prediction import crps_ensemble, interval, prediction


def test_crps_and_interval():
    m = np.linspace(0.0, 1.0, 101)
    assert crps_ensemble(np.full(5, 2.0), 2.0) == pytest.approx(0.0)
    assert crps_ensemble(m, 0.5) < crps_ensemble(m, 2.0)
    lo, hi = interval(np.arange(1.0, 40.0), 0.9)
    assert lo == pytest.approx(2.0) and hi == pytest.approx(38.0)


@pytest.mark.slow
def test_prediction_calibrated_on_real_like_population(tmp_path):
    from chute import api

    api.synth(output=str(tmp_path), format="flysight", n=40, population="real", seed=2100)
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


def _jump(i: int, basis: str, g: float, g_gnss: float) -> dict:
    # a minimal jump JSON row for chute.flysight.prediction (fields it reads)
    return {
        "file": f"j{i}", "opening_g": g, "opening_g_basis": basis, "opening_g_gnss": g_gnss,
        "v_ff_m_s": 50.0 + i % 3, "t_ep_s": 1.5, "k": 0.08, "sigma0_model_m2": 2.0,
        "inputs": {"density_kg_m3": 1.1, "weight_n": 845.0, "sigma0_m2": 2.0},
    }  # fmt: skip


def test_prediction_compares_a_mixed_population_on_the_gnss_basis():
    # Five GNSS-only jumps and one with an IMU whose raw peak (5 g) is far above its GNSS-basis
    # value (3 g): the IMU jump is predicted, and predicts, on the GNSS basis; with one basis
    # throughout, that basis is used.
    from chute.flysight.prediction import common_basis

    gnss = [_jump(i, "gnss_specific_force", 2.8 + 0.1 * i, 2.8 + 0.1 * i) for i in range(5)]
    imu = _jump(5, "imu_raw_main_peak", 5.0, 3.0)
    p = prediction([*gnss, imu])
    assert p["opening_g_basis_used"] == "gnss_specific_force"
    assert p["opening_g_bases"] == ["gnss_specific_force", "imu_raw_main_peak"]
    row = next(r for r in p["jumps"] if r["file"] == "j5")
    assert row["opening_g"] == 3.0
    # no member of any ensemble is the IMU's 5 g
    assert max(max(r["interval_90_g"]) for r in p["jumps"]) < 4.0
    assert common_basis(gnss) == "gnss_specific_force"
    assert common_basis([imu] * 5) == "imu_raw_main_peak"
    assert prediction([imu] * 5)["opening_g_basis_used"] == "imu_raw_main_peak"


def test_prediction_carries_measured_v0_between_jumps_with_plateaus():
    # With both jumps' v0 measured (a plateau), the member is g_j times Eq. 11 at v0_i over
    # Eq. 11 at v0_j (K and W jump j's; Eq. 10's R_p): computed here from chute.core.ipm.r_p.
    from chute.core.constants import G0
    from chute.core.ipm import r_p
    from chute.flysight.prediction import ensembles

    rows = []
    for i, v0 in enumerate((30.0, 32.0, 34.0, 31.0, 33.0)):
        d = _jump(i, "imu_raw_main_peak", 3.5 + 0.1 * i, 3.0)
        d["stages_used"] = True
        d["stages"] = {"plateau_found": True, "t_ep_s": 2.0, "v0_m_s": v0, "sigma0_m2": 1.8}
        rows.append(d)
    xs, ens = ensembles(rows)

    def peak(v0):
        return 1.0 + 0.360 * r_p(1.1, 0.08, v0, 845.0, G0) ** 0.332

    expect = rows[1]["opening_g"] * peak(30.0) / peak(32.0)
    assert ens["model"][0, 0] == pytest.approx(expect, rel=1e-12)
    # a jump without a plateau is carried by Eq. 8 from v_ff as before: v_ff matters again
    rows[0]["stages"]["plateau_found"] = False
    _, ens2 = ensembles(rows)
    assert ens2["model"][0, 0] != pytest.approx(expect, rel=1e-6)


@pytest.mark.slow
def test_prediction_calibrated_when_pooled_over_independent_populations(tmp_path):
    # One folder's coverage scatters widely (a calibrated 50 % interval covers 40-60 % of 30
    # jumps with probability 0.80 only), so calibration is checked on 8 independent real-like
    # populations of 30 pooled (seeds 100 apart: chute synth gives jump i of seed s the seed
    # s + i): 240 leave-one-out predictions, the bands 3 binomial sigmas (0.50 +/- 0.097,
    # 0.90 +/- 0.058). Measured: 0.517 / 0.908, CRPS 0.447 g against climatology's 0.484 g.
    from chute import api

    in50, in90, crps_m, crps_c, ns = [], [], [], [], []
    for seed in range(10000, 10800, 100):
        folder = tmp_path / str(seed)
        api.synth(output=str(folder), format="flysight", n=30, population="real", seed=seed)
        d = api.flysight(track=str(folder), weight="190 lbf", area="150 ft^2", workers=2)
        p = d.to_dict()["prediction"]
        s = p["scores"]
        in50.append(s["model"]["coverage_50"] * p["n"])
        in90.append(s["model"]["coverage_90"] * p["n"])
        crps_m.append(s["model"]["crps_g"] * p["n"])
        crps_c.append(s["climatology"]["crps_g"] * p["n"])
        ns.append(p["n"])
        assert p["n"] >= 28
    total = sum(ns)
    assert 0.40 <= sum(in50) / total <= 0.60
    assert 0.84 <= sum(in90) / total <= 0.96
    assert sum(crps_m) < sum(crps_c)
