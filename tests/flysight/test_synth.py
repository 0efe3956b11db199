"""Real-opening FlySight analysis tested on seeded synthetic FlySight 2 jumps with real-log
artefacts (chute.flysight.synth.generate), against the generator's truth, and the workflow's
interfaces (JSON keys, labels, population mode, bad input)."""

import json
import math

import numpy as np
import pytest

from chute.cli.main import main
from chute.errors import InputError
from chute.flysight.detect import detect_opening
from chute.flysight.imu import imu_gnss_lag, imu_peak_g
from chute.flysight.synth.accuracy import detection_accuracy, fit_accuracy
from chute.flysight.synth.config import random_config
from chute.flysight.synth.generate import generate_jump
from chute.flysight.synth.write import write_synthetic_flysight
from chute.io.flysight import read_sensor, read_track
from chute.io.flysight_write import write_fs2_sensor, write_fs2_track


def _files(tmp_path, seed, kind=None):
    jump = generate_jump(random_config(seed, kind))
    write_fs2_track(tmp_path / "TRACK.CSV", jump.gnss)
    write_fs2_sensor(tmp_path / "SENSOR.CSV", jump.imu, jump.time_rows)
    return jump, tmp_path / "TRACK.CSV", tmp_path / "SENSOR.CSV"


def test_generator_is_reproducible_from_its_seed():
    a, b = generate_jump(random_config(7)), generate_jump(random_config(7))
    c = generate_jump(random_config(8))
    np.testing.assert_array_equal(a.gnss["vel_d"], b.gnss["vel_d"])
    np.testing.assert_array_equal(a.imu["ax"], b.imu["ax"])
    assert a.truth == b.truth
    assert a.truth.t_line_stretch != c.truth.t_line_stretch


def test_reader_skips_malformed_rows_and_rejects_the_outlying_time_row(tmp_path):
    # The generator writes n_malformed '...:SS.-002Z' timestamps and one $TIME row ~1 s off;
    # the clock line through the others recovers the generator's drift: the 1 ms rounding of the
    # written sensor times over a ~100 s log leaves ~1 ppm of standard error (the outlier left
    # in the fit gave ~70 ppm on this kind of log).
    jump, track_path, sensor_path = _files(tmp_path, 3)
    cfg = jump.truth.config
    track = read_track(track_path)
    imu = read_sensor(sensor_path)
    assert sum("malformed" in s.reason for s in track.skipped) == cfg["n_malformed"]
    assert imu.n_time_rows == jump.time_rows["tow"].size - 1
    assert any("outlier" in s.reason for s in imu.skipped)
    assert abs(imu.clock_drift_ppm - cfg["clock_drift_ppm"]) < 5.0
    assert imu.clock_residual_max < 0.01  # the file's 1 ms timestamp rounding, not 1 s


def test_unknown_flysight_format_version_is_refused(tmp_path):
    _, track_path, _ = _files(tmp_path, 1)
    text = track_path.read_text().replace("$FLYS,1", "$FLYS,99", 1)
    bad = tmp_path / "v99.CSV"
    bad.write_text(text)
    with pytest.raises(InputError, match="format version '99'"):
        read_track(bad)


@pytest.mark.parametrize("kind", ["free_fall", "hop_and_pop"])
def test_detection_on_one_jump_of_each_kind(tmp_path, kind):
    # Free fall and hop-and-pop both detected (the old detector refused every hop-and-pop:
    # "velD never > 35 m/s"); the start-up rows are filtered, not taken for an opening.
    jump, track_path, sensor_path = _files(tmp_path, 21, kind)
    op = detect_opening(read_track(track_path), imu=read_sensor(sensor_path))
    tr = jump.truth
    assert op.kind == kind
    assert op.n_filtered >= 1
    assert op.t_exit < op.t_deploy < op.t_peak < op.t_end
    assert abs(op.t_deploy - tr.t_line_stretch) < 0.3
    assert abs(op.v_ff - tr.v_ff) < 1.5


def test_lag_on_the_search_limit_is_not_determined(tmp_path):
    # An IMU put 5 s off the GNSS clock: the correlation peak lies beyond the +/- 1 s search,
    # so the lag is "not determined" (nan), not the search limit reported as a value.
    _, track_path, sensor_path = _files(tmp_path, 4, "free_fall")
    track, imu = read_track(track_path), read_sensor(sensor_path)
    op = detect_opening(track, imu=imu)
    # the true lag is the GNSS receiver's filter delay (0.05-0.2 s in the generator): IMU first
    assert -0.25 < imu_gnss_lag(track, imu, op) < 0.0
    from dataclasses import replace

    shifted = replace(imu, t=imu.t + 5.0)
    assert math.isnan(imu_gnss_lag(track, shifted, op))


@pytest.mark.slow
def test_detection_error_distributions_on_200_seeded_jumps():
    # 200 seeded jumps (about 60 % free fall, 40 % hop-and-pop) with every artefact of the
    # generator, from seeds never used while developing the detection. Measured on them: the
    # deployment within 0.3 s on 96.0 %, v_ff within 1.5 m/s on 97.5 %, the IMU peak within 0.1 g
    # on 99.5 % (benchmarks/bench_flysight_detection.py: 96.7 %, 98.0 %, 100 % on 300 others).
    # The floors are the 95 % less about 1.5 binomial standard errors for 200 jumps.
    acc = detection_accuracy(range(200_000, 200_200))  # seeds never used while developing
    a = acc["all"]
    assert acc["n_failed"] <= 2
    assert a["deployment_within_0.3_s"] >= 0.93
    assert a["v_ff_within_1.5_m_s"] >= 0.93
    assert a["imu_peak_within_0.1_g"] >= 0.97
    assert a["kind_correct"] >= 0.97
    assert a["deployment_error_s"]["median_abs"] < 0.1  # measured 0.05-0.07 s
    # 1 ms rounding of the written clock rows: 1-5 ppm standard error on 40-120 s logs (a
    # 1 s outlier left in the clock fit gives 30-60 ppm, and a timing error of 1 s at its row)
    assert a["clock_drift_error_ppm"]["max_abs"] < 30.0
    # hop-and-pops: the IMU onset improves on the GNSS alone (their early pressurization is weak)
    hp = acc["hop_and_pop"]
    assert hp["deployment_within_0.3_s"] > hp["deployment_within_0.3_s_gnss_only"] + 0.1


@pytest.mark.slow
def test_same_jump_fit_reproduces_the_main_peak():
    # The aim: the same-jump fit reproduces the measured main peak within 20 % (median).
    # Sigma0, Sigma_f and W are the generator's; the model lacks the snatch spike, the drag dip
    # and the surge to glide that the synthetic jumps carry.
    acc = fit_accuracy(range(200_000, 200_016))
    assert acc["n_failed"] == 0
    assert acc["main_peak_abs_error_median"] < 0.2
    assert acc["main_peak_within_20pct"] >= 0.75


def test_single_jump_json_keys_and_labels(tmp_path, capsys):
    _, track_path, sensor_path = _files(tmp_path, 5)
    argv = ["flysight", str(track_path), "--sensor", str(sensor_path), "--json"]
    rc = main([*argv, "--weight", "190 lbf", "--sigma0", "16 ft^2", "--sigma-f", "300 ft^2"])
    assert rc == 0
    cap = capsys.readouterr()
    d = json.loads(cap.out)
    assert d["kind"] in ("free_fall", "hop_and_pop")
    assert d["imu_peak_g"] > 1.0
    assert d["canopy"] == "custom" and d["defaults_used"] == []
    assert "defaults used" not in cap.err
    assert set(d["human"]) >= {"peak_g", "dri", "opening_time_s", "altitude_loss_m"}
    # --area alone works (it used to fail with "give sigma_f or area, not both")
    assert main([*argv, "--area", "150 ft^2"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["inputs"]["sigma_f_m2"] == pytest.approx(2.5 * 150 * 0.09290304)
    # --area is the planform area S: the Sabre 150 resized by the size laws (the same resolver
    # and sources text as every command; Sigma0 = 20 ft^2 x 150/150)
    assert d["sources"]["sigma0"].startswith("scaled from Sabre 150 by sigma = 1:")
    assert d["inputs"]["sigma0_m2"] == pytest.approx(20 * 0.09290304)
    # without SENSOR.CSV (a track alone in its folder: none beside it to pick up): no IMU peak
    # (null), GNSS basis
    alone = tmp_path / "alone"
    alone.mkdir()
    (alone / "TRACK.CSV").write_bytes(track_path.read_bytes())
    assert main(["flysight", str(alone / "TRACK.CSV"), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["imu_peak_g"] is None and d["fitted_to"] == "GNSS speed"
    assert d["canopy"] == "Sabre 150" and "weight" in d["defaults_used"]


@pytest.mark.slow
def test_population_mode_with_reference(tmp_path, capsys):
    write_synthetic_flysight(tmp_path / "jumps", 40, n=3)
    (tmp_path / "jumps" / "broken").mkdir()
    (tmp_path / "jumps" / "broken" / "TRACK.CSV").write_text("not a flysight file\n")
    ref = tmp_path / "jumps" / "jump_000" / "TRACK.CSV"
    argv = ["flysight", str(tmp_path / "jumps"), "--json", "--workers", "2"]
    assert main([*argv, "--reference", str(ref), "--weight", "190 lbf", "--area", "120 ft^2"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["jumps"]) == 4
    errors = [j for j in d["jumps"] if "error" in j]
    assert len(errors) == 1 and "broken" in errors[0]["file"]
    assert d["summary"]["n_analysed"] == 3 and d["summary"]["n_errors"] == 1
    assert sum(d["summary"]["kinds"].values()) == 3
    assert len(d["predictions"]) == 2
    for p in d["predictions"]:
        assert {"file", "a_max_g_model", "a_max_g_measured"} <= set(p)
    for name in ("model", "baseline_mean_of_others", "baseline_v_ff_squared"):
        assert d["skill"][name]["n"] == 2
    assert isinstance(d["skill"]["beats_both_baselines"], bool)


def test_bad_inputs_are_one_line_errors(tmp_path, capsys):
    _, track_path, _ = _files(tmp_path, 2)
    for extra, field in (
        (["--k", "-1"], "--k"),
        (["--half-width", "5 s"], "--half-width"),
        (["--workers", "0"], "--workers"),
        (["--area", "150 ft^2", "--sigma-f", "2 m^2"], "--area"),
        (["--cd0", "0.1"], "--cd0"),
        (["--plot", str(tmp_path / "x.xyz")], "--plot"),
    ):
        assert main(["flysight", str(track_path), *extra]) == 2, extra
        err = capsys.readouterr().err
        assert field in err and "Traceback" not in err and err.count("\n") == 1, err
    assert main(["synth", "--flysight", str(tmp_path / "s"), "--n", "0"]) == 2
    assert "--n" in capsys.readouterr().err


def test_imu_peak_is_the_raw_sensor_maximum(tmp_path):
    jump, track_path, sensor_path = _files(tmp_path, 9)
    imu = read_sensor(sensor_path)
    op = detect_opening(read_track(track_path), imu=imu)
    sel = (imu.t >= op.t_deploy - 0.5) & (imu.t <= op.t_end)
    assert imu_peak_g(imu, op) == np.max(np.sqrt(imu.ax**2 + imu.ay**2 + imu.az**2)[sel])
    assert imu_peak_g(imu, op) == pytest.approx(jump.truth.imu_peak_g, abs=0.1)


@pytest.mark.slow
def test_sequence_model_fit_on_the_shared_fs2_sample(capsys):
    # chute flysight --model sequence: the whole-opening model (elastic lines, snatch) fitted to
    # the GNSS speed and the IMU |f|. Independent check: the shared sample's line-stretch spike
    # (6.6 g raw, 19:26:01.648) is reproduced as a spike by the model (the two-stage IPM has
    # none), and its main peak within 20 %.
    from pathlib import Path

    data = Path(__file__).parents[1] / "data" / "flysight" / "ssscoring-fs2"
    argv = ["flysight", str(data / "TRACK.CSV"), "--sensor", str(data / "SENSOR.CSV"), "--json"]
    argv += ["--weight", "190 lbf", "--area", "120 ft^2", "--model", "sequence"]
    assert main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["model"] == "sequence"
    assert d["model_line_stretch_peak_g"] > d["model_main_peak_g_smoothed"]
    assert abs(d["main_peak_error"]) < 0.2
    assert d["line_stretch_utc"].startswith("2024-09-17T19:26:01.")
    assert main([*argv[:-2], "--line-frequency", "6 Hz"]) == 2  # sequence option with ipm
    assert "--line-frequency" in capsys.readouterr().err


@pytest.mark.slow
def test_prediction_skill_on_one_synthetic_canopy(tmp_path, capsys):
    # Six populations of 16 seeded jumps, each of one jumper on one canopy (same W, Sigma0,
    # Sigma_f, K; own v_ff, t_ep, kind and artefacts): the paper's workflow (K and the drag
    # areas from a reference, each jump's own v0) must beat "the mean of the other jumps" and
    # the v_ff^2 scaling of the reference's peak over the populations (median of their median
    # |error|), and beat the mean on most of them. One reference carries its own fit's errors,
    # so one population alone says little. The reference is --reference auto (issue 30): the
    # reference before, jump_001, is not described on seed 100 (its K below the physical range
    # the refit searches; this population's K runs down to 0.005, 1/16 of the Sabre's).
    # Measured: the six, 0.18 g against 0.40 g and 0.31 g, beating the mean on 6 (seed 100
    # alone 0.31 g against 0.34 g and 0.19 g).
    errs = []
    for seed in range(100, 106):
        pop = tmp_path / f"pop{seed}"
        truths = write_synthetic_flysight(pop, seed, n=16, same_canopy=True)
        c = truths[0]["config"]
        argv = ["flysight", str(pop), "--json", "--weight", f"{c['weight']!r} N"]
        argv += ["--sigma0", f"{c['sigma0']!r} m^2", "--sigma-f", f"{c['sigma_f']!r} m^2"]
        argv += ["--reference", "auto"]
        assert main(argv) == 0
        sk = json.loads(capsys.readouterr().out)["skill"]
        assert sk["model"]["n"] == 15 and sk["n_imu_basis"] == 15
        assert sk["opening_g"]["n"] == 15
        assert sk["opening_g"]["opening_g_basis"] == "imu_lowpass_0.25s"  # issue 30 item 5
        errs.append(
            [
                sk[k]["median_abs_error_g"]
                for k in ("model", "baseline_mean_of_others", "baseline_v_ff_squared")
            ]
        )
    model, mean, vff2 = np.median(errs, axis=0)
    assert model < mean and model < vff2, errs
    assert sum(e[0] < e[1] for e in errs) >= 4, errs


def test_same_seed_is_the_same_jump_at_13_and_416_hz():
    # issue 30 item 7: the IMU rate changes only the sampling, not the physical jump
    from dataclasses import replace

    cfg = random_config(5003, "free_fall", canopy_seed=5000, population="real")
    a, b = generate_jump(cfg), generate_jump(replace(cfg, imu_rate=416.0))
    for key in a.gnss:
        np.testing.assert_array_equal(a.gnss[key], b.gnss[key], err_msg=key)
    for key in a.time_rows:
        np.testing.assert_array_equal(a.time_rows[key], b.time_rows[key], err_msg=key)
    for name in ("v0", "v_ff", "t_line_stretch", "t_slider_descent", "t_full", "density"):
        assert getattr(a.truth, name) == getattr(b.truth, name), name
    for name in ("k", "t_ep", "weight", "sigma0", "sigma_f", "vib_rel", "vib_freq"):
        assert a.truth.config[name] == b.truth.config[name], name
    assert a.truth.imu_rate_hz == pytest.approx(13.0, abs=0.01) and b.truth.imu_rate_hz == 416.0
    # ~416 samples a second on the sensor clock, ~32 times the 13 Hz log's
    t = b.imu["t_sensor"]
    assert (t.size - 1) / (t[-1] - t[0]) == pytest.approx(416.0, rel=0.01)
    assert np.all(np.diff(t) > 0.0)
    assert b.imu["ax"].size / a.imu["ax"].size == pytest.approx(416.0 / 13.0, rel=0.01)
    # the same vibrating jump: both logs read the same |f| where both sample it (the 416 Hz
    # samples nearest the 13 Hz ones, 1.2 ms apart at most), within their noise
    fa = np.sqrt(a.imu["ax"] ** 2 + a.imu["ay"] ** 2 + a.imu["az"] ** 2)
    fb = np.sqrt(b.imu["ax"] ** 2 + b.imu["ay"] ** 2 + b.imu["az"] ** 2)
    i = np.clip(np.searchsorted(b.imu["t_sensor"], a.imu["t_sensor"]), 0, fb.size - 1)
    near = np.abs(b.imu["t_sensor"][i] - a.imu["t_sensor"]) < 0.0012
    noise = cfg.imu_noise * math.sqrt(2.0)
    assert near.sum() > 0.2 * fa.size
    assert np.median(np.abs(fa[near] - fb[i[near]])) < 2.0 * noise


def test_imu_rate_through_the_cli_and_its_limits(tmp_path, capsys):
    out = tmp_path / "fs"
    argv = ["synth", "--flysight", str(out), "--seed", "4", "--kind", "hop_and_pop"]
    assert main([*argv, "--imu-rate", "104 Hz", "--json"]) == 0
    (truth,) = json.loads(capsys.readouterr().out)["jumps"]
    assert truth["imu_rate_hz"] == 104.0 and truth["config"]["imu_rate"] == 104.0
    imu = read_sensor(out / "SENSOR.CSV")
    n_per_s = (imu.t_sensor.size - 1) / (imu.t_sensor[-1] - imu.t_sensor[0])
    assert n_per_s == pytest.approx(104.0, rel=0.01)
    for bad in ("3 Hz", "5 kHz"):
        assert main([*argv, "--imu-rate", bad]) == 2
        err = capsys.readouterr().err
        assert "imu_rate" in err.replace("-", "_") and err.count("\n") == 1, err
    from chute import api

    with pytest.raises(InputError, match="imu_rate"):
        api.synth(output=str(tmp_path / "r.csv"), imu_rate="416 Hz")
