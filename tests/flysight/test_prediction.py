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
    # 0.90 +/- 0.058). Measured (issue 30's generator and predictor): 0.483 / 0.892; CRPS pooled
    # 0.1 % below climatology's, the populations from 7.1 % below to 3.9 % above it: these are
    # folders of strangers (a jumper and canopy each, all analysed as 190 lbf on 150 ft^2),
    # whose opening g follows their conditions weakly (beta median 0-0.2). The one-jumper
    # populations of issue 30 are scripts/round3_figures.py's (docs/flysight.md, round 3). The 5 %
    # bound per population is a regression guard set from that measurement.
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
        assert s["model"]["crps_g"] <= 1.05 * s["climatology"]["crps_g"]
    total = sum(ns)
    assert 0.40 <= sum(in50) / total <= 0.60
    assert 0.84 <= sum(in90) / total <= 0.96
    assert sum(crps_m) < sum(crps_c)


def _rows(g, v_ff, v0=None, k=0.08, rho=1.1):
    # minimal jump rows with an opening g, a v_ff and (optionally) a measured v0
    out = []
    for i, (gi, vi) in enumerate(zip(g, v_ff, strict=True)):
        d = _jump(i, "imu_lowpass", float(gi), float(gi))
        d["v_ff_m_s"] = float(vi)
        d["k"] = k
        d["inputs"]["density_kg_m3"] = rho
        if v0 is not None:
            d["stages_used"] = True
            d["stages"] = {"plateau_found": True, "t_ep_s": 1.5, "v0_m_s": float(v0[i])}
        out.append(d)
    return out


def test_choose_beta_recovers_the_carry_and_drops_a_carry_that_is_noise():
    # Outcomes made as exp(x_i + noise) with the log carry x_i - x_j: the learned beta is near
    # 1; outcomes independent of x: beta near 0 (the jumper's own climatology).
    from chute.flysight.prediction import choose_beta

    rng = np.random.default_rng(7)
    x = rng.normal(0.0, 0.3, 60)
    carry = x[:, None] - x[None, :]
    beta, crps = choose_beta(x + rng.normal(0.0, 0.05, 60) + 1.2, carry)
    assert 0.8 <= beta <= 1.2
    beta0, _ = choose_beta(rng.normal(1.2, 0.1, 60), carry)
    assert beta0 <= 0.2


def test_a_jumps_own_opening_g_never_enters_its_prediction():
    # Nested leave-one-out: jump 0's predictive ensemble (members and beta) is built from the
    # other jumps only, so changing its own opening g changes nothing of it.
    rng = np.random.default_rng(3)
    v_ff = rng.uniform(40.0, 55.0, 25)
    v0 = 20.0 + 0.2 * v_ff + rng.normal(0.0, 1.0, 25)
    g = 1.0 + 0.1 * v0 + rng.normal(0.0, 0.2, 25)
    rows = _rows(g, v_ff, v0)
    a = prediction(rows)["jumps"][0]
    rows[0]["opening_g"] = 9.0
    b = prediction(rows)["jumps"][0]
    for key in ("predicted_median_g", "interval_50_g", "interval_90_g", "beta"):
        assert a[key] == b[key]


@pytest.mark.parametrize("truth", ["canopy_release", "eq8", "linear_v_ff"])
def test_v0_model_chosen_by_the_data(truth):
    # v0 made by each model (plus 0.3 m/s scatter) over v_ff 35-55 m/s: the leave-one-out
    # error chooses that model (Eq. 8 from chute.core.inputs, t_ep 1.5 s, Sigma0 2 m^2).
    from chute.core.inputs import v0_from_early_pressurization
    from chute.flysight.prediction import _inputs, fit_v0_model

    rng = np.random.default_rng(11)
    v_ff = rng.uniform(35.0, 55.0, 40)
    model = {
        "canopy_release": np.full(40, 31.0),
        "eq8": np.array([v0_from_early_pressurization(v, 1.5, 2.0, 845.0, 1.1) for v in v_ff]),
        "linear_v_ff": 15.0 + 0.35 * v_ff,
    }[truth]
    rows = _rows(np.full(40, 3.5), v_ff, model + rng.normal(0.0, 0.3, 40))
    fit = fit_v0_model([_inputs(d, "imu_lowpass") for d in rows])
    assert fit.name == truth
    assert truth in fit.to_dict()["supported"] or fit.to_dict()["chosen"] == truth


def test_crps_with_observation_sd_is_the_integrated_squared_distance():
    # E|X-Y| - E|X-X'|/2 - E|Y-Y'|/2 equals the integral of (F - G)^2 for an ensemble F and a
    # normal observation G (Cramer's identity), computed here by quadrature; sd 0 gives the CRPS.
    from scipy.stats import norm

    from chute.flysight.prediction import crps_with_observation_sd

    m = np.array([2.8, 3.1, 3.3, 3.9, 4.4])
    y, sd = 3.5, 0.25
    from scipy.integrate import quad

    edges = [-np.inf, *np.sort(m), np.inf]  # F is constant between the members
    ref = sum(
        quad(lambda t, k=k: (k / m.size - norm.cdf(t, y, sd)) ** 2, a, b, epsabs=1e-12)[0]
        for k, (a, b) in enumerate(zip(edges[:-1], edges[1:], strict=True))
    )
    assert crps_with_observation_sd(m, y, sd) == pytest.approx(ref, abs=1e-9)
    assert crps_with_observation_sd(m, y, 0.0) == pytest.approx(crps_ensemble(m, y))


def test_the_plateau_carry_is_chosen_where_the_plateau_level_carries_the_peak():
    # Opening g made as 3.5 g x (plateau level / 1.7 g)^0.8 with 5 % scatter, v_ff unrelated:
    # the nested leave-one-out picks the plateau carry with beta near 0.8 and beats the
    # jumper's climatology; with the levels shuffled (no relation) beta stays near 0.
    rng = np.random.default_rng(5)
    n = 30
    level = rng.uniform(1.4, 2.1, n)
    g = 3.5 * (level / 1.7) ** 0.8 * np.exp(rng.normal(0.0, 0.05, n))
    rows = _rows(g, rng.uniform(40.0, 55.0, n), v0=np.full(n, 31.0))
    for d, z in zip(rows, level, strict=True):
        d["stages"]["plateau_level_g"] = float(z)
    p = prediction(rows)
    assert p["shrinkage"]["carries_used"]["plateau"] >= 25
    assert 0.6 <= p["shrinkage"]["beta_median"] <= 1.0
    assert p["scores"]["model"]["crps_g"] < 0.7 * p["scores"]["climatology"]["crps_g"]
    for d, z in zip(rows, rng.permutation(level), strict=True):
        d["stages"]["plateau_level_g"] = float(z)
    assert prediction(rows)["shrinkage"]["beta_median"] <= 0.2
