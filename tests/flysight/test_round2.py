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


def test_ramp_start_inverts_the_early_pressurization_ramp():
    # the drag area at line stretch that takes v_ff to v0 over t_ep (jump._ramp_start) is the one
    # the ramp was built with (fit.ep_v0, the compiled kernel's integration); with the ramp's
    # end unknown (no IMU) it grows EP_GROWTH times; an impossible v0 gives None
    from chute.flysight.fit import FixedInputs, ep_v0
    from chute.flysight.jump import EP_GROWTH, _ramp_start

    c = FixedInputs(845.0, 1.06, 1.9, 28.0, sigma_ls=1.1, sigma_sd=2.7)
    v0 = float(ep_v0(50.0, [2.0], c)[0])
    assert 25.0 < v0 < 45.0
    assert _ramp_start(50.0, 2.0, v0, 2.7, c) == pytest.approx(1.1, rel=1e-5)
    c2 = FixedInputs(845.0, 1.06, 1.9, 28.0, sigma_ls=1.1, sigma_sd=EP_GROWTH * 1.1)
    v2 = float(ep_v0(50.0, [2.0], c2)[0])
    assert _ramp_start(50.0, 2.0, v2, None, c) == pytest.approx(1.1, rel=1e-5)
    assert _ramp_start(50.0, 2.0, 60.0, 2.7, c) is None  # v0 above v_ff: no drag area gives it
    # a constant Sigma0 (no ramp) is Eq. 8
    from chute.core.inputs import v0_from_early_pressurization

    c0 = FixedInputs(845.0, 1.06, 1.9, 28.0)
    assert ep_v0(50.0, [2.0], c0)[0] == pytest.approx(
        v0_from_early_pressurization(50.0, 2.0, 1.9, 845.0, 1.06)
    )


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


def test_ramp_fit_recovers_a_linear_drag_area_ramp():
    # |f| = q(t) Sigma(t) with Sigma linear from line stretch (t = 0) to slider descent (t = 2 s)
    # and q = rho v^2 / 2 W for a speed falling 50 -> 32 m/s: the fitted ramp is the one built
    # (exact data: to 1e-9); a few outlying samples (a body swing) barely move it (Huber weights)
    from chute.flysight.stages import _ramp_fit

    t = np.linspace(0.35, 2.0, 40)
    v = 50.0 - 9.0 * t
    q = 0.5 * 1.06 * v**2 / 845.0
    s_ls, s_sd = 1.1, 2.7
    f = q * (s_ls + (s_sd - s_ls) * t / 2.0)
    got = _ramp_fit(t, f, q, 0.0, 2.0, 20.0)
    assert got[0] == pytest.approx(s_ls, rel=1e-9) and got[1] == pytest.approx(s_sd, rel=1e-9)
    noisy = f + np.random.default_rng(1).normal(0.0, 0.05, t.size)
    noisy[[5, 17, 30]] += 1.5
    got = _ramp_fit(t, noisy, q, 0.0, 2.0, 20.0)
    assert got[0] == pytest.approx(s_ls, rel=0.1) and got[1] == pytest.approx(s_sd, rel=0.05)
    assert 0.0 < got[2] < 0.2
    assert _ramp_fit(t[:4], f[:4], q[:4], 0.0, 2.0, 2.0) is None


def test_hinge_window_grows_until_the_breakpoint_is_bracketed():
    # a plateau, then a slow rise starting 2.0 s before its top (longer than HINGE_WINDOW):
    # the breakpoint is found at the rise's start, not at the first point of a 1.2 s window
    from chute.flysight.stages import HINGE_WINDOW, _hinge_search

    t = np.arange(0.35, 4.0, 1 / 13)
    t_b, end = 1.5, 3.5
    f = 1.7 + 0.4 * np.clip(t - t_b, 0.0, None) ** 2
    assert end - t_b > HINGE_WINDOW
    grid, _, _, _, _, i_b = _hinge_search(t, f, 0.35, end, end)
    assert grid[i_b] == pytest.approx(t_b, abs=0.02)
    assert i_b > 0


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
        api.synth(flysight=str(folder), n=30, population="real", seed=seed)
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


def test_reference_skill_on_the_opening_g_basis():
    # three predicted jumps on the reference's basis (one on another basis is left out): the
    # model's errors, the mean of the others and 1 + (g_ref - 1)(v_ff / v_ff_ref)^2, by hand
    from chute.flysight.population import _opening_g_skill

    b = "imu_raw_main_peak"
    ref = {"file": "r", "opening_g": 3.0, "model_opening_g": 3.3, "opening_g_basis": b}
    ref["v_ff_m_s"] = 40.0
    preds = [
        {"file": "a", "opening_g": 2.0, "model_opening_g": 2.5, "v_ff_m_s": 40.0},
        {"file": "b", "opening_g": 4.0, "model_opening_g": 3.5, "v_ff_m_s": 20.0},
        {"file": "c", "opening_g": 3.0, "model_opening_g": 3.1, "v_ff_m_s": 40.0},
        {"file": "d", "opening_g": 9.0, "model_opening_g": 1.0, "v_ff_m_s": 40.0},
    ]
    for p in preds[:3]:
        p["opening_g_basis"] = b
    preds[3]["opening_g_basis"] = "gnss_specific_force"
    pop = [ref] + preds
    out = _opening_g_skill(ref, preds, pop)
    assert out["n"] == 3 and out["opening_g_basis"] == b
    assert out["model"]["median_abs_error_g"] == pytest.approx(0.5)
    assert out["model"]["mean_error_g"] == pytest.approx((0.5 - 0.5 + 0.1) / 3)
    # others on the basis: a -> mean(3, 4, 3), b -> mean(3, 2, 3), c -> mean(3, 2, 4)
    loo = np.array([10 / 3, 8 / 3, 3.0]) - np.array([2.0, 4.0, 3.0])
    assert out["baseline_mean_of_others"]["median_abs_error_g"] == pytest.approx(
        np.median(np.abs(loo))
    )
    scaled = np.array([3.0, 1.0 + 2.0 * 0.25, 3.0]) - np.array([2.0, 4.0, 3.0])
    assert out["baseline_v_ff_squared"]["mean_abs_error_g"] == pytest.approx(
        np.mean(np.abs(scaled))
    )
    assert out["reference_model_over_measured"] == pytest.approx(1.1)
    # the model's 0.5 g against the mean of the others' 4/3 g and the v_ff^2 scaling's 1.0 g
    assert out["beats_both_baselines"] is True
    worse = [{**p, "model_opening_g": p["opening_g"] + 1.5} for p in preds]
    assert _opening_g_skill(ref, worse, [ref] + worse)["beats_both_baselines"] is False
    assert _opening_g_skill({**ref, "opening_g_basis": None}, preds, pop)["n"] == 0
