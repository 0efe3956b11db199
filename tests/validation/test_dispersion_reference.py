"""Dispersion statistics against independent references.

- percentiles and exceedance counts against a plain loop of chute.solve_ipm (DOP853, rtol 1e-11)
  over the same samples, with NumPy's percentile;
- the altitude loss against an independent solve_ivp integration of the dimensional equations
  (early pressurization at constant Sigma0, then Eqs. 1 and 6) with a distance state;
- the samplers against scipy.stats distributions (Kolmogorov-Smirnov);
- the Wilson interval's coverage by repetition, against a "true" p from a 100x larger run;
- the Sobol' estimator against the Ishigami function's analytic indices (Ishigami & Homma 1990;
  values as in Saltelli et al., Global Sensitivity Analysis: The Primer, 2008).
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy import stats
from scipy.integrate import solve_ivp

from chute import IPMParameters, solve_ipm
from chute.core.constants import G0
from chute.studies.dispersion import run as dp
from chute.studies.dispersion.inputs import spec_from_scenario
from chute.studies.dispersion.stats import sobol_indices, wilson_interval

SCENARIO = {
    "weight": "normal(205 lbf, 15 lbf)",
    "v_ff": "uniform(150 ft/s, 190 ft/s)",
    "k": "lognormal(0.0786, 0.3)",
    "altitude": "uniform(0 ft, 12000 ft)",
}


def _samples(spec, n):
    return dp.scenario_arrays(spec, dp.uniforms(spec, 0, n))


@pytest.mark.slow
def test_percentiles_and_exceedance_match_a_plain_solve_ipm_loop():
    n = 150
    spec = spec_from_scenario(SCENARIO, n=n, seed=3, limits=["4 g", "5 g"])
    res = dp.run_dispersion(spec, sensitivity_n=0, keep_values=True)
    x = _samples(spec, n)
    a, tm, tf = [], [], []
    for i in range(n):
        p = IPMParameters(
            **{
                name: float(np.broadcast_to(x[name], (n,))[i])
                for name in ("weight", "density", "v0", "k", "sigma0", "sigma_f")
            }
        )
        s = solve_ipm(p)
        a.append(s.a_max_g)
        tm.append(s.t_max_s)
        tf.append(s.t_f_s)
    a, tm, tf = map(np.array, (a, tm, tf))
    assert res.counts["ok"] == n
    for q in (50, 90, 99, 99.9):
        k = f"{q:g}"
        assert res.percentiles["a_max_g"][k] == pytest.approx(np.percentile(a, q), rel=1e-8)
        assert res.percentiles["t_max_s"][k] == pytest.approx(np.percentile(tm, q), rel=1e-7)
        assert res.percentiles["t_f_s"][k] == pytest.approx(np.percentile(tf, q), rel=1e-8)
        t_open = np.percentile(x["t_ep"] + tf, q)
        assert res.percentiles["opening_time_s"][k] == pytest.approx(t_open, rel=1e-8)
    for e, lim in zip(res.exceedance, (4.0, 5.0), strict=True):
        assert e["count"] == int(np.sum(a > lim)) and e["n"] == n
        assert e["p"] == pytest.approx(np.mean(a > lim))


def _reference_loss(w, rho, v_ff, t_ep, s0, sf, k, m=None):
    m = w / G0 if m is None else m
    ep = solve_ivp(
        lambda t, y: [(w - 0.5 * rho * s0 * y[0] ** 2) / m, y[0]],
        (0.0, t_ep),
        [v_ff, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
    )
    v0, z_ep = ep.y[0, -1], ep.y[1, -1]

    def rhs(t, y):
        v, sig, ds, z = y
        return [(w - 0.5 * rho * sig * v * v) / m, ds, k * v * v, v]

    end = lambda t, y: y[1] - sf  # noqa: E731
    end.terminal = True
    sd = solve_ivp(
        rhs, (0, 50), [v0, s0, 0.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-12, events=end
    )
    return z_ep + sd.y_events[0][0][3]


def test_altitude_loss_matches_an_independent_integration():
    n = 12
    spec = spec_from_scenario(SCENARIO, n=n, seed=5)
    res = dp.run_dispersion(spec, sensitivity_n=0, keep_values=True)
    x = _samples(spec, n)
    loss = res.values["altitude_loss_m"]
    for i in range(n):
        ref = _reference_loss(
            x["weight"][i],
            x["density"][i],
            x["v_ff"][i],
            x["t_ep"][i],
            x["sigma0"][i],
            x["sigma_f"][i],
            x["k"][i],
        )
        # slider descent: the batch solver's distance series (relative error ~1e-11, see
        # test_batch_distance.py); early pressurization: the closed form of Eq. 8's fall
        assert loss[i] == pytest.approx(ref, rel=1e-9)


def test_altitude_loss_with_a_mass_other_than_weight_over_g0():
    # a given mass (e.g. a canopy-mass correction) makes g = W/m differ from G0
    scen = {"weight": "normal(205 lbf, 15 lbf)", "mass": "97 kg", "k": "lognormal(0.0786, 0.3)"}
    spec = spec_from_scenario(scen, n=5, seed=1)
    res = dp.run_dispersion(spec, sensitivity_n=0, keep_values=True)
    x = _samples(spec, 5)
    for i in range(5):
        ref = _reference_loss(
            x["weight"][i],
            x["density"][i],
            x["v_ff"][i],
            x["t_ep"][i],
            x["sigma0"][i],
            x["sigma_f"][i],
            x["k"][i],
            m=97.0,
        )
        assert res.values["altitude_loss_m"][i] == pytest.approx(ref, rel=1e-9)


def test_binned_percentiles_agree_with_exact_ones(monkeypatch):
    spec = spec_from_scenario(SCENARIO, n=20000, seed=2)
    exact = dp.run_dispersion(spec, sensitivity_n=0)
    monkeypatch.setattr(dp, "EXACT_MAX", 1000)
    binned = dp.run_dispersion(spec, chunk_size=3000, sensitivity_n=0)
    assert exact.percentile_method == "exact" and binned.percentile_method == "binned"
    for name, qs in exact.percentiles.items():
        for q, v in qs.items():
            # bin width 1.2e-4 (relative); percentile 99.9 of 20000 also interpolates
            assert binned.percentiles[name][q] == pytest.approx(v, rel=2e-4), (name, q)


@pytest.mark.parametrize(
    "text,ref",
    [
        ("normal(205 lbf, 15 lbf)", stats.norm(205 * 4.4482216152605, 15 * 4.4482216152605)),
        ("uniform(150 ft/s, 190 ft/s)", stats.uniform(150 * 0.3048, 40 * 0.3048)),
        ("lognormal(0.08, 0.3)", stats.lognorm(0.3, scale=0.08)),
        ("triangular(60 kg, 80 kg, 120 kg)", stats.triang(20 / 60, loc=60 * G0, scale=60 * G0)),
        (
            "normal(90 kg, 15 kg, lo=70 kg, hi=100 kg)",
            stats.truncnorm(-20 / 15, 10 / 15, loc=90 * G0, scale=15 * G0),
        ),
    ],
)
def test_samplers_follow_their_distributions(text, ref):
    name = "k" if "lognormal" in text else ("v_ff" if "ft/s" in text else "weight")
    spec = spec_from_scenario({name: text}, n=20000, seed=11)
    x = dp.uniforms(spec, 0, 20000)
    values = spec.dists[0][1].ppf(x[0])
    assert stats.kstest(values, ref.cdf).pvalue > 1e-3


def test_rank_correlation_is_reproduced():
    spec = spec_from_scenario(
        {"weight": "normal(205 lbf, 15 lbf)", "v_ff": "uniform(150 ft/s, 190 ft/s)"},
        n=40000,
        seed=1,
        rank_correlation=["weight,v_ff=0.6"],
    )
    x = _samples(spec, 40000)
    rho = stats.spearmanr(x["weight"], x["v_ff"]).statistic
    assert rho == pytest.approx(0.6, abs=0.01)


def test_wilson_interval_closed_forms():
    z = 1.959963984540054
    lo, hi = wilson_interval(0, 100)
    assert lo == 0.0 and hi == pytest.approx(z * z / (100 + z * z))
    lo, hi = wilson_interval(50, 100)
    assert (lo + hi) / 2 == pytest.approx(0.5)


@pytest.mark.slow
def test_exceedance_interval_coverage_by_repetition():
    scen = {"weight": "normal(205 lbf, 15 lbf)", "k": "lognormal(0.0786, 0.3)"}
    truth = dp.run_dispersion(
        spec_from_scenario(scen, n=200_000, seed=10_000, limits=["5 g"]), sensitivity_n=0
    ).exceedance[0]["p"]
    assert 0.05 < truth < 0.5
    reps, covered = 200, 0
    base = spec_from_scenario(scen, n=300, seed=0, limits=["5 g"])
    for seed in range(reps):
        spec = dataclasses.replace(base, seed=seed)
        e = dp.run_dispersion(spec, sensitivity_n=0).exceedance[0]
        covered += e["ci_low"] <= truth <= e["ci_high"]
    # nominal 95 %; with 200 repetitions the observed share has a standard error of 1.5 %
    assert 0.90 <= covered / reps <= 0.99


def test_sobol_estimator_recovers_ishigami_indices():
    a, b = 7.0, 0.1

    def model(u):
        x = -math.pi + 2 * math.pi * u
        return np.sin(x[0]) + a * np.sin(x[1]) ** 2 + b * x[2] ** 4 * np.sin(x[0])

    s = sobol_indices(model, 3, 1 << 16, np.random.default_rng(0))
    var = a * a / 8 + b * math.pi**4 / 5 + b * b * math.pi**8 / 18 + 0.5
    v1 = 0.5 * (1 + b * math.pi**4 / 5) ** 2
    v2 = a * a / 8
    v13 = b * b * math.pi**8 * (1 / 18 - 1 / 50)
    first = [v1 / var, v2 / var, 0.0]
    total = [(v1 + v13) / var, v2 / var, v13 / var]
    for i in range(3):
        assert abs(s["first_order"][i] - first[i]) < 4 * s["first_order_se"][i] + 1e-3
        assert abs(s["total"][i] - total[i]) < 4 * s["total_se"][i] + 1e-3


def test_an_input_a_max_does_not_depend_on_has_zero_indices():
    # sigma_f only ends slider descent: with the peak inside it, a_max does not depend on it
    spec = spec_from_scenario(
        {"k": "lognormal(0.0786, 0.3)", "sigma_f": "uniform(340 ft^2, 400 ft^2)"}, n=10, seed=0
    )
    s = dp.sensitivity(spec, 4096)
    assert s["sigma_f"]["total"] == 0.0
    assert abs(s["sigma_f"]["first_order"]) < 1e-12
    assert s["k"]["total"] == pytest.approx(1.0, abs=0.05)


def test_tabulated_isa_density_matches_the_core_atmosphere():
    # reference: chute.core.atmosphere.isa_density (ambiance, ICAO 1993) point by point
    from chute.core.atmosphere import isa_density
    from chute.studies.dispersion.samples import isa_density_many

    alt = np.concatenate([np.linspace(-5004.0, 81020.0, 301), [0.0, 11000.0, 20000.0, 1219.2]])
    for d_t in (0.0, 15.0, -20.0):
        got = isa_density_many(alt, d_t)
        ref = np.array([isa_density(a, d_t) for a in alt])
        np.testing.assert_allclose(got, ref, rtol=1e-9)
    assert np.isnan(isa_density_many(np.array([-6000.0, 90000.0]), 0.0)).all()
