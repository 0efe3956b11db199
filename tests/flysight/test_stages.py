"""chute.flysight.stages: the stages of an opening read off a FlySight log, each stage function
against a synthetic input whose answer is known by hand (or by a separate method), the records
(Plateau, OpeningStages) and the jumper's free-fall drag area."""

import math
import warnings

import numpy as np
import pytest

from chute.core.constants import G0
from chute.flysight import stages
from chute.flysight.types import Opening
from chute.io.flysight_records import GnssTrack, ImuRecord


def _opening(t_deploy=10.0, t_end=14.0, v_ff=50.0) -> Opening:
    return Opening(
        speed_kind="total", kind="free_fall", t_exit=0.0, t_deploy=t_deploy, t_peak=t_deploy + 1,
        t_end=t_end, v_ff=v_ff, free_fall_a_rms_g=0.0, altitude_m=1000.0, a_max_g=3.0,
        half_width=0.25,
    )  # fmt: skip


def _track(t, vel_d) -> GnssTrack:
    n = t.size
    nan = np.full(n, np.nan)
    return GnssTrack(
        path="synthetic", format="FlySight 2", firmware="", t=t, lat=nan, lon=nan,
        h_msl=3000.0 - np.cumsum(vel_d) * np.gradient(t), vel_n=np.zeros(n), vel_e=np.zeros(n),
        vel_d=np.asarray(vel_d, float), h_acc=nan, v_acc=nan, s_acc=np.full(n, 0.2),
        num_sv=np.full(n, 12.0), n_rows=n,
    )  # fmt: skip


def _imu(t, f_g) -> ImuRecord:
    n = t.size
    return ImuRecord(
        path="synthetic", t=t, t_sensor=t, ax=np.zeros(n), ay=np.zeros(n),
        az=np.asarray(f_g, float), clock_offset=0.0, clock_drift_ppm=0.0,
        clock_residual_max=0.0, n_time_rows=n, leap_seconds=0.0, n_rows=n,
    )  # fmt: skip


# the jumper's free-fall drag area ---------------------------------------------------------


def test_payload_drag_area_is_the_steady_fall_drag_balance():
    # a steady fall at 50 m/s reads |f| = 1 g; W = 800 N, rho = 1.0 kg/m^3: the drag area is
    # |f| W / (rho v^2 / 2) = 800 / 1250 = 0.64 m^2, from the IMU and from the GNSS alike
    t = np.arange(0.0, 20.0, 0.2)
    track = _track(t, np.full(t.size, 50.0))
    op = _opening(v_ff=50.0)
    ti = np.arange(0.0, 20.0, 0.05)
    imu = _imu(ti, np.ones(ti.size))
    kw = dict(weight=800.0, density=1.0)
    assert stages.payload_drag_area(track, imu, op, **kw) == pytest.approx(0.64, rel=1e-12)
    assert stages.payload_drag_area(track, None, op, **kw) == pytest.approx(0.64, rel=1e-9)
    # an IMU reading 1.5 g over the window gives 1.5 x; the weight scales it; the clip
    imu15 = _imu(ti, np.full(ti.size, 1.5))
    assert stages.payload_drag_area(track, imu15, op, **kw) == pytest.approx(0.96, rel=1e-12)
    big = stages.payload_drag_area(track, imu, op, weight=3000.0, density=1.0)
    assert big == stages.PAYLOAD_DRAG_AREA_MAX  # 2.4 m^2 clipped
    assert stages.payload_drag_area(track, imu, _opening(v_ff=0.0), **kw) == 0.0


def test_payload_drag_area_uncertainty_includes_the_stand_in_term():
    # a noiseless IMU: the relative uncertainty is sqrt(0 + (2 x 0.3 / v_ff)^2 + 0.15^2)
    t = np.arange(0.0, 20.0, 0.2)
    track = _track(t, np.full(t.size, 50.0))
    ti = np.arange(0.0, 20.0, 0.05)
    cda, sd = stages._payload_drag_area(
        track, _imu(ti, np.ones(ti.size)), _opening(v_ff=50.0), weight=800.0, density=1.0,
        half_width=0.25,
    )  # fmt: skip
    assert cda == pytest.approx(0.64)
    assert sd == pytest.approx(0.64 * math.hypot(0.6 / 50.0, stages.PAYLOAD_CDA_REL))


# the stage functions on known inputs --------------------------------------------------------


def test_line_stretch_is_half_a_sample_before_the_spike_in_its_window():
    ti = np.round(np.arange(9.0, 12.0, 0.1), 10)
    fi = np.ones(ti.size)
    fi[np.argmin(np.abs(ti - 10.2))] = 6.0  # the snatch, inside [t_deploy - 0.3, + 0.35]
    fi[np.argmin(np.abs(ti - 11.0))] = 9.0  # larger, but outside the spike window
    t_ls, spike, sd = stages._line_stretch(ti, fi, _opening(t_deploy=10.0), 0.1)
    assert t_ls == pytest.approx(10.15) and spike == 6.0 and sd == pytest.approx(0.05)


def test_main_peak_is_the_largest_mean_after_the_spike_window():
    # a spike at line stretch (10.0 s) and a broad main peak centred on 11.5 s
    ti = np.round(np.arange(9.5, 14.0, 0.05), 10)
    fi = 1.0 + 2.0 * np.exp(-(((ti - 11.5) / 0.3) ** 2))
    fi[np.argmin(np.abs(ti - 10.1))] = 8.0
    t_pk, pk_s, pk_raw = stages._main_peak(ti, fi, 10.0, _opening(t_end=14.0), 0.25)
    assert t_pk == pytest.approx(11.5, abs=1e-9)
    # the raw height is the sample at 11.5 s; the smoothed one its mean over +/- 0.25 s
    assert pk_raw == pytest.approx(3.0)
    near = np.abs(ti - 11.5) <= 0.25 + 1e-9
    assert pk_s == pytest.approx(float(np.mean(fi[near])), rel=1e-9)


def test_speed_drop_and_t_90_of_a_linear_deceleration():
    # 50 m/s until 3 s, then -5 m/s^2 down to 20 m/s (at 9 s): the speed is 1 m/s below v_ff
    # at 3.2 s; 90 % of the 30 m/s change (23 m/s) is reached at 8.4 s, 5.2 s after the drop
    t = np.round(np.arange(0.0, 20.0, 0.1), 10)
    v = np.clip(50.0 - 5.0 * np.clip(t - 3.0, 0.0, None), 20.0, None)
    op = _opening(t_deploy=2.9, t_end=12.0, v_ff=50.0)
    t_drop = stages._speed_drop(t, v, op)
    assert t_drop == pytest.approx(3.2, abs=1e-9)
    assert stages._t_90(t, v, op, t_drop, 20.0) == pytest.approx(5.2, abs=0.1 + 1e-9)
    # never dropping: the deployment
    assert stages._speed_drop(t, np.full(t.size, 50.0), op) == op.t_deploy


def test_width_at_half_height_of_a_triangle():
    # a triangle of height 4 above 1 g, half-base 2 s: at |f| = 3 g it is 2 s wide
    ti = np.linspace(0.0, 10.0, 401)
    f = 1.0 + 4.0 * np.clip(1.0 - np.abs(ti - 5.0) / 2.0, 0.0, None)
    assert stages._width(ti, f, 5.0, 3.0) == pytest.approx(2.0, abs=1e-9)
    assert stages._width(ti, f, 5.0, 0.5) is None  # never crossed: the whole record is above


def test_hinge_chi2_matches_a_least_squares_fit_per_breakpoint():
    # the closed-form 2-parameter normal equations against numpy's lstsq on the same design
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 2.0, 30)
    f = 1.7 + 0.8 * np.clip(t - 1.1, 0.0, None) ** 2 + rng.normal(0.0, 0.02, t.size)
    tb = np.linspace(0.2, 1.8, 17)
    chi, lv, c = stages._hinge_chi2(t, f, tb)
    for i, b in enumerate(tb):
        a = np.column_stack([np.ones_like(t), np.clip(t - b, 0.0, None) ** 2])
        coef, res, *_ = np.linalg.lstsq(a, f, rcond=None)
        assert lv[i] == pytest.approx(coef[0], rel=1e-9)
        assert c[i] == pytest.approx(coef[1], rel=1e-9)
        assert chi[i] == pytest.approx(float(np.sum((f - a @ coef) ** 2)), rel=1e-7)
    assert tb[int(np.argmin(chi))] == pytest.approx(1.1, abs=0.1)


def test_ramp_fit_recovers_a_linear_drag_area_ramp():
    # |f| = q(t) Sigma(t) with Sigma linear from line stretch (t = 0) to slider descent (t = 2 s)
    # and q = rho v^2 / 2 W for a speed falling 50 -> 32 m/s: the fitted ramp is the one built
    # (exact data: to 1e-9); a few outlying samples (a body swing) barely move it (Huber weights)
    t = np.linspace(0.35, 2.0, 40)
    v = 50.0 - 9.0 * t
    q = 0.5 * 1.06 * v**2 / 845.0
    s_ls, s_sd = 1.1, 2.7
    f = q * (s_ls + (s_sd - s_ls) * t / 2.0)
    got = stages._ramp_fit(t, f, q, 0.0, 2.0, 20.0)
    assert got[0] == pytest.approx(s_ls, rel=1e-9) and got[1] == pytest.approx(s_sd, rel=1e-9)
    noisy = f + np.random.default_rng(1).normal(0.0, 0.05, t.size)
    noisy[[5, 17, 30]] += 1.5
    got = stages._ramp_fit(t, noisy, q, 0.0, 2.0, 20.0)
    assert got[0] == pytest.approx(s_ls, rel=0.1) and got[1] == pytest.approx(s_sd, rel=0.05)
    assert 0.0 < got[2] < 0.2
    assert stages._ramp_fit(t[:4], f[:4], q[:4], 0.0, 2.0, 2.0) is None


def test_hinge_window_grows_until_the_breakpoint_is_bracketed():
    # a plateau, then a slow rise starting 2.0 s before its top (longer than HINGE_WINDOW):
    # the breakpoint is found at the rise's start, not at the first point of a 1.2 s window
    t = np.arange(0.35, 4.0, 1 / 13)
    t_b, end = 1.5, 3.5
    f = 1.7 + 0.4 * np.clip(t - t_b, 0.0, None) ** 2
    assert end - t_b > stages.HINGE_WINDOW
    grid, _, _, _, _, i_b = stages._hinge_search(t, f, 0.35, end, end)
    assert grid[i_b] == pytest.approx(t_b, abs=0.02)
    assert i_b > 0


def test_plateau_of_a_level_then_quadratic_rise():
    # IMU |f|: 1.8 g from the spike window's end (line stretch at 0) to slider descent at 1.6 s,
    # then 1.8 + 3 (t - 1.6)^2 up to the main peak; a steady 40 m/s: the plateau's level, its
    # end and the drag area 2 W |f| / (rho v^2) come back
    period = 1 / 13
    ti = np.arange(-0.5, 3.0, period)
    fi = 1.8 + 3.0 * np.clip(ti - 1.6, 0.0, None) ** 2
    t_pk = float(ti[np.argmax(np.where(ti <= 2.6, fi, -np.inf))])
    t = np.arange(-2.0, 5.0, 0.2)
    v = np.full(t.size, 40.0)
    notes: list[str] = []
    pl = stages._plateau(
        ti, fi, t_ls=0.0, t_pk=t_pk, pk_s=float(np.max(fi[ti <= t_pk])), cda=0.3, weight=800.0,
        density=1.0, t=t, v=v, notes=notes,
    )  # fmt: skip
    assert isinstance(pl, stages.Plateau), notes
    assert pl.start == pytest.approx(stages.SPIKE_WINDOW)
    assert pl.t_slider_descent == pytest.approx(1.6, abs=0.05)
    assert pl.level_g == pytest.approx(1.8, abs=1e-9) and pl.scatter_g == pytest.approx(0.0)
    assert pl.sigma_total == pytest.approx(2 * 800.0 * 1.8 / 1600.0, rel=1e-9)
    # its JSON by attribute name
    assert pl.to_dict() == {n: getattr(pl, n) for n in stages.Plateau.__dataclass_fields__}
    # too soon after the spike: no plateau, and a note says why
    notes = []
    none = stages._plateau(
        ti, fi, t_ls=0.0, t_pk=0.5, pk_s=2.0, cda=0.3, weight=800.0, density=1.0, t=t, v=v,
        notes=notes,
    )  # fmt: skip
    assert none is None and notes and notes[0].startswith("no plateau")


# measured on a synthetic jump whose truth is known ------------------------------------------


@pytest.fixture(scope="module")
def measured():
    from chute.flysight.detect import detect_opening
    from chute.flysight.synth.config import random_config
    from chute.flysight.synth.generate import generate_jump
    from chute.flysight.synth.records import jump_records

    cfg = random_config(1003, "free_fall", population="real")
    jump = generate_jump(cfg)
    track, imu = jump_records(jump, before=20.0)
    op = detect_opening(track, imu=imu)
    return stages.measure_stages(track, imu, op, weight=cfg.weight), jump.truth, cfg


def test_measured_stages_of_a_synthetic_jump_match_its_truth(measured):
    st, truth, cfg = measured
    assert st.basis == "imu" and st.weight == cfg.weight
    # line stretch within two IMU periods (the spike's sample is inside the snatch)
    assert abs(st.t_line_stretch - truth.t_line_stretch) < 2 * 0.077
    assert st.plateau_found  # this seed has one
    assert abs(st.t_slider_descent - truth.t_slider_descent) < 3 * st.t_slider_descent_sd
    assert abs(st.v0 - truth.v0) < 3 * st.v0_sd
    assert st.main_peak_g >= st.main_peak_g_smoothed  # a raw sample tops the mean about it


def test_opening_stages_uncertainties_are_sd_with_deprecated_sigma_aliases(measured):
    st, _, _ = measured
    d = st.to_dict()
    pairs = {
        "t_line_stretch_sigma": "t_line_stretch_sd", "v0_sigma": "v0_sd",
        "sigma0_sigma": "sigma0_sd", "payload_drag_area_sigma": "payload_drag_area_sd",
        "t_slider_descent_sigma": "t_slider_descent_sd", "t_ep_sigma": "t_ep_sd",
        "plateau_level_sigma_g": "plateau_level_sd_g", "sigma0_total_sigma": "sigma0_total_sd",
        "sigma_sd_total_sigma": "sigma_sd_total_sd",
    }  # fmt: skip
    for old, new in pairs.items():
        with pytest.warns(DeprecationWarning, match=new):
            assert getattr(st, old) == getattr(st, new)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        st.t_ep_sd  # noqa: B018 - the new names do not warn
    # the JSON keeps every legacy key and carries the _sd twin beside it, with the same value
    twins = {
        "line_stretch_sigma_s": "line_stretch_sd_s", "t_ep_sigma_s": "t_ep_sd_s",
        "v0_sigma_m_s": "v0_sd_m_s", "sigma0_sigma_m2": "sigma0_sd_m2",
        "sigma0_total_sigma_m2": "sigma0_total_sd_m2", "slider_descent_sigma_s": "slider_descent_sd_s",
        "payload_drag_area_sigma_m2": "payload_drag_area_sd_m2",
        "plateau_level_sigma_g": "plateau_level_sd_g",
    }  # fmt: skip
    keys = list(d)
    for old, new in twins.items():
        assert d[old] == d[new]
        assert keys.index(new) == keys.index(old) + 1
    assert d["line_stretch_sd_s"] == pytest.approx(st.t_line_stretch_sd, abs=1e-4)


def test_gnss_only_stages_have_no_plateau():
    # without an IMU: line stretch is the deployment, no spike, no plateau (the GNSS blurs it)
    t = np.round(np.arange(0.0, 30.0, 0.2), 10)
    v = np.where(t < 10.0, 50.0, np.clip(50.0 - 12.0 * (t - 10.0), 12.0, None))
    track = _track(t, v)
    op = _opening(t_deploy=10.0, t_end=14.0, v_ff=50.0)
    st = stages.measure_stages(track, None, op, weight=800.0, density=1.0)
    assert st.basis == "gnss" and st.t_line_stretch == 10.0 and not st.plateau_found
    assert st.line_stretch_spike_g is None and st.t_line_stretch_sd == 0.15
    # a steady 12 m/s^2 deceleration reads |dV/dt - g| = sqrt(12^2 + G0^2 ...) along one axis:
    # here velocity and gravity are collinear, so |f| = (12 + G0) / G0 at the main peak
    assert st.main_peak_g == pytest.approx((12.0 + G0) / G0, rel=0.02)
