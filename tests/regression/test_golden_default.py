"""Golden-number regression: the default scenario as chute computed it when this test was written.

These numbers are chute's own output (not an independent reference): they guard against
unintended change. Validation against independent references is in tests/validation/.
"""

import pytest

from chute.simulation import simulate

# chute 0.1.0, `chute simulate --json` on the built-in default (Sabre 150 reference deployment)
GOLDEN = {
    "a_max_g": 4.646318,
    "t_max_s": 0.4561945,
    "t_f_s": 0.8787943,
    "v0_m_s": 39.064286,
    "v_f_m_s": 12.301347,
    "r_p": 1731.806,
    "z0": 1.6906685,
}


def test_default_scenario_unchanged():
    d = simulate().to_dict()
    for key, value in GOLDEN.items():
        assert d[key] == pytest.approx(value, rel=2e-6), key
