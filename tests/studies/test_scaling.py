"""Scaling laws (Eqs. 11-13, 21-22), their log-log fits, and the ``chute scaling`` command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from chute.core import scaling
from chute.errors import InputError
from chute.studies.scaling.fit import fit_power_law, fit_scaling_laws


def _synthetic(rng, n, c, e, noise, lo=1e2, hi=1e5):
    x = 10.0 ** rng.uniform(math.log10(lo), math.log10(hi), n)
    return x, c * x**e * 10.0 ** rng.normal(0.0, noise, n)


def test_exact_power_law_recovered_to_rounding():
    # reference: data generated with c = 0.36, e = 0.332 and no noise -> OLS is exact
    x = np.geomspace(10.0, 1e6, 50)
    fit = fit_power_law(x, 0.36 * x**0.332)
    assert fit.coefficient == pytest.approx(0.36, rel=1e-12)
    assert fit.exponent == pytest.approx(0.332, rel=1e-12)
    assert fit.r_squared == pytest.approx(1.0, abs=1e-12)
    assert fit.rms_log10 < 1e-12


def test_noisy_power_law_recovered_within_standard_errors():
    # reference: known parameters of the synthetic data (c = 1.532, e = -0.354)
    rng = np.random.default_rng(11)
    x, y = _synthetic(rng, 400, 1.532, -0.354, 0.02)
    fit = fit_power_law(x, y)
    assert abs(fit.exponent + 0.354) < 4.0 * fit.exponent_se
    assert abs(math.log10(fit.coefficient / 1.532)) < 4.0 * fit.log10_coefficient_se
    # the rms scatter estimates the noise sd (0.02 in log10); sd of s is ~0.02/sqrt(2n) = 3.5 %
    assert fit.rms_log10 == pytest.approx(0.02, rel=0.15)
    lo, hi = fit.exponent_ci95
    assert lo < fit.exponent < hi


def test_confidence_interval_coverage_is_95_percent():
    # reference: a 95 % t interval covers the true exponent in 95 % of replicates; with 400
    # replicates the binomial sd of the coverage is 1.1 %, so [0.92, 0.98] is +-2.7 sd
    rng = np.random.default_rng(2024)
    hits_e = hits_c = 0
    reps = 400
    for _ in range(reps):
        x, y = _synthetic(rng, 12, 0.36, 0.332, 0.05)
        fit = fit_power_law(x, y)
        hits_e += fit.exponent_ci95[0] <= 0.332 <= fit.exponent_ci95[1]
        hits_c += fit.coefficient_ci95[0] <= 0.36 <= fit.coefficient_ci95[1]
    assert 0.92 <= hits_e / reps <= 0.98
    assert 0.92 <= hits_c / reps <= 0.98


def test_combined_law_is_the_direct_fit_of_the_product():
    # reference: OLS is linear in y, so the fit of log10(v0/(a t)) = -(log a + log t) must equal
    # the derived c'' = 1/(c c'), e'' = -(e + e') with the same covariance
    rng = np.random.default_rng(5)
    x, a = _synthetic(rng, 300, 0.36, 0.332, 0.03)
    t = (
        1.532
        * x**-0.354
        * 10.0 ** (-0.5 * np.log10(a / (0.36 * x**0.332)) + rng.normal(0, 0.01, x.size))
    )
    fits = fit_scaling_laws(x, a, t)
    direct = fit_power_law(x, 1.0 / (a * t))
    assert fits.ipm.coefficient == pytest.approx(direct.coefficient, rel=1e-10)
    assert fits.ipm.exponent == pytest.approx(direct.exponent, abs=1e-12)
    assert fits.ipm.exponent_se == pytest.approx(direct.exponent_se, rel=1e-8)
    assert fits.ipm.coefficient == pytest.approx(
        1 / (fits.a_max.coefficient * fits.t_max.coefficient)
    )
    assert fits.ipm.exponent == pytest.approx(-(fits.a_max.exponent + fits.t_max.exponent))


def test_combined_law_uncertainty_matches_monte_carlo():
    # reference: the spread of e'' over independent replicates of correlated synthetic data
    rng = np.random.default_rng(99)
    est, se = [], []
    for _ in range(300):
        x = 10.0 ** rng.uniform(2, 5, 40)
        na = rng.normal(0, 0.03, x.size)
        nt = -0.6 * na + rng.normal(0, 0.01, x.size)  # anticorrelated, as in IPM sweeps
        fits = fit_scaling_laws(x, 0.36 * x**0.332 * 10**na, 1.532 * x**-0.354 * 10**nt)
        est.append(fits.ipm.exponent)
        se.append(fits.ipm.exponent_se)
    assert np.std(est, ddof=1) == pytest.approx(np.sqrt(np.mean(np.square(se))), rel=0.15)
    assert np.mean(est) == pytest.approx(0.022, abs=3 * np.std(est) / np.sqrt(len(est)))


def test_fit_refuses_bad_input():
    with pytest.raises(InputError):
        fit_power_law([1.0, 2.0], [1.0, 2.0])
    with pytest.raises(InputError):
        fit_power_law([1.0, 2.0, 3.0], [1.0, -2.0, 3.0])
    with pytest.raises(InputError):
        fit_power_law([2.0, 2.0, 2.0], [1.0, 2.0, 3.0])


def test_published_eq13_follows_from_eqs_11_12():
    # reference: the paper's Eq. 13 (1.81, 0.022) from its Eqs. 11-12 (0.360, 0.332; 1.532, -0.354)
    law = scaling.combined_ipm_law(scaling.EQ11_A_MAX, scaling.EQ12_T_MAX)
    assert law.coefficient == pytest.approx(scaling.EQ13_IPM.coefficient, abs=0.005)
    assert law.exponent == pytest.approx(scaling.EQ13_IPM.exponent, abs=1e-12)
    # "v0 ~ 2.2 a_max t_max" for R_p ~ 1e3..1e4 (paper, after Eq. 13)
    assert law(np.array([1e3, 1e4])) == pytest.approx([2.2, 2.2], abs=0.1)


def test_size_and_k_exponents_follow_from_eqs_11_12():
    # reference: Eqs. 15-16 and 19-22 printed exponents vs those implied by Eqs. 10-12
    ex = scaling.size_scaling_exponents(0.332, -0.354)
    assert ex["a_v0"] == pytest.approx(scaling.EQ15_V0_EXPONENT, abs=1e-12)
    assert ex["t_v0"] == pytest.approx(scaling.EQ16_V0_EXPONENT, abs=1e-12)
    assert ex["a_sigma"] == pytest.approx(scaling.EQ15_SIGMA_EXPONENT, abs=0.005)
    assert ex["t_sigma"] == pytest.approx(scaling.EQ16_SIGMA_EXPONENT, abs=0.005)
    assert ex["a_sigma_large"] == pytest.approx(scaling.EQ19_SIGMA_EXPONENT, abs=0.01)
    # Eq. 20's printed 0.062 vs 0.064 implied by the printed Eqs. 16 exponents: rounding only
    assert ex["t_sigma_large"] == pytest.approx(scaling.EQ20_SIGMA_EXPONENT, abs=0.005)


def test_large_sigma_limit_of_eq15_16_is_eq19_20():
    # reference: Eq. 15-16 with v0_2 = v_T1 / sigma (the large-sigma limit of Eq. 8) vs Eqs. 19-20
    v0_1, v_t1, a1, t1 = 39.0, 30.0, 4.65, 0.456
    for sigma in (3.0, 10.0, 30.0):
        a_15 = scaling.a_max_size_scaled(a1, v0_1, v_t1 / sigma, sigma)
        t_16 = scaling.t_max_size_scaled(t1, v0_1, v_t1 / sigma, sigma)
        a_19 = scaling.a_max_large_sigma(a1, v0_1, v_t1, sigma)
        t_20 = scaling.t_max_large_sigma(t1, v0_1, v_t1, sigma)
        # printed exponents differ by 0.008 (a) and 0.002-0.004 (t): sigma^0.008 <= 1.03 here
        assert a_15 == pytest.approx(a_19, rel=0.03)
        assert t_16 == pytest.approx(t_20, rel=0.02)


def test_k_scaling_is_eq11_12_at_scaled_r_p():
    # reference: at fixed W and v0, R_p is proportional to rho K (Eq. 10)
    r_p1, f = 1500.0, 2.7
    a1, t1 = scaling.EQ11_A_MAX(r_p1), scaling.EQ12_T_MAX(r_p1)
    assert scaling.a_max_k_scaled(a1, 1.0, f) == pytest.approx(scaling.EQ11_A_MAX(f * r_p1))
    assert scaling.t_max_k_scaled(t1, 1.0, f) == pytest.approx(scaling.EQ12_T_MAX(f * r_p1))


def _cli(capsys, argv):
    from chute.cli.main import main

    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_scaling_json_fits_a_fresh_sweep(capsys):
    # reference: the fit comes from a seeded sweep: another seed changes the digits, the same
    # seed reproduces them; the fitted exponents are near the paper's (within 0.05: different
    # design ranges, and a_max also depends on Z0, see docs/universal_map.md)
    code, out1, _ = _cli(capsys, ["scaling", "--json", "--n", "80", "--seed", "1"])
    _, out1b, _ = _cli(capsys, ["scaling", "--json", "--n", "80", "--seed", "1"])
    _, out2, _ = _cli(capsys, ["scaling", "--json", "--n", "80", "--seed", "2"])
    assert code == 0
    r1, r2 = json.loads(out1), json.loads(out2)
    assert out1 == out1b
    assert r1["a_max"]["coefficient"] != r2["a_max"]["coefficient"]
    for key in ("a_max", "t_max", "ipm"):
        assert {
            "coefficient",
            "exponent",
            "coefficient_ci95",
            "exponent_se",
            "r_squared",
            "rms_log10",
            "published",
        } <= set(r1[key])
    assert r1["n"] + sum(r1["excluded"].values()) == 80
    assert r1["a_max"]["exponent"] == pytest.approx(0.332, abs=0.05)
    assert r1["t_max"]["exponent"] == pytest.approx(-0.354, abs=0.05)
    assert r1["ipm"]["coefficient"] == pytest.approx(
        1 / (r1["a_max"]["coefficient"] * r1["t_max"]["coefficient"])
    )


def test_cli_scaling_reads_a_sweep_file_and_plots(tmp_path, capsys):
    # reference: a sweep file written from exact power-law data must give back its parameters
    x = np.geomspace(100.0, 1e5, 40)
    v0 = np.full(x.size, 40.0)
    a = 0.36 * x**0.332
    tau = 1.532 * x**-0.354
    t_max = tau * v0 / 9.80665
    path = tmp_path / "sweep.csv"
    lines = ["v0_m_s,r_p,a_max_g,t_max_s,t_f_s"]
    rows = np.column_stack([v0, x, a, t_max, 2 * t_max]).tolist()
    lines += [",".join(repr(float(c)) for c in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    png = tmp_path / "fig9.png"
    code, out, _ = _cli(capsys, ["scaling", "--input", str(path), "--json", "--plot", str(png)])
    res = json.loads(out)
    assert code == 0 and res["n"] == 40
    assert res["a_max"]["coefficient"] == pytest.approx(0.36, rel=1e-9)
    assert res["t_max"]["exponent"] == pytest.approx(-0.354, rel=1e-9)
    assert png.stat().st_size > 10_000
    code, _, err = _cli(capsys, ["scaling", "--input", str(tmp_path / "missing.csv")])
    assert code == 2 and "--input" in err


def test_select_lanes_skips_unusable_lanes_without_dividing_by_them():
    # reference: a sweep row of inf (what a mutated sweep file can hold, found by
    # tests/cli/test_main_fuzz.py) or an ok lane with v0 = 0 gives no t_max g/v0 (nan), is not used and is
    # counted; the usable lane's tau is t_max G0 / v0 exactly
    import warnings

    from chute.studies.scaling.fit import select_lanes

    inf = math.inf
    ok = np.array([False, True, True])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning from 0/0, inf/inf or x/0
        use, tau, excluded = select_lanes(
            ok,
            r_p=np.array([inf, 300.0, 300.0]),
            a_max_g=np.array([inf, 3.0, 3.0]),
            t_max_s=np.array([inf, 0.5, 0.5]),
            t_f_s=np.array([inf, 1.0, 1.0]),
            v0_m_s=np.array([inf, 0.0, 40.0]),
        )
    assert use.tolist() == [False, False, True]
    assert np.isnan(tau[:2]).all() and tau[2] == 0.5 * 9.80665 / 40.0
    assert excluded == {"not_ok": 1, "non_positive": 1, "peak_at_start": 0, "peak_at_end": 0}
