"""FlySight opening detection and IPM fit: recovery of known parameters from synthetic FlySight-like
data, and the shared samples (deployment inside the opening visible in the data, IMU/GNSS clock
agreement, fitted line stretch vs the IMU snatch spike, CLI JSON)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from chute.catalog import get_canopy, reference_scenario
from chute.cli.main import main
from chute.core.atmosphere import isa_density
from chute.core.ipm import terminal_speed
from chute.errors import ModelError
from chute.flysight.detect import detect_opening
from chute.flysight.fit import FixedInputs, fit_opening, model_speed
from chute.flysight.jump import analyse_jump
from chute.flysight.signals import smoothed_derivative, track_speed
from chute.flysight.types import HOP_AND_POP_MAX_S
from chute.io.flysight import read_sensor, read_track
from chute.io.flysight_parse import parse_utc
from chute.io.flysight_records import GnssTrack

DATA = Path(__file__).parents[1] / "data" / "flysight"
FS2_TRACK = DATA / "ssscoring-fs2" / "TRACK.CSV"
FS2_SENSOR = DATA / "ssscoring-fs2" / "SENSOR.CSV"
FS1 = sorted((DATA / "ssscoring-fs1").glob("*.[cC][sS][vV]"))


def _reference_inputs(density=None) -> FixedInputs:
    ref = reference_scenario()
    can = get_canopy(ref.canopy)
    return FixedInputs(ref.weight, density or ref.density, ref.sigma0, can.sigma_f_m2)


def test_smoothed_derivative_exact_on_polynomials():
    # A straight-line fit gives the exact slope of a line, and of a parabola at the centre of a
    # symmetric window (the quadratic term is orthogonal to t there).
    rng = np.random.default_rng(4)
    t = np.cumsum(rng.uniform(0.08, 0.3, 60))
    np.testing.assert_allclose(smoothed_derivative(t, 3.0 - 2.5 * t, 0.25), -2.5, rtol=1e-10)
    tu = np.arange(0, 5, 0.1)
    d = smoothed_derivative(tu, tu**2, 0.25)
    np.testing.assert_allclose(d[5:-5], 2 * tu[5:-5], rtol=1e-9)


def _synthetic_track(t_ep, k, c, v_ff=55.0, noise=0.0, seed=0, rate=10.0) -> tuple:
    """velN/velE/velD at ``rate`` Hz from the two-stage model, with the glide starting at the end
    of slider descent (horizontal speed growing 5 m/s per s while |V| follows the model)."""
    t_ls = parse_utc("2024-09-17T19:26:01.600Z") + 0.037  # line stretch between two samples
    tt = np.arange(-6.0, 10.0, 1.0 / rate)
    v, hist = model_speed(tt, v_ff, t_ep, k, c, rtol=1e-12)
    vh = np.clip(5.0 * (tt - hist.t_end), 0.0, None)
    vh = np.minimum(vh, 0.8 * v)
    rng = np.random.default_rng(seed)
    vn = vh + noise * rng.standard_normal(tt.size)
    ve = noise * rng.standard_normal(tt.size)
    vd = np.sqrt(v**2 - vh**2) + noise * rng.standard_normal(tt.size)
    n = tt.size
    nan = np.full(n, np.nan)
    track = GnssTrack(
        "synthetic",
        "synthetic",
        "",
        tt + t_ls,
        nan,
        nan,
        1000.0 - np.cumsum(vd) / rate,
        vn,
        ve,
        vd,
        nan,
        nan,
        nan,
        nan,
        n,
    )
    return track, t_ls, hist


def test_fit_recovers_known_parameters_noise_free():
    # Exact model data at 10 Hz: the fit is limited only by the sampling of the start of the
    # opening, the solver tolerance and the model's interpolation (241 samples), so recovery
    # must be tight (it is exact to ~1e-4 in practice; the bounds leave a margin for that).
    c = _reference_inputs()
    track, t_ls, hist = _synthetic_track(0.6, 0.02, c)
    op = detect_opening(track)
    assert t_ls - 0.2 < op.t_deploy < t_ls + 0.2
    fit = fit_opening(track.t, track_speed(track), op, c)
    assert fit.t_ls == pytest.approx(t_ls, abs=0.005)
    assert fit.t_ep == pytest.approx(0.6, abs=0.005)
    assert fit.k == pytest.approx(0.02, rel=0.01)
    assert fit.v0 == pytest.approx(hist.v0, abs=0.05)
    assert fit.rms < 0.02


@pytest.mark.parametrize("rate,seed", [(10.0, 11), (5.0, 12)])
def test_fit_recovers_known_parameters_with_gnss_noise(rate, seed):
    # GNSS-like white noise of 0.4 m/s per velocity component (FlySight sAcc during the shared
    # openings is 0.3-0.7 m/s). Recovery is checked against the fit's own 1-sigma uncertainty
    # (within 3 sigma), and the uncertainty must be small enough for the numbers to mean something.
    c = _reference_inputs()
    t_ep, k = 0.8, 0.03
    track, t_ls, hist = _synthetic_track(t_ep, k, c, noise=0.4, seed=seed, rate=rate)
    op = detect_opening(track)
    fit = fit_opening(track.t, track_speed(track), op, c)
    assert abs(fit.t_ep - t_ep) <= 3 * fit.t_ep_sd
    assert abs(fit.k - k) <= 3 * fit.k_sd
    assert abs(fit.t_ls - t_ls) <= 3 * fit.t_ls_sd
    assert fit.t_ep_sd < 0.25 and fit.k_sd < 0.5 * k
    assert 0.25 < fit.rms < 0.6  # the noise level, not a misfit


def test_prediction_with_fixed_k_recovers_t_ep():
    c = _reference_inputs()
    track, t_ls, _ = _synthetic_track(0.9, 0.03, c, noise=0.3, seed=5)
    fit = fit_opening(track.t, track_speed(track), detect_opening(track), c, k=0.03)
    assert fit.k_fixed and fit.k == 0.03
    assert abs(fit.t_ep - 0.9) <= 3 * fit.t_ep_sd and fit.t_ep_sd < 0.1


def test_no_opening_is_a_model_error():
    c = _reference_inputs()
    track, _, _ = _synthetic_track(0.6, 0.02, c)
    keep = track.t < track.t[0] + 5.0  # free fall only
    cut = GnssTrack(
        *[
            getattr(track, f)[keep]
            if isinstance(getattr(track, f), np.ndarray)
            else getattr(track, f)
            for f in GnssTrack.__dataclass_fields__
        ]
    )
    with pytest.raises(ModelError, match="no opening found"):
        detect_opening(cut)


@pytest.fixture(scope="module")
def fs2_jump():
    track = read_track(FS2_TRACK)
    op = detect_opening(track)
    return analyse_jump(
        track, _reference_inputs(isa_density(op.altitude_m)), read_sensor(FS2_SENSOR), opening=op
    )


def test_fs2_deployment_inside_visible_opening(fs2_jump):
    # tests/data/flysight README (from the shared data README): velD falls from about 55 to
    # 19 m/s in about 1.5 s near 19:26:01.6Z.
    op = fs2_jump.opening
    assert parse_utc("2024-09-17T19:26:00.9Z") < op.t_deploy < parse_utc("2024-09-17T19:26:02.2Z")
    assert 1.0 < op.duration < 3.0
    assert 50.0 < op.v_ff < 60.0


@pytest.mark.parametrize("path", FS1, ids=lambda p: p.name)
def test_fs1_deployment_inside_visible_opening(path):
    # The opening seen in the raw data, by a rule independent of the detector: the last sample
    # with velD > 50 m/s before velD first drops below 15 m/s (README: from 50-60 m/s to under
    # 15 m/s within 3-5 s). The deployment must lie at most 1 s before it and before the drop.
    track = read_track(path)
    vd, t = track.vel_d, track.t
    i15 = int(np.argmax((vd < 15) & (np.arange(vd.size) > np.argmax(vd))))
    i50 = int(np.nonzero(vd[:i15] > 50)[0][-1])
    assert t[i15] - t[i50] < 6.0
    op = detect_opening(track)
    assert t[i50] - 1.0 <= op.t_deploy <= t[i15]
    # The end of the opening is the speed settling into canopy flight: after the peak, and
    # near the first velD < 15 m/s (within the 3-9 s openings of real logs).
    assert op.t_deploy < op.t_peak < op.t_end
    assert t[i15] - 1.0 <= op.t_end <= t[i15] + 8.0
    assert 45.0 < op.v_ff < 70.0


def test_fs2_imu_clock_agrees_with_gnss(fs2_jump):
    # The shared data README: with the $TIME rows and no leap-second correction, the IMU lines up
    # with the GNSS-derived acceleration (lag about 0 s). An 18 s leap-second error would show.
    assert abs(fs2_jump.imu_lag) < 0.15


def test_fs2_fitted_line_stretch_matches_imu_snatch(fs2_jump):
    # Independent check of t_ls: the snatch at line stretch is the largest raw IMU spike near
    # the deployment; the fit of the GNSS speed alone must place t_ls within 2 IMU samples.
    j = fs2_jump
    imu = j.imu
    w = (imu.t > j.opening.t_deploy - 0.5) & (imu.t < j.opening.t_deploy + 0.8)
    a = imu.specific_force_g - 1.0
    t_spike = imu.t[w][np.argmax(a[w])]
    assert abs(t_spike - j.fit.t_ls) < 0.16


def test_fs2_fit_is_plausible(fs2_jump):
    f = fs2_jump.fit
    c = f.canopy
    # Eq. 8: v0 lies between the terminal speed under Sigma0 and v_ff.
    assert terminal_speed(c.weight, c.density, c.sigma0) < f.v0 <= f.v_ff
    assert f.rms < 1.5  # about 2-3 x the GNSS speed accuracy (sAcc 0.3-0.7 m/s here)
    assert 0.0 <= f.t_ep < 2.0 and f.k > 0
    # the model's peak seen through the GNSS differentiator vs the GNSS peak: within 1 g
    assert abs(fs2_jump.peaks.a_max_g_model_gnss - fs2_jump.peaks.a_max_g_gnss) < 1.0


def test_cli_json_single_jump(capsys):
    rc = main(
        [
            "flysight",
            str(FS2_TRACK),
            "--sensor",
            str(FS2_SENSOR),
            "--json",
            "--weight",
            "90 kg",
            "--canopy",
            "Sabre 150",
        ]
    )
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    for key in (
        "deployment_utc",
        "v_ff_m_s",
        "t_ep_s",
        "v0_m_s",
        "k",
        "a_max_g_model",
        "a_max_g_measured",
        "opening_duration_s",
    ):
        assert d[key] is not None, key
    assert d["deployment_utc"].startswith("2024-09-17T19:26:0")
    # the free-fall time is exit to deployment, on the jump and in its stages
    dep, ext = parse_utc(d["deployment_utc"]), parse_utc(d["exit_utc"])
    assert d["free_fall_s"] == pytest.approx(dep - ext, abs=2e-3)
    assert d["stages"]["free_fall_s"] == pytest.approx(d["free_fall_s"], abs=2e-3)
    assert d["kind"] == "free_fall" and d["free_fall_s"] > HOP_AND_POP_MAX_S
    assert d["a_max_g_measured_source"].startswith("IMU")
    assert d["inputs"]["weight_n"] == pytest.approx(90 * 9.80665)
    assert d["sources"]["weight"] == "option"


@pytest.mark.slow
def test_cli_folder_with_reference_and_plot(tmp_path, capsys):
    png = tmp_path / "jumps.png"
    rc = main(["flysight", str(DATA), "--reference", str(FS2_TRACK), "--json", "--plot", str(png)])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["predictions"]) == len(FS1)
    ref = d["reference"]
    rho_ref = ref["inputs"]["density_kg_m3"]
    for p in d["predictions"]:
        if "error" in p:
            continue
        # Eq. 7: K is proportional to rho; each jump has its own ISA density
        assert p["k"] == pytest.approx(ref["k"] * p["density_kg_m3"] / rho_ref, rel=1e-12)
        assert p["a_max_g_model"] is not None and p["a_max_g_measured"] is not None
    assert set(d["skill"]) >= {"model", "baseline_mean_of_others", "baseline_v_ff_squared"}
    assert d["summary"]["n_files"] == len(FS1) + 1
    assert png.stat().st_size > 10_000


def test_cli_errors(tmp_path, capsys):
    assert main(["flysight", str(tmp_path / "nope.csv")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["flysight", str(FS2_TRACK), "--area", "150 ft^2", "--sigma-f", "2 m^2"]) == 2
    assert main(["flysight", str(FS2_TRACK), "--weight", "90"]) == 2  # bare number refused
    err = capsys.readouterr().err
    assert "weight" in err and "Traceback" not in err


# --- exit, free-fall time and kind (issue 30, item 6) ----------------------------------------


def _synthetic_jump(seed: int, kind: str, population: str):
    from chute.flysight.synth.config import random_config
    from chute.flysight.synth.generate import generate_jump
    from chute.flysight.synth.records import jump_records

    cfg = random_config(seed, kind, population=population)
    jump = generate_jump(cfg)
    track, imu = jump_records(jump)
    return cfg, jump.truth, track, imu


@pytest.mark.parametrize(
    "seed,kind,population",
    [(3, "hop_and_pop", "real"), (21, "hop_and_pop", "default"), (5, "free_fall", "real")],
)
def test_free_fall_time_is_the_delay_and_sets_the_kind(seed, kind, population):
    # free_fall_s recovers the generator's delay (exit to line stretch): the exit estimate is
    # within ~0.2 s of leaving the aircraft (velD grows at ~g from the aircraft's, sampled at
    # 5-10 Hz) and the deployment within ~0.1 s of line stretch; 0.3 s is both.
    cfg, truth, track, imu = _synthetic_jump(seed, kind, population)
    op = detect_opening(track, imu=imu)
    assert op.free_fall_s == pytest.approx(op.t_deploy - op.t_exit)
    assert abs(op.free_fall_s - cfg.delay) < 0.3
    assert op.kind == kind
    assert (op.free_fall_s < HOP_AND_POP_MAX_S) == (kind == "hop_and_pop")


def test_hop_and_pop_limit_is_80_percent_of_terminal_vertical_speed():
    # From rest, v_z = v_t tanh(g t / v_t): the limit is where v_z reaches 0.8 v_t for the
    # detection's belly-to-earth terminal speed.
    from chute.core.constants import G0
    from chute.flysight.detect import JUMPER_TERMINAL_SPEED as VT

    assert VT * np.tanh(G0 * HOP_AND_POP_MAX_S / VT) == pytest.approx(0.8 * VT, rel=1e-12)
    assert 5.0 < HOP_AND_POP_MAX_S < 6.0  # what jumpers call a hop-and-pop: a few seconds


def test_an_unsteady_longer_delay_is_a_free_fall_with_a_note():
    # 8 s out, a track or a flare (RMS slope 0.4 g > steady_g): the old rule called it a
    # hop-and-pop (under 12 s without a steady fall); it is a free fall that was not steady.
    from chute.flysight.detect import _jump_kind
    from chute.flysight.types import DetectionSettings

    notes: list[str] = []
    assert _jump_kind(8.0, 0.4, False, cfg=DetectionSettings(), notes=notes) == "free_fall"
    assert any("no steady free fall" in n for n in notes)
    notes = []
    assert _jump_kind(3.0, 0.4, False, cfg=DetectionSettings(), notes=notes) == "hop_and_pop"
    assert any("hop-and-pop" in n for n in notes)


# --- line stretch of a short delay is the snatch, not an exit blip (issue 30, item 6) ------------


#: Synthetic hop-and-pops whose line stretch was misplaced before round 3 (issue 30, item 6):
#: LATE, 1.5-1.9 s delays: the exit was taken where velD passed 10 m/s, ~1.3 s after leaving the
#: aircraft, i.e. at line stretch itself, so the IMU search, which starts after exit, missed the
#: snatch and put line stretch 1.3-2.5 s late, on slider descent's rise; EARLY, 3.3-4.6 s
#: delays: the IMU looked for the step of |f| only up to 0.8 s after the GNSS onset, which the
#: pilot chute's drag and the noise put 1-1.4 s early, and line stretch went to a pilot-chute
#: jerk or a body-motion bump 0.8-2.1 s early.
LATE = [(12, "default"), (174, "default"), (77, "real"), (152, "real")]
EARLY = [(50, "real"), (131, "default"), (170, "default"), (123, "default")]


@pytest.mark.parametrize("seed,population", LATE + EARLY)
def test_short_delay_line_stretch_is_the_snatch(seed, population):
    # Made with a known line stretch and exit. Half an IMU period (0.04 s) is the spike's own
    # resolution; 0.15 s leaves room for the jitter.
    from chute.flysight.stages import measure_stages

    cfg, truth, track, imu = _synthetic_jump(seed, "hop_and_pop", population)
    op = detect_opening(track, imu=imu)
    st = measure_stages(track, imu, op, weight=cfg.weight)
    assert abs(op.t_exit - truth.t_exit) < 0.3
    assert abs(st.t_line_stretch - truth.t_line_stretch) < 0.15
    assert op.kind == "hop_and_pop"


def _hand_built_flight(t_ls: float, cda_pc: float):
    """A short delay integrated by hand (1 ms Euler steps, vertical plane): a level aircraft at
    40 m/s, exit at t = 0, the jumper's drag area 0.56 m^2 (terminal 52 m/s at 86 kg), a pilot
    chute and bag of ``cda_pc`` [m^2] (reached over 0.3 s) for the last 1 s before line stretch
    ``t_ls`` [s], then early pressurization at 0.6 m^2 for 1.2 s and the canopy growing to
    20 m^2 over 1.5 s. Returns (t [s], horizontal and down velocity [m/s], height [m], |f| [g])."""
    from chute.core.constants import G0

    mass, rho, dt = 86.0, 1.1, 1e-3
    ts = np.arange(-5.0, 25.0, dt)
    u, w, h = 40.0, 0.0, 1500.0
    out = np.empty((4, ts.size))
    for i, t in enumerate(ts):
        if t < 0.0:  # in the aircraft: level flight, the IMU reads 1 g
            out[:, i] = u, 0.0, h, 1.0
            continue
        area = 0.56
        if t_ls - 1.0 <= t < t_ls:
            area += cda_pc * min(1.0, (t - t_ls + 1.0) / 0.3)
        if t >= t_ls:
            x = min(1.0, max(0.0, (t - t_ls - 1.2) / 1.5))
            area += 0.6 + (20.0 - 0.6) * x * x
        v = math.hypot(u, w)
        a = 0.5 * rho * area * v / mass  # drag per unit speed [1/s]
        out[:, i] = u, w, h, a * v / G0
        u, w, h = u - a * u * dt, w + (G0 - a * w) * dt, h - w * dt
    return ts, out


def _hand_built_short_delay(seed: int, *, blip_g=1.4, t_blip=1.4, snatch_g=2.5, t_ls=4.1):
    """The issue's real short delay, built by hand: a ``blip_g`` blip ``t_blip`` s after exit and
    a ``snatch_g`` snatch at ``t_ls`` (2.7 s later), each one 13 Hz IMU sample (a jerk and a
    snatch shorter than the 77 ms period); GNSS at 5 Hz behind a 0.1 s receiver lag with the
    noise of sAcc 0.5 m/s (per axis sAcc / sqrt(3)). Returns (track, imu, t_ls on the clock)."""
    from chute.io.flysight_records import ImuRecord

    ts, (u, w, h, f) = _hand_built_flight(t_ls, cda_pc=0.5)
    rng = np.random.default_rng(seed)
    t0 = 1.7e9
    tg = np.arange(-5.0, 25.0, 0.2)
    k = np.searchsorted(ts, tg)
    kl = np.maximum(k - 100, 0)  # the receiver's 0.1 s lag
    n, s_acc = tg.size, 0.5
    track = GnssTrack(
        path="<hand-built>", format="FlySight 2", firmware="test", t=t0 + tg,
        lat=np.full(n, 45.0), lon=np.full(n, 7.0), h_msl=h[k],
        vel_n=u[kl] + s_acc / math.sqrt(3) * rng.standard_normal(n), vel_e=np.zeros(n),
        vel_d=w[kl] + s_acc / math.sqrt(3) * rng.standard_normal(n), h_acc=np.full(n, 2.0),
        v_acc=np.full(n, 3.0), s_acc=np.full(n, s_acc), num_sv=np.full(n, 12.0), n_rows=n,
    )  # fmt: skip
    ti = np.arange(-5.0, 24.9, 0.0769) + 0.01
    fi = f[np.searchsorted(ts, ti)] + 0.05 * rng.standard_normal(ti.size)
    fi[np.argmin(np.abs(ti - t_blip))] = blip_g
    fi[np.flatnonzero(ti >= t_ls)[0]] = snatch_g
    zero = np.zeros(ti.size)
    imu = ImuRecord(
        path="<hand-built>", t=t0 + ti, t_sensor=ti, ax=fi, ay=zero, az=zero, clock_offset=t0,
        clock_drift_ppm=0.0, clock_residual_max=0.0, n_time_rows=30, leap_seconds=0.0,
        n_rows=ti.size,
    )  # fmt: skip
    return track, imu, t0 + t_ls


def test_hand_built_short_delay_line_stretch_is_the_snatch_not_the_exit_blip():
    # The real jump: a 1.4 g blip 1.4 s after exit, the 2.5 g snatch 2.7 s later. With
    # the GNSS noise of sAcc 0.5 m/s the pilot chute's drag puts the GNSS onset up to 1 s early;
    # before the snatch search 4 of these 20 noise draws put line stretch on the blip (2.75 s
    # early). Line stretch must be at the snatch sample, within half an IMU period plus jitter.
    from chute.flysight.stages import measure_stages

    for seed in range(20):
        track, imu, t_ls = _hand_built_short_delay(seed)
        op = detect_opening(track, imu=imu)
        st = measure_stages(track, imu, op)
        assert abs(st.t_line_stretch - t_ls) < 0.15, seed
        assert st.line_stretch_spike_g == pytest.approx(2.5), seed
        assert op.kind == "hop_and_pop"
