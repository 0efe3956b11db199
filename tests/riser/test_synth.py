"""Synthetic riser-load jumps: model force, spring-damper, snatch, noise, files and truth."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from chute.catalog import get_canopy, reference_scenario
from chute.core.inputs import v0_from_early_pressurization
from chute.core.solve import IPMParameters, solve_ipm
from chute.io.riser import read_riser_csv
from chute.riser.synth import SynthConfig, _spring_response, synthesize, write_synthetic


@pytest.fixture(scope="module")
def base(reference_deployment):
    """The paper's Sabre 150 reference deployment (catalog), as SynthConfig keywords."""
    ref = reference_scenario()
    return dict(reference_deployment, t_ep=ref.t_ep, k=get_canopy(ref.canopy).k)


def test_truth_is_the_ipm_from_eq8(base):
    jump = synthesize(SynthConfig(**base, seed=0))
    # independent: Eq. 8 then a tight-tolerance IPM solve
    v0 = v0_from_early_pressurization(
        base["v_ff"], base["t_ep"], base["sigma0"], base["weight"], base["density"]
    )
    sol = solve_ipm(
        IPMParameters(
            base["weight"], base["density"], v0, base["k"], base["sigma0"], base["sigma_f"]
        ),
        rtol=1e-13,
    )
    assert jump.truth["v0_m_s"] == pytest.approx(v0, rel=1e-12)
    assert jump.truth["a_max_g"] == pytest.approx(sol.a_max_g, rel=1e-8)
    assert jump.truth["t_max_s"] == pytest.approx(sol.t_max_s, rel=1e-7)
    assert jump.t_sd - jump.t_snatch == pytest.approx(base["t_ep"])


def test_model_force_is_drag_of_eq1(base):
    """With m_p = total mass the model riser force m_p (g + a) equals rho Sigma v^2 / 2."""
    jump = synthesize(SynthConfig(**base, noise=0.0, drag_fluctuation=0.0))
    sol = solve_ipm(
        IPMParameters(
            base["weight"],
            base["density"],
            jump.truth["v0_m_s"],
            base["k"],
            base["sigma0"],
            base["sigma_f"],
        )
    )
    sel = (jump.t >= jump.t_sd) & (jump.t <= jump.t_end)
    drag = (
        0.5
        * base["density"]
        * np.interp(jump.t[sel] - jump.t_sd, sol.t, sol.sigma)
        * np.interp(jump.t[sel] - jump.t_sd, sol.t, sol.v) ** 2
    )
    np.testing.assert_allclose(jump.model_force[sel], drag, rtol=2e-4)


def test_spring_step_overshoot_and_frequency():
    """Undamped step: the spring force reaches twice the applied force (paper); damped: less,
    ringing at the damped frequency f_n sqrt(1 - zeta^2)."""
    t = np.arange(0, 2.0, 1e-4)
    step = np.ones_like(t)
    undamped = _spring_response(t, step, 6.0, 0.0)
    assert undamped.max() == pytest.approx(2.0, abs=1e-3)
    damped = _spring_response(t, step, 6.0, 0.2)
    assert 1.0 < damped.max() < 2.0
    x = damped - 1.0
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    period = np.mean(np.diff(t[up]))
    assert 1.0 / period == pytest.approx(6.0 * math.sqrt(1 - 0.2**2), rel=5e-3)


def test_measured_force_oscillates_about_the_model(base):
    jump = synthesize(SynthConfig(**base, noise=0.0, seed=4))
    sel = (jump.t >= jump.t_sd) & (jump.t <= jump.t_end)
    resid = jump.force[sel] - jump.model_force[sel]
    peak = jump.model_force[sel].max()
    assert abs(resid.mean()) < 0.02 * peak  # zero-mean about the model
    assert resid.std() > 0.005 * peak  # but there is an oscillation


def test_noise_rate_seed(base):
    a = synthesize(SynthConfig(**base, rate=200.0, noise=50.0, seed=7))
    b = synthesize(SynthConfig(**base, rate=200.0, noise=50.0, seed=7))
    c = synthesize(SynthConfig(**base, rate=200.0, noise=50.0, seed=8))
    np.testing.assert_array_equal(a.force, b.force)
    assert not np.array_equal(a.force, c.force)
    np.testing.assert_allclose(np.diff(a.t), 1 / 200.0, rtol=1e-9)
    pre = a.t < a.t_snatch - 0.05  # before line stretch only the sensor noise is recorded
    assert a.force[pre].std() == pytest.approx(50.0, rel=0.25)


def test_snatch_peak_at_time_zero(base):
    jump = synthesize(SynthConfig(**base, snatch_amplitude=1500.0, noise=0.0, rate=5000.0))
    near = np.abs(jump.t - jump.t_snatch) < 0.02
    assert jump.t[near][np.argmax(jump.force[near])] == pytest.approx(jump.t_snatch, abs=1e-3)


def test_hand_switch_delay(base):
    jump = synthesize(SynthConfig(**base, hand_switch=True, switch_delay=0.2))
    on = jump.t[np.flatnonzero(jump.switch)]
    assert on[0] == pytest.approx(jump.t_sd + 0.2, abs=1e-3)
    assert on[-1] == pytest.approx(jump.t_end + 0.2, abs=2e-3)


def test_written_files(base, tmp_path):
    jump = synthesize(SynthConfig(**base, hand_switch=True, seed=2))
    csv_path, truth_path = write_synthetic(jump, tmp_path / "j.csv", units="lbf")
    assert truth_path.name == "j.truth.json"
    rec = read_riser_csv(csv_path)
    assert rec.channels == ("LF", "RF", "LR", "RR")
    np.testing.assert_allclose(rec.force, jump.force, atol=0.02)  # 4 x 0.5e-3 lbf rounding
    truth = json.loads(truth_path.read_text())
    for key in (
        "k",
        "v0_m_s",
        "v_ff_m_s",
        "t_ep_s",
        "a_max_g",
        "t_max_s",
        "sigma0_m2",
        "sigma_f_m2",
        "weight_n",
        "density_kg_m3",
        "seed",
    ):
        assert key in truth
    assert truth["k"] == base["k"]


def test_config_validation(base):
    from chute.errors import InputError

    with pytest.raises(InputError, match="rate"):
        SynthConfig(**base, rate=5.0)
    with pytest.raises(InputError, match="zeta"):
        SynthConfig(**base, zeta=1.5)
