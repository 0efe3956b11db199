"""Validation of the human-factors metrics (chute.methods.human).

References: the closed-form response of the damped single-degree-of-freedom oscillator
(delta'' + 2 zeta w delta' + w^2 delta = a) to a step and to a half-sine pulse (textbook
vibration theory; half-sine by superposition of two shifted sine responses from rest), its
quasi-static limit (long pulse: DRI -> peak g) and its impulse limit (short pulse: DRI -> w dV/g);
exact piecewise-linear signals for time-above and onset; a constant-speed fill for the opening
time and altitude loss; a synthetic riser record generated from the IPM for the measured path.
"""

import math

import numpy as np
import pytest

from chute.core.constants import G0
from chute.methods.human import (
    DRI_OMEGA_N,
    DRI_ZETA,
    HumanSettings,
    dri,
    human_metrics,
    onset_rates,
    time_above,
)

W, Z = DRI_OMEGA_N, DRI_ZETA
WD = W * math.sqrt(1 - Z * Z)


def test_dri_parameters_are_the_standard_lumbar_model():
    assert (W, Z) == (52.9, 0.224)


@pytest.mark.parametrize("a0_g", [1.0, 4.0, 10.0])
def test_dri_step_closed_form(a0_g):
    # Step a0 from rest: delta_max = a0/w^2 (1 + exp(-zeta pi / sqrt(1 - zeta^2))) at t = pi/w_d
    t = np.linspace(0, 0.3, 30001)
    d, d_max = dri(t, np.full_like(t, a0_g * G0), initial="rest")
    overshoot = math.exp(-Z * math.pi / math.sqrt(1 - Z * Z))
    assert d == pytest.approx(a0_g * (1 + overshoot), rel=1e-6)
    assert d_max == pytest.approx(a0_g * G0 / W**2 * (1 + overshoot), rel=1e-6)


def _sine_response(t, amp, om):
    """delta(t) from rest for the input amp sin(om t), t >= 0 (particular + homogeneous)."""
    den = (W**2 - om**2) ** 2 + (2 * Z * W * om) ** 2
    c1 = 2 * Z * W * om * amp / den
    c2 = (Z * W * c1 - amp * (W**2 - om**2) * om / den) / WD
    part = amp * ((W**2 - om**2) * np.sin(om * t) - 2 * Z * W * om * np.cos(om * t)) / den
    return part + np.exp(-Z * W * t) * (c1 * np.cos(WD * t) + c2 * np.sin(WD * t))


@pytest.mark.parametrize("duration", [0.01, 0.05, 0.2, 0.6])
def test_dri_half_sine_closed_form(duration):
    amp = 6.0 * G0
    om = math.pi / duration
    # closed form: r(t) + r(t - T) H(t - T), r the response to amp sin(om t) from rest
    tt = np.linspace(0, duration + 0.4, 400_001)
    delta = _sine_response(tt, amp, om)
    late = tt >= duration
    delta[late] += _sine_response(tt[late] - duration, amp, om)
    dri_exact = W**2 * delta.max() / G0
    t = np.arange(0, duration + 0.4, 5e-5)
    a = np.where(t <= duration, amp * np.sin(om * np.minimum(t, duration)), 0.0)
    d, _ = dri(t, a, initial="rest")
    # piecewise-linear sampling of the sine: relative error ~ (om dt)^2 / 12 = 2e-5 for the
    # 10 ms pulse at dt = 50 us (less for the longer pulses)
    assert d == pytest.approx(dri_exact, rel=max(5e-6, 2.5 * (om * 5e-5) ** 2 / 12))


def test_dri_limits():
    # quasi-static: a pulse much longer than 2 pi / w -> DRI -> peak g
    t = np.linspace(0, 20, 20001)
    a = 5 * G0 * np.sin(np.pi * t / 20)
    assert dri(t, a, initial="rest")[0] == pytest.approx(5.0, rel=2e-3)
    # impulse: a pulse much shorter than 1/w -> delta_max ~ dV/w_d exp(-zeta w t_pk)
    t = np.linspace(0, 0.2, 20001)
    a = np.where(t < 2e-4, 100 * G0, 0.0)
    dv = np.trapezoid(a, t)  # the impulse of the sampled (piecewise-linear) pulse
    t_pk = math.atan(WD / (Z * W)) / WD
    expected = W**2 * dv / WD * math.exp(-Z * W * t_pk) * math.sin(WD * t_pk) / G0
    assert dri(t, a, initial="rest")[0] == pytest.approx(expected, rel=1e-2)


def test_static_initial_condition_is_equilibrium():
    t = np.linspace(0, 0.5, 5001)
    d, _ = dri(t, np.full_like(t, 3 * G0))  # static start: no overshoot, DRI = 3
    assert d == pytest.approx(3.0, rel=1e-9)


def test_time_above_triangle_exact():
    # triangle 0 -> 6 g -> 0 over [0, 1] s: above 3 g for 0.5 s, above 5 g for 1/6 s
    t = np.array([0.0, 0.5, 1.0])
    y = np.array([0.0, 6.0, 0.0])
    assert time_above(t, y, 3.0) == pytest.approx(0.5, rel=1e-12)
    assert time_above(t, y, 5.0) == pytest.approx(1 / 6, rel=1e-12)


def test_onset_rates_of_a_ramp():
    t = np.linspace(0, 2, 2001)
    a_g = np.clip(10 * (t - 0.5), 0, 8)  # 10 g/s ramp from 0.5 s to 1.3 s
    raw, filt = onset_rates(t, a_g, 3.0)
    assert raw == pytest.approx(10.0, rel=1e-9)
    # the derivative of the filtered ramp is the filtered 10 g/s rectangle: its maximum is the
    # plateau (10) plus the step overshoot of the zero-phase filter (|H|^2 of a 2nd-order
    # Butterworth: a few percent), never below the plateau of a 0.8 s ramp (> 2 / 3 Hz)
    assert 10.0 <= filt < 10.5


def test_opening_time_and_altitude_loss_constant_speed():
    t = np.linspace(0, 3, 3001)
    a = np.zeros_like(t)
    v = np.full_like(t, 50.0)
    sigma = np.clip(t / 2, 0, 1) * 10.0
    h = human_metrics(t, a, v=v, sigma=sigma, sigma_f=10.0, fill_fraction=0.5)
    assert h.opening_time_s == pytest.approx(1.0, rel=1e-9)
    assert h.altitude_loss_m == pytest.approx(50.0, rel=1e-9)
    h2 = human_metrics(
        t, a, v=v, sigma=sigma, sigma_f=10.0, human_settings=HumanSettings(limit_opening_time_s=1.5)
    )
    assert h2.opening_time_s == pytest.approx(2.0, rel=1e-9)
    assert h2.limits_dict()["opening_time_s"]["within"] is False


def test_to_dict_has_exactly_the_issue_keys():
    t = np.linspace(0, 1, 101)
    d = human_metrics(t, np.sin(t) * G0).to_dict()
    assert set(d) == {
        "peak_g",
        "time_above_3g_s",
        "time_above_5g_s",
        "onset_rate_g_s",
        "dri",
        "opening_time_s",
        "altitude_loss_m",
    }


def test_measured_riser_record_agrees_with_the_model_it_was_made_from(tmp_path):
    # A synthetic riser record generated from the reference IPM opening (truth known): its
    # measured human metrics recover the model's within the record's noise and line dynamics.
    from chute.catalog import get_canopy, reference_scenario
    from chute.riser.synth import SynthConfig, synthesize, write_synthetic
    from chute.scenario import resolve_inputs
    from chute.studies.compare import compare
    from chute.studies.measured import riser_opening

    ref = reference_scenario()
    can = get_canopy(ref.canopy)
    jump = synthesize(
        SynthConfig(
            weight=ref.weight,
            density=ref.density,
            v_ff=ref.v_ff,
            t_ep=ref.t_ep,
            k=can.k,
            sigma0=ref.sigma0,
            sigma_f=can.sigma_f_m2,
            seed=3,
        )
    )
    path, _ = write_synthetic(jump, tmp_path / "j.csv")
    inputs = resolve_inputs()
    meas = riser_opening(str(path), inputs)
    model = compare(inputs).human
    assert meas.human.peak_g == pytest.approx(model.peak_g, rel=0.05)
    assert meas.human.dri == pytest.approx(model.dri, rel=0.05)
    assert meas.human.opening_time_s == pytest.approx(model.opening_time_s, rel=0.05)
    assert meas.human.altitude_loss_m == pytest.approx(model.altitude_loss_m, rel=0.08)
    # noise and the line oscillation make the raw onset much larger than the filtered one
    assert meas.human.onset_rate_raw_g_s > 3 * meas.human.onset_rate_g_s


def test_bad_histories_are_refused():
    from chute.errors import InputError

    t = np.linspace(0, 1, 11)
    with pytest.raises(InputError, match="non-finite"):
        human_metrics(t, np.where(t > 0.5, np.nan, 1.0))
    with pytest.raises(InputError, match="increase"):
        human_metrics(t[::-1], np.ones_like(t))
    with pytest.raises(InputError, match="fill_fraction"):
        human_metrics(t, np.ones_like(t), fill_fraction=0.0)


def test_closed_form_hold_matrices_equal_the_matrix_exponential():
    # reference: scipy.linalg.expm of the augmented first-order-hold matrix, the definition
    from scipy.linalg import expm

    from chute.methods.human import _foh_matrices

    for zeta in (0.224, 0.05, 0.7):
        for h in np.geomspace(1e-7, 0.5, 40):
            m = np.zeros((4, 4))
            m[0, 1], m[1, 0], m[1, 1], m[1, 2], m[2, 3] = 1.0, -(52.9**2), -2 * zeta * 52.9, 1, 1
            e = expm(m * h)
            refs = (e[:2, :2], e[:2, 2], e[:2, 3])
            for got, ref in zip(_foh_matrices(h, 52.9, zeta), refs, strict=True):
                np.testing.assert_allclose(got, ref, rtol=0, atol=1e-11 * np.max(np.abs(ref)))
