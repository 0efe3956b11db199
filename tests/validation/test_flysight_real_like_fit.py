"""The FlySight IPM fit held to the measured stages, on the "real-like" synthetic population
(chute.flysight.synth.config.real_config, built to issue 21's statistics of 49 real FlySight 2
free falls): recovery of the generator's K, and the model's largest load in slider descent.

Where the numbers come from: the truth is the generator's own configuration (K, t_ep, v0 at the
start of slider descent); the fit is given the true weight and density (what a jumper knows) and
the catalog's Sigma_f (300 ft^2), not the generator's, whose slider descent ends at 0.4-0.7 S
(the canopy starts to fly). The generator's slider descent starts from the plateau's grown drag
area and its growth rate, where the model starts at rest: K is not the same parameter in both
to better than a factor ~2, hence the tolerances below (ours). Seeds 4000-4029 were not used to
build the population or to choose the fit's windows (seeds 3000-3019 were).
"""

import numpy as np
import pytest

from chute.flysight.fit import FixedInputs
from chute.flysight.jump import LATE_PEAK, analyse_jump
from chute.flysight.synth.config import random_config
from chute.flysight.synth.generate import generate_jump
from chute.flysight.synth.records import jump_records

pytestmark = pytest.mark.slow  # 30 jumps generated and fitted: ~20 s

SEEDS = range(4000, 4030)
SIGMA_F = 300 * 0.09290304


@pytest.fixture(scope="module")
def fits():
    rows = []
    for seed in SEEDS:
        cfg = random_config(seed, "free_fall", population="real")
        jump = generate_jump(cfg)
        track, imu = jump_records(jump, before=20.0)
        fixed = FixedInputs(cfg.weight, jump.truth.density, 20 * 0.09290304, SIGMA_F)
        a = analyse_jump(track, fixed, imu, compare_models="none")
        rows.append((cfg, jump.truth, a))
    return rows


def test_k_recovered_where_a_plateau_is_measured(fits):
    ratio = [a.fit.k / cfg.k for cfg, _, a in fits if a.stages.plateau_found]
    assert len(ratio) >= 10
    # before the fit was held to the measured stages, the median was 0.02 (K 50x too low)
    assert 0.67 <= np.median(ratio) <= 1.5
    assert np.mean([0.2 <= r <= 5.0 for r in ratio]) >= 0.8


def test_start_of_slider_descent_and_v0_recovered(fits):
    held = [(cfg, tr, a) for cfg, tr, a in fits if a.stages.plateau_found]
    t_ep_err = [a.fit.t_ep - cfg.t_ep for cfg, _, a in held]
    v0_err = [a.fit.v0 - tr.v0 for _, tr, a in held]
    assert abs(np.median(t_ep_err)) < 0.3 and np.percentile(np.abs(t_ep_err), 80) < 0.5
    assert abs(np.median(v0_err)) < 2.0 and np.percentile(np.abs(v0_err), 80) < 4.0


def test_model_peak_in_slider_descent_when_the_data_peak_is_late(fits):
    late = [a for _, _, a in fits if a.stages.main_peak_after_line_stretch >= LATE_PEAK]
    assert len(late) >= 20
    in_sd = np.mean([a.peaks.model_peak_at == "slider_descent" for a in late])
    # before: 19 of 40 on the real-like population (seed 2100)
    assert in_sd >= 0.8, in_sd


def test_model_peak_time_matches_the_data(fits):
    late = [a for _, _, a in fits if a.stages.main_peak_after_line_stretch >= LATE_PEAK]
    err = []
    for a in late:
        sd = a.fit.history.slider_descent
        err.append(a.fit.t_ls + a.fit.t_ep + sd.t_max - a.stages.t_main_peak)
    assert np.median(np.abs(err)) < 0.3, np.percentile(err, [10, 50, 90])
