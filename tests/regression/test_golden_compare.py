"""Golden-number regression: ``chute compare`` on the built-in default (Sabre 150 reference
deployment) as chute computed it when this test was written (issue 11).

These numbers are chute's own output, not an independent reference: they guard against
unintended change. The methods are validated against independent references in
tests/validation/test_classical_methods.py and tests/validation/test_human_metrics.py.
"""

import pytest

from chute.scenario import resolve_inputs
from chute.studies.compare import compare

GOLDEN_A_MAX_G = {"ipm": 4.646318, "pflanz": 4.111173, "knacke": 7.688993, "power_law": 4.461692}
GOLDEN_EQUIVALENT = {"n_fill": 8.149884, "c_x": 1.127208, "j": 1.721870}
GOLDEN_HUMAN = {
    "peak_g": 4.646318,
    "time_above_3g_s": 0.5003625,
    "time_above_5g_s": 0.0,
    "dri": 4.670591,
    "opening_time_s": 2.058794,
    "altitude_loss_m": 76.85685,
}


def test_compare_default_unchanged():
    d = compare(resolve_inputs()).to_dict()
    for m in d["methods"]:
        assert m["a_max_g"] == pytest.approx(GOLDEN_A_MAX_G[m["name"]], rel=2e-6), m["name"]
    for key, value in GOLDEN_EQUIVALENT.items():
        assert d["equivalent"][key] == pytest.approx(value, rel=2e-6), key
    for key, value in GOLDEN_HUMAN.items():
        assert d["human"][key] == pytest.approx(value, rel=2e-6, abs=1e-12), key
