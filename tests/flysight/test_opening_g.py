"""chute.flysight.opening_g: opening g on the 0.25 s low-pass basis and its sampling error
(issue 30 item 5). Fast tests on analytic signals; the validation on synthetic real-like jumps
at 13 and 416 Hz is slow."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.special import erf

from chute.flysight import opening_g as og

W = og.LOWPASS_WINDOW


def _gauss(a=2.5, sigma=0.1, t0=10.0):
    """|f| [g]: 1 g plus a Gaussian main peak of height a [g] and sd sigma [s] at t0 [s]."""
    return lambda t: 1.0 + a * np.exp(-0.5 * ((np.asarray(t, float) - t0) / sigma) ** 2)


def _gauss_lowpass(a=2.5, sigma=0.1):
    """The exact largest W-mean of :func:`_gauss` (centred on the peak) [g]."""
    h = 0.5 * W
    return 1.0 + a * sigma * math.sqrt(2.0 * math.pi) * erf(h / (sigma * math.sqrt(2.0))) / W


def test_window_mean_max_is_exact_on_a_triangle():
    # a triangle of half-width 0.3 s sampled at its corners: the interpolant is the triangle,
    # whose mean over +/- h about its apex is 1 - h / 0.6 (analytic)
    t = np.array([0.0, 0.7, 1.0, 1.3, 2.0])
    y = np.array([0.0, 0.0, 1.0, 0.0, 0.0])
    g, tc = og.window_mean_max(t, y, W, 0.2, 1.8)
    assert g == pytest.approx(1.0 - 0.5 * W / 0.6, abs=1e-12) and tc == pytest.approx(1.0)


def test_window_mean_max_is_the_maximum_over_every_centre():
    # against brute force: the mean of the interpolant on a 0.1 ms grid, every centre of a
    # 0.1 ms grid; the exact maximum is at least the brute force's and within its grid error
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.uniform(0.05, 0.1, 40))
    y = rng.normal(2.0, 0.5, t.size)
    g, tc = og.window_mean_max(t, y, W, t[3], t[-4])
    tf = np.arange(t[0], t[-1], 1e-4)
    c = np.concatenate([[0.0], np.cumsum(np.interp(tf, t, y) * 1e-4)])
    n = round(W / 1e-4)
    means = (c[n:] - c[:-n]) / W
    centres = tf[: means.size] + 0.5 * W
    ok = (centres >= t[3]) & (centres <= t[-4])
    brute = float(np.max(means[ok]))
    assert brute <= g + 1e-3 and g - brute < 2e-3
    assert t[3] <= tc <= t[-4]


def test_the_batched_estimator_is_the_one_by_one():
    # window_mean_max_shifted (the Monte Carlo's) against window_mean_max row by row
    rng = np.random.default_rng(2)
    pat = np.cumsum(rng.uniform(0.07, 0.085, 30))
    phases = rng.uniform(0.0, 0.077, 25)
    y = rng.normal(2.0, 0.5, (25, pat.size))
    got = og.window_mean_max_shifted(pat, phases, y, pat[4], pat[-5])
    want = [og.window_mean_max(pat + p, y[i], W, pat[4], pat[-5])[0] for i, p in enumerate(phases)]
    assert np.allclose(got, want, rtol=0.0, atol=1e-12)


def test_model_lowpass_matches_the_gaussian_analytic_value():
    # the continuous model's low-pass (its linear interpolant on the 2 ms grid) against the
    # closed form: the grid's error on a 0.1 s Gaussian is below 1e-4 g
    g, tc, _, _ = og.model_lowpass(_gauss(), 9.0, 11.0)
    assert g == pytest.approx(_gauss_lowpass(), abs=1e-4) and tc == pytest.approx(10.0, abs=2e-3)


def _times(rate: float, jitter: float, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(5.0, 15.0, 1.0 / rate)
    return t + rng.uniform(-jitter, jitter, t.size)


QUIET = og.Scatter(0.0, 0, "free_fall")


def test_sampling_error_shrinks_at_416_hz_and_the_raw_maximum_under_reads_at_13_hz():
    # a narrow (0.1 s sd, 0.24 s full width at half maximum) 2.5 g peak, no noise: at 416 Hz
    # the estimator is the continuous low-pass to 1e-3 g; at 13 Hz (3 ms jitter, as the
    # generator's) it scatters, and the raw sampled maximum is below the continuous one on
    # average (it can never exceed it without noise)
    f = _gauss()
    fast = og.sampling_error(f, _times(416.0, 0.0), (9.0, 11.0), QUIET)
    slow = og.sampling_error(f, _times(13.0, 0.003), (9.0, 11.0), QUIET)
    assert fast.sd_g < 1e-3 and abs(fast.bias_g) < 1e-3
    assert slow.sd_g > 10 * fast.sd_g
    # the raw maximum's mean error: the nearest sample sits uniformly within half a period P of
    # the apex, so -a E[x^2] / (2 sigma^2) = -a P^2 / (24 sigma^2) = -0.062 g (small-x limit)
    p = slow.imu_period_s
    assert slow.raw_bias_g == pytest.approx(-2.5 * p**2 / (24 * 0.1**2), rel=0.15)
    assert slow.raw_q95_g <= 1e-9
    assert fast.model_lowpass_g == pytest.approx(_gauss_lowpass(), abs=1e-4)
    # the low-pass's error at 13 Hz is almost all bias, the interpolant's (trapezoid rule's)
    # under-reading of a concave peak: (P^2 / 12) times the mean of f'' over the window,
    # (f'(h) - f'(-h)) / W = -114.5 g/s^2 here, -0.056 g; the phase moves it by < 0.01 g while
    # the raw maximum's sd is 0.06 g. The bias is what opening_g subtracts.
    h = 0.5 * W
    fp = -2.5 * h / 0.1**2 * math.exp(-0.5 * (h / 0.1) ** 2)
    assert slow.bias_g == pytest.approx(p**2 / 12 * 2 * fp / W, rel=0.1)
    assert slow.sd_g < 0.01 < slow.raw_sd_g


def test_sampling_error_is_reproducible():
    f, t = _gauss(), _times(13.0, 0.003)
    a = og.sampling_error(f, t, (9.0, 11.0), QUIET)
    b = og.sampling_error(f, t, (9.0, 11.0), QUIET)
    assert a == b and a.seed == og.SEED and a.n_draws == og.N_DRAWS


def test_sampling_error_matches_direct_random_phases():
    # the Monte Carlo's sd against an independent draw of phases (another seed) on the same
    # analytic peak at 13 Hz: two 200-draw sd estimates agree within their sampling error (5 %
    # of an sd each, 4 of them: 20 %)
    f, t = _gauss(), _times(13.0, 0.0)
    a = og.sampling_error(f, t, (9.0, 11.0), QUIET)
    rng = np.random.default_rng(99)
    errs = []
    for ph in rng.uniform(0.0, 1.0 / 13.0, 200):
        errs.append(og.window_mean_max(t + ph, f(t + ph), W, 9.0, 11.0)[0] - _gauss_lowpass())
    assert np.std(errs) == pytest.approx(a.sd_g, rel=0.2)
    assert np.mean(errs) == pytest.approx(a.bias_g, abs=3 * a.sd_g / math.sqrt(200) + 1e-4)


def test_free_fall_noise_and_its_surrogate_keep_the_scatter():
    # white noise of 0.1 g about a 1 g free fall: the measured sd is 0.1 g within its sampling
    # error (3-8 s at 13 Hz, 66 samples: 9 %, 4 sd 0.04), and the surrogate has exactly the
    # measured sd
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 10.0, 1.0 / 13.0)
    f = 1.0 + rng.normal(0.0, 0.1, t.size)
    nz = og.free_fall_noise(t, f, 9.0, 0.0)
    assert nz.n == 66 and nz.sd_g == pytest.approx(0.1, abs=0.04)
    x = og.surrogate_noise(nz, 60, 500, rng)
    assert x.shape == (500, 60) and float(np.std(x)) == pytest.approx(nz.sd_g, rel=1e-9)
    assert og.free_fall_noise(t[:5], f[:5], 9.0).sd_g == 0.0
    assert og.free_fall_noise(t, f, 9.0, 6.5).n < 8  # a 2.5 s hop and pop
    # which then takes the canopy's flight after the opening (ending at 3 s: 4-8 s)
    cf = og.free_fall_noise(t, f, 9.0, 6.5, t_end=3.0)
    assert cf.source == "canopy_flight" and cf.n >= 50 and cf.sd_g == pytest.approx(0.1, abs=0.04)


def test_a_vibration_is_stopped_by_the_lowpass():
    # a 25 Hz, 0.3 g vibration (in free fall and on the peak) sampled at 416 Hz: the estimator
    # moves by less than the box's transfer at 25 Hz, |sinc(25 W)| = 0.036, times 0.3 g (+ the
    # max's pick of the residual ripple, 1.5x); the raw maximum by nearly the full 0.3 g
    t = _times(416.0, 0.0)
    f = _gauss()
    vib = 0.3 * np.sin(2.0 * math.pi * 25.0 * t + 0.4)
    g0 = og.window_mean_max(t, f(t), W, 9.0, 11.0)[0]
    g1 = og.window_mean_max(t, f(t) + vib, W, 9.0, 11.0)[0]
    assert abs(g1 - g0) < 1.5 * 0.3 * abs(np.sinc(25.0 * W))
    sel = (t >= 9.0) & (t <= 11.0)
    assert np.max((f(t) + vib)[sel]) - np.max(f(t)[sel]) > 0.25
    # the surrogate of that vibration, measured in free fall, keeps the estimator's sd small
    nz = og.free_fall_noise(t, 1.0 + vib, 9.0)
    se = og.sampling_error(f, t, (9.0, 11.0), nz, n_draws=50)
    assert nz.sd_g == pytest.approx(0.3 / math.sqrt(2.0), rel=0.05) and se.sd_g < 0.03


def test_oscillation_amplitude_recovered():
    # a 6 Hz line oscillation of 15 % on the peak, no noise, sampled at 13 Hz against the
    # model without it: the amplitude is recovered within 35 % (one realization of the aliasing)
    # and is 0 without an oscillation
    t = _times(13.0, 0.003)
    m = _gauss(sigma=0.2)(t)
    f = m * (1.0 + 0.15 * np.sin(2.0 * math.pi * 6.0 * t))
    assert og.oscillation_rel(t, f, m, 9.0, 11.0, QUIET) == pytest.approx(0.15, rel=0.35)
    assert og.oscillation_rel(t, m, m, 9.0, 11.0, QUIET) == 0.0


# --- validation on synthetic real-like jumps (slow) ------------------------------------------

#: Held-out seeds (the window and the noise model were chosen on seeds 0-19).
VALIDATION_SEEDS = range(3000, 3040)
VIB_G, VIB_HZ = 0.3, (20.0, 30.0)


def _imu_416(jmp, imu13, seed):
    """The same jump's IMU at 416 Hz: the generator's noise-free |f| at the sensor (the flight's
    1 ms |f| plus the body swing it adds at the sensor), the body motion (first-order noise,
    0.2 s correlation, the generator's rms), its white noise, and a line/body vibration of
    VIB_G at a frequency drawn over VIB_HZ, all along the pull."""
    from scipy.signal import lfilter

    cfg = jmp.truth.config
    rng = np.random.default_rng([seed, 416])
    t = np.arange(imu13.t[0], imu13.t[-1], 1.0 / 416.0)
    beta = (1.0 / 416.0) / 0.2
    motion = lfilter([math.sqrt(2 * beta)], [1.0, beta - 1.0], rng.standard_normal(t.size))
    f = (
        _truth(jmp)(t)
        + cfg["imu_motion"] * motion
        + cfg["imu_noise"] * rng.standard_normal(t.size)
        + VIB_G * np.sin(2.0 * math.pi * rng.uniform(*VIB_HZ) * t + rng.uniform(0, 2 * math.pi))
    )
    z = np.zeros(t.size)
    return replace(imu13, t=t, t_sensor=t, ax=f, ay=z, az=z)


def _truth(jmp):
    """The continuous |f| at the sensor [g]: the flight's plus the body swing."""
    from chute.flysight.synth.config import FlysightJumpConfig
    from chute.flysight.synth.generate import _body_swing_g

    cfg = FlysightJumpConfig(**jmp.truth.config)
    return lambda t: jmp.true_specific_force_g(t) + _body_swing_g(cfg, jmp.flight, np.asarray(t))


@pytest.fixture(scope="module")
def rows():
    return validation_rows(VALIDATION_SEEDS)


def validation_rows(seeds) -> list[dict]:
    """Per jump: the continuous truth's low-pass peak [g] and the OpeningG at 13 and 416 Hz."""
    from chute.flysight import jump as J
    from chute.flysight.fit import SPIKE_WINDOW, FixedInputs
    from chute.flysight.signals import quality_filter, track_speed
    from chute.flysight.synth.config import random_config
    from chute.flysight.synth.generate import generate_jump
    from chute.flysight.synth.records import jump_records

    out = []
    for seed in seeds:
        cfg = random_config(seed, "free_fall", population="real")
        jmp = generate_jump(cfg)
        track, imu = jump_records(jmp, before=20.0)
        fixed = FixedInputs(cfg.weight, jmp.truth.density, cfg.sigma0, cfg.sigma_f)
        j = J.analyse_jump(track, fixed, imu, compare_models="none")
        good = quality_filter(track)[0]
        v = track_speed(good, j.opening.speed_kind)
        imu4 = _imu_416(jmp, imu, seed)
        pk4 = J.peaks(good, v, imu4, j.opening, j.fit)
        og4 = J.opening_g(good, imu4, j.opening, j.fit, pk4)
        lo, hi = j.fit.t_ls + SPIKE_WINDOW, j.opening.t_end
        true_g, _, tf, ff = og.model_lowpass(_truth(jmp), lo, hi)
        raw = float(np.max(ff[(tf >= lo) & (tf <= hi)]))
        out.append({"true": true_g, "true_raw": raw, "13": j.opening_g, "416": og4,
                    "motion": cfg.imu_motion})  # fmt: skip
    return out


def _coverage_band(n: int) -> tuple[float, float]:
    """68 % within 1 sd, +/- 2 binomial standard deviations over n jumps."""
    half = 2.0 * math.sqrt(0.68 * 0.32 / n)
    return 0.68 - half, 0.68 + half


@pytest.mark.slow
def test_lowpass_opening_g_is_the_same_at_13_and_416_hz(rows):
    # (a) the same jump's opening g at 13 and 416 Hz, z = difference / combined sd: its median
    # near 0 (the median of 40 N(0,1) within 0.4, 2 of its sd) and 68 % within 1 (the binomial
    # band). Measured on the held-out seeds: 55 % within 1, 93 % within 2, median -0.15, sd of z
    # 1.48 (tails: the normalised MAD 1.25): the sd is too small on the worst jumps
    # (docs/flysight.md)
    z = np.array([(r["13"].g - r["416"].g) / math.hypot(r["13"].sd_g, r["416"].sd_g)
                  for r in rows])  # fmt: skip
    lo, hi = _coverage_band(len(rows))
    assert abs(np.median(z)) < 0.4
    assert lo <= np.mean(np.abs(z) < 1.0) <= hi


@pytest.mark.slow
def test_lowpass_opening_g_recovers_the_continuous_truth(rows):
    # (b) against the continuous |f| at the sensor through the same low-pass (flight + body
    # swing; the body motion and the noise are the sensor's error). Bias within 3 standard errors
    # of 0 at both rates (measured: -0.011 g at 13 Hz, +0.020 g at 416 Hz, se 0.016 and 0.012).
    # The 416 Hz error is the body motion's, which no rate removes: its sd stays within 1.25x of
    # the motion's mean over the window (0.83 x its rms for a 0.2 s correlation over 0.25 s,
    # analytic: 0.079 g over these seeds; measured 0.077 g); at 13 Hz the low-pass's error (sd
    # 0.100 g) is below the raw maximum's (0.26 g), and
    # the raw maximum's bias is negative at 13 Hz (under-reads) and positive at 416 Hz
    # (vibration)
    err = {rate: np.array([r[rate].g - r["true"] for r in rows]) for rate in ("13", "416")}
    for rate, e in err.items():
        assert abs(np.mean(e)) < 3.0 * np.std(e) / math.sqrt(e.size), rate
    motion = [r["motion"] for r in rows]
    assert np.std(err["416"]) < 1.25 * 0.83 * math.sqrt(np.mean(np.square(motion)))
    raw13 = np.array([r["13"].raw_g - r["true_raw"] for r in rows])
    raw416 = np.array([r["416"].raw_g - r["true_raw"] for r in rows])
    assert np.std(err["13"]) < np.std(raw13)
    assert np.mean(raw13) < 0.0 < np.mean(raw416)
    # the sampling part of the sd (noise-free draws) is small at 416 Hz
    samp4 = np.median([r["416"].sampling.sampling_sd_g for r in rows])
    samp13 = np.median([r["13"].sampling.sampling_sd_g for r in rows])
    assert samp4 < 0.02 and samp4 < 0.25 * samp13


@pytest.mark.slow
def test_opening_g_sd_is_calibrated(rows):
    # (c) |error| / opening_g_sd against the continuous truth: 68 % within 1 sd, within the
    # binomial band (0.53-0.83) over the 40 jumps, at both rates (measured: 55 % at 13 Hz, 65 %
    # at 416 Hz: at 13 Hz near the band's lower edge, the sd is somewhat small)
    lo, hi = _coverage_band(len(rows))
    for rate in ("13", "416"):
        z = np.array([(r[rate].g - r["true"]) / r[rate].sd_g for r in rows])
        assert lo <= np.mean(np.abs(z) < 1.0) <= hi, rate
