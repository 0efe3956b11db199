"""chute.flysight.jump: one jump analysed. The records (Peaks, OpeningG, SensorBasis,
HeldStages, StageUse, JumpAnalysis) and the stage functions (what a fit held to the measured
stages takes, the early pressurization read from the main rise, the sensor basis, the jumper's
drag area) against inputs whose answer is known by hand or by a separate method."""

import dataclasses
import math
import warnings
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from chute.core.inputs import v0_from_early_pressurization
from chute.flysight import jump
from chute.flysight.fit import FixedInputs, Measured, StagePriors, ep_v0
from chute.flysight.selection import FitWindows, ModelSelection
from chute.io.flysight_records import GnssTrack

DATA = Path(__file__).parents[1] / "data" / "flysight"
FS2 = DATA / "ssscoring-fs2"
FS1 = DATA / "ssscoring-fs1" / "ciurana_17-46-49.CSV"

C = FixedInputs(845.0, 1.06, 1.9, 28.0)


def _track(t, v) -> GnssTrack:
    n = t.size
    nan = np.full(n, np.nan)
    return GnssTrack(
        path="synthetic", format="FlySight 2", firmware="", t=t, lat=nan, lon=nan,
        h_msl=np.full(n, 1000.0), vel_n=np.zeros(n), vel_e=np.zeros(n), vel_d=v, h_acc=nan,
        v_acc=nan, s_acc=np.full(n, 0.2), num_sv=np.full(n, 12.0), n_rows=n,
    )  # fmt: skip


# what a fit held to the measured stages takes ----------------------------------------------


def _use(basis="imu", held=None):
    st = SimpleNamespace(basis=basis, t_line_stretch=100.0)
    pri = StagePriors(
        t_peak=Measured(102.5, 0.12), t_ls=Measured(100.0, 0.04), t_ep=Measured(1.6, 0.1),
        v0=Measured(33.0, 0.5),
    )  # fmt: skip
    return jump.StageUse(stages=st, priors=pri, held=held)


def test_held_stages_windows_and_drag_areas_by_hand():
    held = jump.HeldStages(
        sigma0=2.2, sigma_sd=3.1, t_slider_descent=101.6, sigma_ls=1.4, source="plateau"
    )
    model_in, priors, win = jump._held_stages(True, _use(held=held), C)
    assert (model_in.sigma0, model_in.sigma_sd, model_in.sigma_ls) == (2.2, 3.1, 1.4)
    assert (model_in.weight, model_in.sigma_f) == (C.weight, C.sigma_f)
    assert priors.names() == ("t_peak", "t_ls", "t_ep", "v0")
    # speed to 0.2 s before the main peak (IMU), IMU to 0.02 s after it; the IMU left out from
    # 0.1 s before line stretch to 0.2 s before slider descent (later than the spike window)
    assert win.imu_exclude == pytest.approx((99.9, 101.4))
    assert win.speed_end == pytest.approx(102.3) and win.imu_end == pytest.approx(102.52)
    # a drag area at slider descent outside (0, Sigma_f) falls back to Sigma0; a bad ramp
    # start to none
    bad = jump.HeldStages(
        sigma0=2.2, sigma_sd=40.0, t_slider_descent=100.2, sigma_ls=-1.0, source="main_rise"
    )
    model_in, _, win = jump._held_stages(True, _use(held=bad), C)
    assert (model_in.sigma_sd, model_in.sigma_ls) == (2.2, None)
    assert win.imu_exclude == pytest.approx((99.9, 100.35))  # the spike window ends later
    # GNSS basis: no IMU window, the speed to 0.5 s after the peak
    _, _, win = jump._held_stages(True, _use(basis="gnss"), C)
    assert win.imu_exclude is None and win.speed_end == pytest.approx(103.0)
    # not used: the inputs as given, no priors, no windows
    model_in, priors, win = jump._held_stages(False, _use(held=held), C)
    assert model_in == C and not priors and win == FitWindows()


def test_held_stages_note_names_the_priors_and_the_source():
    held = jump.HeldStages(
        sigma0=2.25, sigma_sd=None, t_slider_descent=101.0, sigma_ls=None, source="main_rise"
    )
    note = jump._held_stages_note(_use().priors, held)
    assert "t_peak, t_ls, t_ep, v0" in note and "no plateau" in note
    assert "(2.25 m^2 with the jumper's)" in note and "(2.25 m^2)" in note
    assert "Sigma0 as given" in jump._held_stages_note(StagePriors(t_ls=Measured(1, 1)), None)


def test_ramp_start_inverts_the_early_pressurization_ramp():
    # the drag area at line stretch that takes v_ff to v0 over t_ep (jump._ramp_start) is the one
    # the ramp was built with (fit.ep_v0, the compiled kernel's integration); with the ramp's
    # end unknown (no IMU) it grows EP_GROWTH times; an impossible v0 gives None
    c = FixedInputs(845.0, 1.06, 1.9, 28.0, sigma_ls=1.1, sigma_sd=2.7)
    v0 = float(ep_v0(50.0, [2.0], c)[0])
    assert 25.0 < v0 < 45.0
    assert jump._ramp_start(50.0, 2.0, v0, 2.7, c) == pytest.approx(1.1, rel=1e-5)
    c2 = FixedInputs(845.0, 1.06, 1.9, 28.0, sigma_ls=1.1, sigma_sd=jump.EP_GROWTH * 1.1)
    v2 = float(ep_v0(50.0, [2.0], c2)[0])
    assert jump._ramp_start(50.0, 2.0, v2, None, c) == pytest.approx(1.1, rel=1e-5)
    assert jump._ramp_start(50.0, 2.0, 60.0, 2.7, c) is None  # v0 above v_ff: none gives it
    # a constant Sigma0 (no ramp) is Eq. 8
    assert ep_v0(50.0, [2.0], C)[0] == pytest.approx(
        v0_from_early_pressurization(50.0, 2.0, 1.9, 845.0, 1.06)
    )


def test_main_rise_sigma0_is_eq8s_for_the_measured_speed():
    # no plateau, a main peak 2.5 s after line stretch: slider descent MAIN_RISE s before it,
    # v0 the speed then (a linear deceleration: 50 - 6 t after line stretch at t = 0), Sigma0
    # the one that takes v_ff to v0 over t_ep under Eq. 8 (checked by Eq. 8 itself)
    t = np.round(np.arange(-5.0, 10.0, 0.2), 10)
    v = np.where(t < 0.0, 50.0, np.clip(50.0 - 6.0 * t, 12.0, None))
    st = SimpleNamespace(t_main_peak=2.5, t_line_stretch=0.0, v_ff=50.0)
    rise = jump._main_rise(st, None, _track(t, v), v, C, C)
    t_sd = 2.5 - jump.MAIN_RISE
    assert rise.held.t_slider_descent == pytest.approx(t_sd)
    assert rise.t_ep == pytest.approx(t_sd) and rise.held.source == "main_rise"
    assert rise.v0.value == pytest.approx(50.0 - 6.0 * t_sd)
    v0_back = v0_from_early_pressurization(50.0, t_sd, rise.held.sigma0, C.weight, C.density)
    assert v0_back == pytest.approx(rise.v0.value, abs=1e-4)
    # its uncertainty: the timing's (MAIN_RISE_SD x slope), the lag's (0.1 x slope), sAcc
    assert rise.v0.sd == pytest.approx(math.sqrt((0.25 * 6) ** 2 + (0.1 * 6) ** 2 + 0.2**2))
    d = rise.to_dict()
    assert d["held"]["sigma0"] == rise.held.sigma0 and d["v0"] == {"value": rise.v0.value,
                                                                   "sd": rise.v0.sd}  # fmt: skip
    # a speed of 5 m/s after line stretch fell faster than any drag area below Sigma_f allows
    # (the terminal speed at 0.95 Sigma_f is 7.7 m/s): none
    fast = np.where(t < 0.0, 50.0, 5.0)
    assert jump._main_rise(st, None, _track(t, fast), fast, C, C) is None


# the sensor basis and the jumper's drag area ------------------------------------------------


def test_model_on_sensor_basis_is_the_mean_over_one_period():
    # a linear |f| is unchanged by a symmetric mean; a parabola gains the sub-samples' variance
    lin = SimpleNamespace(specific_force_g=lambda t: 2.0 + 0.5 * np.asarray(t))
    ti = np.array([1.0, 2.0, 3.5])
    assert jump.model_on_sensor_basis(lin, ti, 0.08) == pytest.approx(2.0 + 0.5 * ti)
    par = SimpleNamespace(specific_force_g=lambda t: np.asarray(t) ** 2)
    sub = np.linspace(-0.04, 0.04, 5)
    assert jump.model_on_sensor_basis(par, ti, 0.08) == pytest.approx(ti**2 + np.mean(sub**2))


def test_payload_drag_area_takes_weight_and_density_from_the_fixed_inputs():
    # |f| = 1 g at 50 m/s: W / (rho v^2 / 2) = 845 / (0.53 x 2500)
    t = np.arange(0.0, 20.0, 0.2)
    op = SimpleNamespace(t_deploy=10.0, v_ff=50.0)
    got = jump.payload_drag_area(_track(t, np.full(t.size, 50.0)), None, op, C)
    assert got == pytest.approx(845.0 / (0.5 * 1.06 * 2500.0), rel=1e-9)


def test_sensor_basis_without_a_main_peak_is_only_its_basis():
    assert jump.SensorBasis().to_dict() == {
        "basis": jump.SENSOR_BASIS,
        "model_peak_in_slider_descent": None,
    }
    s = jump.SensorBasis(imu_main_peak_g=3.0, model_main_peak_g=2.7, main_peak_error=-0.1)
    assert list(s.to_dict())[:4] == ["basis", "imu_main_peak_g", "model_main_peak_g",
                                     "main_peak_error"]  # fmt: skip


def test_peaks_attributes_are_their_json_keys_with_deprecated_old_names():
    pk = jump.Peaks(
        imu_peak_g=4.0, imu_line_stretch_peak_g=3.0, imu_main_peak_g=3.5,
        imu_main_peak_g_smoothed=2.8, model_main_peak_g_smoothed=2.6, model_line_stretch_peak_g=2.0,
        model_peak_at="slider_descent", t_imu_main=5.0, a_max_g_gnss=1.9, t_gnss_peak=5.1,
        a_max_g_model_gnss=1.7,
    )  # fmt: skip
    old = {
        "imu_spike_g": 3.0, "imu_main_g": 3.5, "imu_main_g_smoothed": 2.8,
        "model_main_g_smoothed": 2.6, "model_spike_g": 2.0, "gnss_a_max_g": 1.9,
        "model_a_max_g_gnss": 1.7,
    }  # fmt: skip
    for name, value in old.items():
        with pytest.warns(DeprecationWarning):
            assert getattr(pk, name) == value
    d = pk.to_dict()
    assert d["imu_main_peak_g_smoothed"] == 2.8 and d["a_max_g_model_gnss"] == 1.7


# a whole jump -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def fs2():
    from chute.flysight.report import analyse_flysight

    return analyse_flysight(FS2 / "TRACK.CSV", FS2 / "SENSOR.CSV", weight="190 lbf")


def test_jump_records_are_typed_and_their_json_is_the_reports(fs2):
    j, d = fs2.jump, fs2.to_dict()
    assert isinstance(j.opening_g, jump.OpeningG) and isinstance(j.sensor, jump.SensorBasis)
    assert isinstance(j.model_selection, ModelSelection)
    assert d["model_selection"] == j.model_selection.to_dict()
    assert d["sensor_basis"] == j.sensor.to_dict()
    og = j.opening_g
    assert (d["opening_g"], d["model_opening_g"], d["opening_g_basis"]) == (
        og.g,
        og.model_g,
        og.basis,
    )
    # the IMU opening g is the 0.25 s low-pass peak less its sampling bias (issue 30 item 5; the
    # raw main peak, 1 g included, was it before and is raw_g now)
    assert og.basis == "imu_lowpass_0.25s" and og.raw_g == j.peaks.imu_main_peak_g
    assert og.g == og.estimate_g - og.sampling.bias_g
    # every Peaks attribute that is a key of the jump's JSON has its value there
    shared = [k for k in j.peaks.to_dict() if k in d]
    assert len(shared) == 9
    for k in shared:
        assert d[k] == getattr(j.peaks, k), k
    # the measured main peak on the IMU basis is the smoothed IMU |f| less 1 g
    assert j.a_max_g_measured == pytest.approx(j.peaks.imu_main_peak_g_smoothed - 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fs2.to_dict()  # the report reads no deprecated name


def test_series_is_jump_series(fs2):
    j = fs2.jump
    a, b = j.series(), jump.jump_series(j)
    assert a.keys() == b.keys() and np.array_equal(a["f_model"], b["f_model"])


def test_fs1_opening_g_is_on_the_gnss_basis():
    from chute.flysight.report import analyse_flysight

    j = analyse_flysight(FS1, weight="190 lbf").jump
    og = j.opening_g
    assert j.imu is None and j.sensor is None
    assert og.basis == "gnss_specific_force" and (og.gnss_g, og.gnss_model_g) == (
        og.g, og.model_g
    )  # fmt: skip
    assert og.to_dict() == {
        "g": og.g, "utc_s": og.utc_s, "model_g": og.model_g, "basis": og.basis,
        "gnss_g": og.g, "gnss_model_g": og.model_g, "raw_g": og.raw_g, "sd_g": og.sd_g,
        "sampling": None, "estimate_g": og.estimate_g,
    }  # fmt: skip
    assert math.isnan(og.raw_g) and math.isnan(og.sd_g) and math.isnan(og.estimate_g)


# issue 30: a description of the main peak, or an honest "not described" ---------------------


def _write_synthetic(
    tmp_path: Path,
    seed: int,
    canopy_seed: int,
    main_peak_factor: float = 1.0,
    imu_rate: float | None = None,
):
    """Write the real-like synthetic jump ``seed`` (canopy of ``canopy_seed``, as ``chute synth
    --population real --same-canopy --seed canopy_seed``) to ``tmp_path``; its IMU |f| from the
    true start of slider descent to 0.8 s after it times ``main_peak_factor``. Returns its
    config (the truth)."""
    from chute.flysight.synth.config import random_config
    from chute.flysight.synth.generate import generate_jump
    from chute.io.flysight_write import write_fs2_sensor, write_fs2_track

    cfg = random_config(seed, None, canopy_seed, "real")
    if imu_rate is not None:
        cfg = dataclasses.replace(cfg, imu_rate=imu_rate)
    jmp = generate_jump(cfg)
    imu = dict(jmp.imu)
    c = jmp.truth.config
    t_utc = imu["t_sensor"] * (1.0 + c["clock_drift_ppm"] * 1e-6) + c["clock_offset"]
    t_sd = jmp.truth.t_slider_descent
    main = (t_utc >= t_sd) & (t_utc <= t_sd + 0.8)
    for ax in ("ax", "ay", "az"):
        imu[ax] = np.where(main, imu[ax] * main_peak_factor, imu[ax])
    write_fs2_track(tmp_path / "TRACK.CSV", jmp.gnss, "flysight")
    write_fs2_sensor(tmp_path / "SENSOR.CSV", imu, jmp.time_rows, "flysight")
    return cfg


def test_a_fit_run_to_k_bound_is_refitted_to_the_main_peak_and_recovers_the_true_k(tmp_path):
    from chute.flysight.report import analyse_flysight

    # jump_024 of `chute synth --flysight DIR --n 30 --seed 20100 --population real
    # --same-canopy` (the first such jump, in seed order, of issue 30's measured populations
    # 20000-20700 whose fit is plausible): its full fit ends at K's upper bound, K and t_ep
    # trading off against the measured timings
    cfg = _write_synthetic(tmp_path, 20124, 20100, imu_rate=13.0)  # as --imu-rate "13 Hz"
    rep = analyse_flysight(
        tmp_path / "TRACK.CSV", tmp_path / "SENSOR.CSV", weight="190 lbf", area="150 ft^2"
    )
    d, desc = rep.to_dict(), rep.jump.description
    lo, hi = desc.k_range
    assert desc.k_full_fit == pytest.approx(hi, rel=1e-3)  # the full fit still runs to the bound
    assert d["described"] and d["described_by"] == "stage_held_k_to_main_peak"
    assert d["not_described"] is None and d["usable_for_prediction"] == d["plausible"]
    assert d["at_bound"] == [] and lo < d["k"] < hi and d["k_sd"] > 0
    # recovery of the known K within x/÷ 2: of the ten jumps of those eight populations whose
    # full fit ran to the bound, the stage-held K was within x/÷ 2 of the truth on five
    assert 0.5 < d["k"] / cfg.k < 2.0
    # the main peak reproduced within +/- 20 % on the opening g's basis (the description's test)
    assert abs(d["model_opening_g"] / d["opening_g"] - 1.0) <= jump.DESCRIBED_WITHIN
    # the model's instantaneous peak is the same peak (1 g off), not one 2-3x apart
    assert d["a_max_g_model"] == pytest.approx(d["model_opening_g"] - 1.0, rel=0.3)


def test_a_main_peak_no_physical_k_reproduces_is_not_described(tmp_path):
    from chute.cli.flysight import _row
    from chute.flysight.report import analyse_flysight

    # the same jump with its main peak raised 4x (~14 g, from 3.5 g): the IPM's slider descent
    # from the measured v0 reaches ~7 g at K's physical upper bound (the catalog's x 10)
    _write_synthetic(tmp_path, 102, 100, main_peak_factor=4.0)
    rep = analyse_flysight(tmp_path / "TRACK.CSV", tmp_path / "SENSOR.CSV")
    d = rep.to_dict()
    assert d["opening_g"] > 10.0
    assert d["described"] is False and d["described_by"] == "none"
    assert d["usable_for_prediction"] is False
    assert d["not_described"].startswith("slider descent") and "harder" in d["not_described"]
    assert abs(d["model_opening_g"] / d["opening_g"] - 1.0) > jump.DESCRIBED_WITHIN
    text = _row(d)
    # the text says so and prints no fitted K (its "t_ep, v0, K, R_p" line) nor model peak
    assert "NOT DESCRIBED" in text and "R_p" not in text and "(model " not in text


@pytest.mark.slow  # 30 jumps generated and fitted: ~15 s
def test_real_like_jumps_are_described_with_k_inside_its_range():
    from chute.flysight.fit import FixedInputs
    from chute.flysight.synth.config import random_config
    from chute.flysight.synth.generate import generate_jump
    from chute.flysight.synth.records import jump_records

    # issue 30's done-when on real-like jumps with an IMU: described or plausible on >= 90 %, no
    # reported K at a bound, median |model_opening_g / opening_g - 1| <= 15 %. Seeds 4000-4029
    # (free falls and hop-and-pops) were not used to build the refit; the fit is given the true
    # weight and density and the catalog's Sigma0, Sigma_f (20, 300 ft^2), as a jumper would
    ft2 = 0.09290304
    rows = []
    for seed in range(4000, 4030):
        cfg = random_config(seed, population="real")
        jmp = generate_jump(cfg)
        track, imu = jump_records(jmp, before=20.0)
        fixed = FixedInputs(cfg.weight, jmp.truth.density, 20 * ft2, 300 * ft2)
        a = jump.analyse_jump(track, fixed, imu, compare_models="none", canopy_label="Sabre 150")
        rows.append((cfg, a))
    desc = [a.description for _, a in rows]
    assert np.mean([d.described for d in desc]) >= 0.9
    assert not any("k" in a.fit.at_bound for _, a in rows if a.description.described)
    err = [a.opening_g.model_g / a.opening_g.g - 1.0 for _, a in rows]
    assert np.median(np.abs(err)) <= 0.15
    # K recovered within x/÷ 3 on most jumps (the real-like generator's slider descent is not
    # exactly the IPM's). With issue 30's generator (release speed, slider regulation): on its
    # eight measured populations of 30 (scripts/round3_figures.py) 70 % of the described jumps
    # at 13 Hz, 77 % at 416 Hz, K/K_true median 0.51 and 0.68 (biased low); on these 30 seeds
    # 21, 70 %: a regression guard, set from that measurement (before the generator changed:
    # 82-95 %)
    ratio = np.array([a.fit.k / cfg.k for cfg, a in rows])
    assert np.mean(np.abs(np.log(ratio)) < np.log(3.0)) >= 0.65, np.sort(ratio)
