"""K fit on a reference jump and predictions: recovery of synthetic truth, criterion, CLI."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from chute.riser.fit import fit_reference, predict_jump
from chute.riser.fit_model import Configuration
from chute.riser.match import estimate_line_frequency, line_filter
from chute.riser.stages import detect_stages
from chute.riser.synth import SynthConfig, _spring_response, synthesize, to_record
from chute.signal import integrated_autocorrelation_time


@pytest.fixture(scope="module")
def base(reference_deployment):
    return dict(reference_deployment)


@pytest.fixture(scope="module")
def cfg(base):
    return Configuration(**base)


def test_autocorrelation_time():
    rng = np.random.default_rng(0)
    assert integrated_autocorrelation_time(rng.normal(size=20000)) == pytest.approx(1.0, abs=0.1)
    # AR(1) with phi: tau_int = (1 + phi) / (1 - phi) = 19 for phi = 0.9
    from scipy.signal import lfilter

    x = lfilter([1.0], [1.0, -0.9], rng.normal(size=200000))
    assert integrated_autocorrelation_time(x) == pytest.approx(19.0, rel=0.15)


def test_line_filter_matches_exact_response():
    """Bilinear-discretised line filter (fit) vs scipy lsim (synth) on a smooth pulse."""
    t = np.arange(0, 2, 1e-3)
    f = 1000 + 3000 * np.exp(-(((t - 1) / 0.15) ** 2))
    a = line_filter(t, f, 6.0, 0.3)
    b = _spring_response(t, f - f[0], 6.0, 0.3) + f[0]
    assert np.abs(a - b).max() < 2e-3 * 3000


def test_exact_recovery_without_line_dynamics(base, cfg):
    """Noise-free, fluctuation-free, stiff lines: the pipeline returns K and v0 to 0.5 %."""
    for k, t_ep in ((0.04, 0.8), (0.16, 1.6)):
        jump = synthesize(
            SynthConfig(**base, k=k, t_ep=t_ep, noise=0.0, drag_fluctuation=0.0, f_n=60.0, zeta=0.7)
        )
        ref = fit_reference(to_record(jump), cfg, line_frequency=None)
        assert ref.k == pytest.approx(k, rel=5e-3)
        assert ref.comparison.v0_m_s == pytest.approx(jump.truth["v0_m_s"], rel=1e-3)


def test_line_dynamics_bias_and_its_correction(base, cfg):
    """4 Hz lines lag the drag (-F''/w^2): ignoring them biases K high; modelling them does not."""
    jump = synthesize(
        SynthConfig(**base, k=0.0786, t_ep=1.18, noise=0.0, drag_fluctuation=0.0, f_n=4.0, zeta=0.3)
    )
    naive = fit_reference(to_record(jump), cfg, line_frequency=None)
    known = fit_reference(to_record(jump), cfg, line_frequency=4.0, line_zeta=0.3)
    assert naive.k / 0.0786 - 1 > 0.04
    assert known.k == pytest.approx(0.0786, rel=0.01)


def test_line_frequency_estimate(base):
    for i, f_n in enumerate((4.0, 6.0, 8.0)):
        jump = synthesize(SynthConfig(**base, k=0.0786, t_ep=1.18, f_n=f_n, seed=10 + i))
        st = detect_stages(jump.t, jump.force)
        est = estimate_line_frequency(jump.t, jump.force, st.trend, st.t_snatch, st.t_end)
        assert est == pytest.approx(f_n, rel=0.15)


# (K, t_ep, noise [N], rate [Hz], f_n [Hz]): a grid of 10 synthetic reference jumps
ROUND_TRIP = [
    (0.04, 0.8, 20.0, 1000.0, 6.0),
    (0.04, 1.6, 60.0, 200.0, 4.0),
    (0.0786, 1.18, 20.0, 1000.0, 6.0),
    (0.0786, 0.9, 5.0, 5000.0, 8.0),
    (0.0786, 1.5, 60.0, 1000.0, 5.0),
    (0.0786, 1.18, 20.0, 200.0, 7.0),
    (0.12, 1.0, 20.0, 1000.0, 4.0),
    (0.16, 0.8, 5.0, 200.0, 6.0),
    (0.16, 1.6, 20.0, 1000.0, 8.0),
    (0.16, 1.2, 60.0, 5000.0, 5.0),
]


@pytest.mark.slow
def test_round_trip_recovers_k_and_v0(base, cfg):
    """The issue's requirement: K within 5 % and v0 within 2 % on synthetic jumps."""
    errs = []
    for i, (k, t_ep, noise, rate, f_n) in enumerate(ROUND_TRIP):
        jump = synthesize(
            SynthConfig(**base, k=k, t_ep=t_ep, noise=noise, rate=rate, f_n=f_n, seed=20 + i)
        )
        ref = fit_reference(to_record(jump), cfg)
        err = ref.k / k - 1
        errs.append(err)
        assert abs(err) < 0.05, (k, t_ep, noise, rate, f_n, err)
        assert ref.comparison.v0_m_s == pytest.approx(jump.truth["v0_m_s"], rel=0.02)
        assert ref.comparison.metrics.good_match
        # the autocorrelation-corrected stderr is larger than the naive one and covers the error
        assert ref.k_stderr > ref.k_stderr_naive
        assert abs(ref.k - k) < 3 * ref.k_stderr
    assert abs(np.mean(errs)) < 0.02  # no systematic bias over the grid


def test_fit_sigma0_too(base, cfg):
    jump = synthesize(SynthConfig(**base, k=0.0786, t_ep=1.18, seed=31))
    start = dataclasses.replace(cfg, sigma0=1.25 * base["sigma0"])
    ref = fit_reference(to_record(jump), start, fit_sigma0=True)
    assert ref.sigma0_m2 == pytest.approx(base["sigma0"], rel=0.1)
    assert ref.k == pytest.approx(0.0786, rel=0.1)
    assert math.isfinite(ref.sigma0_stderr_m2)


@pytest.fixture(scope="module")
def configuration(base, cfg):
    """A reference jump and six other jumps of one configuration (same K), different t_ep."""
    k = 0.0786
    ref_jump = synthesize(SynthConfig(**base, k=k, t_ep=1.18, seed=100))
    ref = fit_reference(to_record(ref_jump, "ref"), cfg)
    others = [
        synthesize(SynthConfig(**base, k=k, t_ep=t_ep, seed=s, f_n=fn))
        for t_ep, s, fn in (
            (0.7, 1, 4.0),
            (0.9, 2, 6.0),
            (1.0, 3, 8.0),
            (1.3, 4, 5.0),
            (1.5, 5, 7.0),
            (1.8, 6, 6.0),
        )
    ]
    return ref, others


def test_predictions_match_truth_and_reject_wrong_k(configuration, cfg):
    """Criterion calibration: every jump of the configuration matches with the fitted K; the
    same jumps with K off by 2x (either way) do not."""
    ref, others = configuration
    for i, jump in enumerate(others):
        rec = to_record(jump, f"j{i}")
        good = predict_jump(rec, cfg, ref)
        assert good.metrics.good_match, good.metrics.notes
        assert good.v0_m_s == pytest.approx(jump.truth["v0_m_s"], rel=0.02)
        for factor in (2.0, 0.5):
            bad = predict_jump(rec, cfg, dataclasses.replace(ref, k=factor * ref.k))
            assert not bad.metrics.good_match


def test_json_keys(configuration, cfg):
    ref, others = configuration
    d = ref.to_dict()
    for key in (
        "file",
        "t_ep_s",
        "v0_m_s",
        "a_max_g_measured",
        "a_max_g_model",
        "t_max_s_measured",
        "t_max_s_model",
        "good_match",
        "k",
        "k_stderr",
    ):
        assert key in d
    p = predict_jump(to_record(others[1], "j"), cfg, ref).to_dict()
    assert "k" not in p and p["file"] == "j"
    json.dumps(d)


def test_cli_synth_fit_predict_plot(tmp_path, capsys):
    from chute.cli.main import main

    ref, j1 = tmp_path / "ref.csv", tmp_path / "j1.csv"
    assert main(["synth", str(ref), "--seed", "1", "--json"]) == 0
    truth = json.loads(capsys.readouterr().out)
    assert (tmp_path / "ref.truth.json").exists()
    assert (
        main(
            [
                "synth",
                str(j1),
                "--t-ep",
                "0.9 s",
                "--seed",
                "2",
                "--units",
                "N",
                "--rate",
                "500 Hz",
                "--hand-switch",
            ]
        )
        == 0
    )
    capsys.readouterr()
    plot = tmp_path / "fit.png"
    assert (
        main(
            [
                "fit",
                str(ref),
                "--predict",
                str(j1),
                "--json",
                "--plot",
                str(plot),
                "--stage-source",
                "peak",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["reference"]["k"] == pytest.approx(truth["k"], rel=0.05)
    assert out["reference"]["v0_m_s"] == pytest.approx(truth["v0_m_s"], rel=0.02)
    assert len(out["predictions"]) == 1 and out["predictions"][0]["good_match"]
    assert plot.stat().st_size > 10000
    assert main(["fit", str(ref), "--weight", "205 lbf"]) == 0
    assert "K =" in capsys.readouterr().out


def test_cli_errors(tmp_path, capsys):
    from chute.cli.main import main

    bad = tmp_path / "bad.csv"
    bad.write_text("time [s],F [parsecs per fortnight]\n0,1\n1,2\n2,3\n")
    assert main(["fit", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert main(["fit", str(tmp_path / "missing.csv")]) == 2
    assert main(["fit", str(bad), "--t-ep", "1 s"]) == 2
    assert main(["synth", str(tmp_path / "x.csv"), "--rate", "1000"]) == 2
    assert main(["synth", str(tmp_path / "x.csv"), "--weight", "200"]) == 2


def test_fit_settings_record():
    """FitSettings: fields and defaults, to_dict, parse of the api's keywords (units read)."""
    from chute.riser.fit import FitSettings

    s = FitSettings()
    assert (s.fit_t_ep, s.fit_sigma0, s.stage_source, s.line_frequency_hz) == (
        True,
        False,
        "auto",
        "auto",
    )
    assert FitSettings(False, True, "peak", 6.0).to_dict() == {
        "fit_t_ep": False,
        "fit_sigma0": True,
        "stage_source": "peak",
        "line_frequency_hz": 6.0,
    }
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.fit_t_ep = False  # type: ignore[misc]
    assert FitSettings.parse(line_frequency="0.006 kHz").line_frequency_hz == pytest.approx(6.0)
    assert FitSettings.parse(line_frequency="none").line_frequency_hz is None
    assert FitSettings.parse(line_frequency="auto", stage_source="switch") == FitSettings(
        stage_source="switch"
    )


def test_fit_jumps_takes_the_record_and_the_old_keywords(base, tmp_path):
    from chute.riser.fit import FitSettings, fit_jumps
    from chute.riser.synth import write_synthetic

    path, _ = write_synthetic(
        synthesize(SynthConfig(**base, k=0.0786, t_ep=1.18, seed=100)), tmp_path / "ref.csv"
    )
    settings = FitSettings(fit_t_ep=False, line_frequency_hz=None)
    new = fit_jumps(str(path), scenario={}, fit_settings=settings)
    # t_ep not fitted: the detected one is kept, no offset to carry to the predictions
    assert new.reference.t_ep_offset_s == 0.0
    with pytest.warns(DeprecationWarning, match="fit_t_ep, line_frequency") as rec:
        old = fit_jumps(str(path), scenario={}, fit_t_ep=False, line_frequency="none")
    assert rec[0].filename == __file__
    assert old.to_dict() == new.to_dict()
    with pytest.raises(TypeError, match="fit_tep"):
        fit_jumps(str(path), scenario={}, fit_tep=False)


def test_fit_settings_old_keywords_over_a_record(base, tmp_path, monkeypatch):
    """The deprecated keywords of fit_whole_opening reach the fit, read (a quantity in Hz) and
    applied over the record given."""
    import chute.riser.fit_sequence as fs_mod
    from chute.riser.fit import FitSettings, fit_whole_opening
    from chute.riser.synth import write_synthetic

    seen = {}

    def fake_fit_sequence(record, base, **kw):
        seen.update(kw)
        raise RuntimeError("stop")

    monkeypatch.setattr(fs_mod, "fit_sequence", fake_fit_sequence)
    path, _ = write_synthetic(
        synthesize(SynthConfig(**base, k=0.0786, t_ep=1.18, seed=100)), tmp_path / "ref.csv"
    )
    with pytest.warns(DeprecationWarning, match="line_frequency, stage_source"):
        with pytest.raises(RuntimeError, match="stop"):
            fit_whole_opening(
                str(path),
                scenario={},
                sequence={},
                fit_settings=FitSettings(fit_sigma0=True),
                stage_source="peak",
                line_frequency="0.005 kHz",
            )
    assert seen["fit_t_ep"] is True and seen["fit_sigma0"] is True
    assert seen["source"] == "peak"
    assert seen["line_frequency"] == pytest.approx(5.0)
