"""Golden-number regression: `chute simulate --model sequence` on the built-in default scenario.

These numbers are chute's own output when this test was written (not an independent reference):
they guard against unintended change. The validation of the model is in
tests/validation/test_opening_reductions.py.
"""

import pytest

from chute.opening_scenario import simulate_opening

# chute 0.1.0, `chute simulate --model sequence --json` (RK45, rtol 1e-6), Sabre 150 reference
GOLDEN = {
    "a_max_g": 3.741264,
    "t_max_s": 1.7085978,
    "imu_peak_g": 4.741264,
    "t_full_inflation_s": 2.1727487,
    "v0_m_s": 35.3513727,
    "v_f_m_s": 10.7525274,
}
GOLDEN_STAGES = {
    "line_stretch": (3.6597883, 0.0965617),
    "early_pressurization": (2.570481, 1.18),
    "slider_descent": (3.741264, 2.1727487),
    "glide": (1.6436826, 6.1727487),
}


def test_default_sequence_unchanged():
    d = simulate_opening().to_dict()
    for key, value in GOLDEN.items():
        assert d[key] == pytest.approx(value, rel=2e-6), key
    for st in d["stages"]:
        peak, t_end = GOLDEN_STAGES[st["name"]]
        assert st["peak_g"] == pytest.approx(peak, rel=2e-6), st["name"]
        assert st["t_end_s"] == pytest.approx(t_end, rel=2e-6), st["name"]
