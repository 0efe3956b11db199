"""The FlySight IPM fit held to the measured stages, on seeded synthetic jumps whose truth is
known: recovery of K where the generator is the model's (the default population), and on the
"real-like" population (chute.flysight.synth.config.real_config, built to issue 21's statistics
of 49 real FlySight 2 free falls) the start of slider descent, v0 and the model's largest load in
slider descent.

Where the numbers come from: the truth is the generator's own configuration; the fit is given
the true weight and density (what a jumper knows). The default population's jumps follow the
model (constant Sigma0, the IPM to Sigma_f, given), so K itself is checked there. The real-like
generator's slider descent ends at 0.4-0.7 S (the canopy starts to fly) and its rises can be
faster than the IPM's, so its K is not the model's K (only reported); the fit is given the
catalog's Sigma_f (300 ft^2) there. Tolerances are ours. Seeds 4000-4029 were not used to build
the populations or to choose the fit's windows (seeds 2000-2019 and 3000-3019 were).
"""

import numpy as np
import pytest

from chute.flysight.fit import FixedInputs
from chute.flysight.jump import LATE_PEAK, analyse_jump
from chute.flysight.synth.config import random_config
from chute.flysight.synth.generate import generate_jump
from chute.flysight.synth.records import jump_records

pytestmark = pytest.mark.slow  # 60 jumps generated and fitted: ~20 s

SEEDS = range(4000, 4030)
FT2 = 0.09290304


def _fits(population: str):
    rows = []
    for seed in SEEDS:
        cfg = random_config(seed, "free_fall", population=population)
        jump = generate_jump(cfg)
        track, imu = jump_records(jump, before=20.0)
        if population == "default":
            fixed = FixedInputs(cfg.weight, jump.truth.density, cfg.sigma0, cfg.sigma_f)
        else:
            fixed = FixedInputs(cfg.weight, jump.truth.density, 20 * FT2, 300 * FT2)
        rows.append((cfg, jump.truth, analyse_jump(track, fixed, imu, compare_models="none")))
    return rows


@pytest.fixture(scope="module")
def default_fits():
    return _fits("default")


@pytest.fixture(scope="module")
def real_fits():
    return _fits("real")


def test_k_recovered_on_the_model_s_own_population(default_fits):
    ratio = np.array([a.fit.k / cfg.k for cfg, _, a in default_fits])
    assert 0.8 <= np.median(ratio) <= 1.25, np.sort(ratio)
    assert np.mean((ratio > 0.5) & (ratio < 2.0)) >= 0.8


def test_start_of_slider_descent_and_v0_recovered(default_fits, real_fits):
    for rows in (default_fits, [r for r in real_fits if r[2].stages.plateau_found]):
        t_ep_err = np.array([a.fit.t_ep - cfg.t_ep for cfg, _, a in rows])
        v0_err = np.array([a.fit.v0 - tr.v0 for _, tr, a in rows])
        assert len(rows) >= 10
        assert abs(np.median(t_ep_err)) < 0.3 and np.percentile(np.abs(t_ep_err), 80) < 0.5
        assert abs(np.median(v0_err)) < 2.0 and np.percentile(np.abs(v0_err), 80) < 4.0


def _late(rows):
    return [a for _, _, a in rows if a.stages.main_peak_after_line_stretch >= LATE_PEAK]


def test_model_peak_in_slider_descent_when_the_data_peak_is_late(real_fits):
    late = _late(real_fits)
    assert len(late) >= 20
    in_sd = np.mean([a.peaks.model_peak_at == "slider_descent" for a in late])
    # issue 21: "wherever the data's main peak is after the line-stretch spike"; before the fit
    # was held to the measured stages, 19 of 40 on the real-like population (seed 2100); on
    # these seeds 24 of 26 with the median-built ramp, 26 of 26 with the ramp fitted to the
    # plateau's |f| (stages._ramp_fit)
    assert in_sd >= 0.9, in_sd


def test_model_peak_time_matches_the_data(real_fits):
    err = []
    for a in _late(real_fits):
        t = a.sensor.main_peak_time_error_s if a.sensor else None
        if t is not None:
            err.append(t)
    assert len(err) >= 20
    assert np.median(np.abs(err)) < 0.3, np.percentile(err, [10, 50, 90])
