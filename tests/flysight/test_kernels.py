"""The compiled FlySight kernels against straightforward references: the moving-window signals
(the per-sample NumPy code they replaced) and the two-stage model (solve_ipm, DOP853)."""

import numpy as np
import pytest

from chute.flysight import signals


def _ref_smoothed_derivative(t, y, half_width):
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    out = np.empty_like(y)
    lo = np.searchsorted(t, t - half_width - 1e-9, side="left")
    hi = np.searchsorted(t, t + half_width + 1e-9, side="right")
    n = t.size
    for i in range(n):
        a, b = min(lo[i], max(i - 1, 0)), max(hi[i], min(i + 2, n))
        tt, yy = t[a:b] - t[i], y[a:b]
        tm = tt.mean()
        den = np.sum((tt - tm) ** 2)
        out[i] = np.sum((tt - tm) * (yy - yy.mean())) / den if den > 0 else np.nan
    return out


def _ref_moving_median(t, y, half_width):
    lo = np.searchsorted(t, t - half_width, side="left")
    hi = np.searchsorted(t, t + half_width, side="right")
    return np.array([np.median(y[a:b]) for a, b in zip(lo, hi, strict=True)])


def _random_series(rng, n, nan_frac=0.02):
    # irregular GNSS-like clock (UTC POSIX offsets: large t, small steps) with gaps and NaNs
    dt = rng.choice([0.2, 0.1, 0.077, 0.5, 1.3], size=n, p=[0.5, 0.3, 0.1, 0.07, 0.03])
    t = 1.7e9 + np.cumsum(dt * rng.uniform(0.9, 1.1, n))
    y = np.cumsum(rng.normal(0, 1, n)) + 50.0
    y[rng.random(n) < nan_frac] = np.nan
    return t, y


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("hw", [0.0, 0.05, 0.25, 1.0])
def test_signals_equal_the_per_sample_references(seed, hw):
    rng = np.random.default_rng(seed)
    for n in (0, 1, 2, 3, 7, 400):
        t, y = _random_series(rng, n)
        d_ref = _ref_smoothed_derivative(t, y, hw)
        d = signals.smoothed_derivative(t, y, hw)
        np.testing.assert_array_equal(np.isnan(d), np.isnan(d_ref))
        np.testing.assert_allclose(
            d, d_ref, rtol=1e-12, atol=1e-12 * np.nanmax(abs(d_ref), initial=1)
        )
        with np.errstate(all="ignore"), __import__("warnings").catch_warnings():
            __import__("warnings").simplefilter("ignore")
            m_ref = _ref_moving_median(t, y, hw)
        m = signals.moving_median(t, y, hw)
        np.testing.assert_array_equal(np.isnan(m), np.isnan(m_ref))
        np.testing.assert_allclose(m, m_ref, rtol=1e-15)


@pytest.mark.parametrize(
    ("v_ff", "t_ep", "k"),
    [(54.8, 0.13, 0.0035), (30.0, 1.5, 0.01), (20.0, 0.0, 0.1), (60.0, 0.5, 1e-4),
     (60.0, 4.9, 9.0), (12.0, 0.3, 0.002), (8.0, 0.2, 0.05)],
)  # fmt: skip
def test_two_stage_kernel_equals_solve_ipm(v_ff, t_ep, k):
    """Speed and drag area at every sample of a tight solve_ipm history, before, during and
    after the opening, to rtol 1e-10; t_f and v_f likewise."""
    from chute.core.two_stage import early_pressurization_speed, opening_history

    w, rho, s0, sf = 845.16, 1.10, 1.98, 28.37
    m = w / 9.80665
    h = opening_history(v_ff, t_ep, w, rho, k, s0, sf, m, n_ep=50, rtol=1e-13, n_samples=801)
    t_ls = 1.7e9 + 0.123  # on a UTC clock, as the fit calls it
    after = h.t_end + np.linspace(1e-3, 3.0, 7)
    tq = t_ls + np.sort(np.r_[-0.5, -1e-3, h.t, after])
    v, s, info, status = signals.kernels().two_stage_many(
        tq, [t_ls], t_ep, k, v_ff, w, m, rho, s0, sf
    )
    assert status[0] == 0
    t_rel = tq - t_ls
    ref_v = np.where(t_rel < 0, v_ff, np.interp(t_rel, h.t, h.v))
    ref_s = np.where(t_rel < 0, s0, np.interp(t_rel, h.t, h.sigma))
    late = t_rel > h.t_end
    sd = h.slider_descent
    ref_v[late] = early_pressurization_speed(t_rel[late] - h.t_end, sd.v_f, sf, w, rho, m)
    ref_s[late] = sf
    # at the history's own samples (interp is exact there); t_rel on a 1.7e9 clock is good to
    # ~2e-7 s, which moves v by up to |dv/dt| 2e-7: compare through that
    dvdt = np.gradient(ref_v, t_rel)
    np.testing.assert_allclose(v[0], ref_v, rtol=1e-10, atol=3e-7 * np.max(abs(dvdt)))
    np.testing.assert_allclose(
        s[0], ref_s, rtol=1e-10, atol=3e-7 * np.max(abs(np.gradient(ref_s, t_rel)))
    )
    assert info[0, 0] == pytest.approx(h.v0, rel=1e-12)
    assert info[0, 1] == pytest.approx(sd.t_f_s, rel=1e-10)
    assert info[0, 2] == pytest.approx(sd.v_f, rel=1e-10)


@pytest.mark.parametrize(
    ("v_ff", "t_ep", "k", "s_ls", "s_sd"),
    [(50.0, 2.0, 0.08, 1.2, 2.8), (30.0, 1.0, 0.01, 2.0, 2.0), (45.0, 1.5, 0.3, 2.9, 2.1)],
)  # fmt: skip
def test_two_stage_kernel_with_a_ramp_equals_opening_history(v_ff, t_ep, k, s_ls, s_sd):
    """Early pressurization as a linear drag-area ramp (sigma_ls -> sigma_sd), slider descent
    continuing its rate (at rest after a shrinking ramp): the compiled kernel against
    opening_history's DOP853 solves (rtol 1e-12), v0, t_f, v_f and the speed at its samples."""
    from chute.core.two_stage import opening_history

    w, rho, s0, sf = 845.16, 1.06, 1.9, 28.0
    m = w / 9.80665
    h = opening_history(
        v_ff, t_ep, w, rho, k, s0, sf, m, n_ep=50, rtol=1e-12, n_samples=801, sigma_sd=s_sd,
        sigma_ls=s_ls,
    )  # fmt: skip
    tq = np.sort(np.r_[-0.5, h.t[1:-1]])
    v, s, info, status = signals.kernels().two_stage_many(
        tq, [0.0], t_ep, k, v_ff, w, m, rho, s0, sf, s_sd, s_ls
    )
    assert status[0] == 0
    sd = h.slider_descent
    assert info[0, 0] == pytest.approx(h.v0, rel=1e-10)
    assert info[0, 1] == pytest.approx(sd.t_f_s, rel=1e-9)
    assert info[0, 2] == pytest.approx(sd.v_f, rel=1e-9)
    assert sd.params.dsigma0 == pytest.approx(max((s_sd - s_ls) / t_ep, 0.0))
    ref_v = np.interp(tq, h.t, h.v)
    ref_v[tq < 0] = v_ff
    np.testing.assert_allclose(v[0], ref_v, rtol=1e-9)
    # the ramp: the drag area at line stretch and at the start of slider descent
    assert s[0][np.searchsorted(tq, 0.0)] == pytest.approx(
        s_ls + (s_sd - s_ls) * tq[np.searchsorted(tq, 0.0)] / t_ep, rel=1e-9
    )


def test_two_stage_kernel_many_sets_and_bad_input():
    w, rho, s0, sf = 845.16, 1.10, 1.98, 28.37
    tq = np.linspace(-1, 6, 50)
    v, s, info, status = signals.kernels().two_stage_many(
        tq, [0.0, 0.1, 0.0], [0.2, 0.2, 0.2], [0.01, 0.01, 0.0], 50.0, w, w / 9.80665, rho, s0, sf
    )
    one = signals.kernels().two_stage_many(tq, [0.1], 0.2, 0.01, 50.0, w, w / 9.80665, rho, s0, sf)
    np.testing.assert_array_equal(v[1], one[0][0])
    assert list(status) == [0, 0, 1]  # K = 0: Sigma_f never reached
    bad = signals.kernels().two_stage_many(tq, [0.0], 0.2, 0.01, 50.0, w, w / 9.80665, rho, s0, s0)
    assert bad[3][0] == 2


def test_imu_gnss_lag_equals_the_per_lag_reference():
    """imu_gnss_lag's correlations for all lags at once equal np.corrcoef lag by lag."""
    from pathlib import Path

    from chute.flysight.imu import imu_gnss_lag
    from chute.flysight.report import analyse_flysight

    d = Path(__file__).resolve().parents[1] / "data" / "flysight" / "ssscoring-fs2"
    j = analyse_flysight(d / "TRACK.CSV", d / "SENSOR.CSV", weight="190 lbf").jump
    track, _ = signals.quality_filter(j.track)
    t, op = track.t, j.opening
    sel = (t >= op.t_deploy - 3.0) & (t <= op.t_end + 3.0)
    f_gnss = signals.gnss_specific_force_g(track, 0.25)[sel]
    f_imu = signals.moving_mean(j.imu.t, j.imu.specific_force_g, 0.25)
    lags = np.arange(-1.0, 1.0 + 1e-9, 0.01)
    cc = [np.corrcoef(f_gnss, np.interp(t[sel] + lag, j.imu.t, f_imu))[0, 1] for lag in lags]
    i = int(np.nanargmax(cc))
    den = cc[i - 1] - 2 * cc[i] + cc[i + 1]
    want = lags[i] + 0.5 * (cc[i - 1] - cc[i + 1]) / den * 0.01
    assert imu_gnss_lag(j.track, j.imu, op, 0.25) == pytest.approx(want, abs=1e-12)
