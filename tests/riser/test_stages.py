"""Stage detection timing on synthetic truth, force-to-deceleration, switch and low rates."""

from __future__ import annotations

import numpy as np
import pytest

from chute.core.constants import G0
from chute.riser.stages import detect_stages, force_to_deceleration
from chute.riser.synth import SynthConfig, synthesize
from chute.signal import lowpass, noise_sigma


@pytest.fixture(scope="module")
def base(reference_deployment):
    return dict(reference_deployment)


def test_force_to_deceleration():
    # m_p dv/dt = m_p g - F: hanging still (F = m_p g) is 0 g; F = 3 m_p g is 2 g of deceleration
    assert force_to_deceleration(90.0 * G0, 90.0) == pytest.approx(0.0, abs=1e-12)
    assert force_to_deceleration(3 * 90.0 * G0, 90.0) / G0 == pytest.approx(2.0)


def test_lowpass_removes_line_oscillation_keeps_trend():
    t = np.arange(0, 4, 1e-3)
    slow = np.exp(-(((t - 2) / 0.3) ** 2))
    y = slow + 0.2 * np.sin(2 * np.pi * 6 * t)
    lp = lowpass(t, y, 2.5)
    # 2nd-order Butterworth applied twice: |H(6 Hz)|^2 = 1/(1 + (6/2.5)^4) = 0.029
    mid = (t > 0.5) & (t < 3.5)
    assert np.abs(lp - slow)[mid].max() < 0.2 * 0.029 + 0.03
    assert noise_sigma(np.random.default_rng(0).normal(0, 5.0, 20000)) == pytest.approx(5, rel=0.05)


GRID = [
    (k, t_ep, rate) for k in (0.04, 0.0786, 0.16) for t_ep in (0.8, 1.6) for rate in (200.0, 1000.0)
]


def test_timing_errors_on_synthetic_grid(base):
    """Snatch, start-of-slider-descent and t_ep errors vs synthetic truth over K, t_ep, rate.

    Measured (see docs/riser_loads.md): the snatch peak is found to within a sample; the
    low-pass "beginning of the peak" is early by 10-90 ms (steeper rise, larger bias) with a
    scatter of ~10 ms at a given K -- the fit removes that bias on the reference jump.
    """
    err_sn, err_sd = [], []
    for i, (k, t_ep, rate) in enumerate(GRID):
        jump = synthesize(SynthConfig(**base, k=k, t_ep=t_ep, rate=rate, seed=i))
        st = detect_stages(jump.t, jump.force)
        err_sn.append(st.t_snatch - jump.t_snatch)
        err_sd.append(st.t_sd_start - jump.t_sd)
        assert st.t_ep == pytest.approx(st.t_sd_start - st.t_snatch)
        assert st.t_snatch < st.t_sd_start < st.t_sd_peak < st.t_end
        # the peak of the trend lies within 0.1 s of the true peak of the model
        assert st.t_sd_peak - jump.t_sd == pytest.approx(jump.truth["t_max_s"], abs=0.1)
    err_sn, err_sd = np.array(err_sn), np.array(err_sd)
    assert np.abs(err_sn).max() <= 1 / 200.0 + 1e-9
    assert -0.12 < err_sd.min() and err_sd.max() < 0.02
    assert err_sd.mean() < 0  # the documented early bias


def test_hand_switch_overrides_unless_peak_asked(base):
    jump = synthesize(
        SynthConfig(**base, k=0.0786, t_ep=1.18, hand_switch=True, switch_delay=0.15, seed=3)
    )
    auto = detect_stages(jump.t, jump.force, jump.switch)
    peak = detect_stages(jump.t, jump.force, jump.switch, source="peak")
    assert auto.source == "switch" and peak.source == "peak"
    assert auto.t_sd_start == pytest.approx(jump.t_sd + 0.15, abs=1.5e-3)
    assert peak.t_sd_start == pytest.approx(peak.t_sd_start_peak)
    assert abs(peak.t_sd_start - jump.t_sd) < 0.12


def test_ten_hz_record(base):
    """10 Hz (the paper's first data): no filtering, the snatch may fall between samples."""
    jump = synthesize(SynthConfig(**base, k=0.0786, t_ep=1.18, rate=10.0, seed=5))
    st = detect_stages(jump.t, jump.force)
    assert np.isnan(st.cutoff_hz)
    assert abs(st.t_ep - 1.18) < 0.25


def test_bad_source(base):
    from chute.errors import InputError

    jump = synthesize(SynthConfig(**base, k=0.0786, t_ep=1.18))
    with pytest.raises(InputError, match="auto, peak or switch"):
        detect_stages(jump.t, jump.force, source="video")
    with pytest.raises(InputError, match="no switch"):
        detect_stages(jump.t, jump.force, source="switch")
