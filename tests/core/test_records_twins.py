"""Tests of chute.core.records.unit_twin (the unit-named twin of a field) and of the records that
declare their twins and JSON with it and json_fields.

References: the fields themselves (a twin returns the very value of its field), and the JSON
keys the README examples print (``t_start_s`` ..., ``a_max_m_s2`` = ``a_max``).
"""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from chute.core.opening.solution import StagePeak
from chute.core.records import unit_twin, with_legacy_keys
from chute.core.solve import IPMParameters, solve_ipm


@dataclass(frozen=True)
class _Run:
    t_end: float
    v_end: float

    t_end_s = unit_twin("t_end", "s")
    v_end_m_s = unit_twin("v_end", "m/s", "Speed at the end")


def test_unit_twin_is_a_read_only_property_of_the_field():
    r = _Run(1.5, 12.0)
    assert r.t_end_s == 1.5 and r.v_end_m_s == 12.0
    assert _Run.t_end_s.__doc__ == "``t_end`` [s]."
    assert _Run.v_end_m_s.__doc__.startswith("Speed at the end [m/s]")
    with pytest.raises(AttributeError):
        r.t_end_s = 2.0  # type: ignore[misc]
    assert "t_end_s" not in repr(r)  # not a field: neither in the repr nor in the JSON


def test_stage_peak_json_keys_are_its_unit_twins():
    p = StagePeak("slider_descent", 1.0, 2.0, 3.5, 1.7, 4.0, 1.6, 900.0)
    assert p.to_dict() == {
        "name": "slider_descent",
        "t_start_s": 1.0,
        "t_end_s": 2.0,
        "peak_g": 3.5,
        "t_peak_s": 1.7,
        "imu_peak_g": 4.0,
        "t_imu_peak_s": 1.6,
        "riser_peak_n": 900.0,
    }


def test_ipm_solution_twins():
    s = solve_ipm(IPMParameters(900.0, 1.1, 40.0, 0.08, 2.0, 20.0), n_samples=3)
    assert s.a_max_m_s2 == s.a_max and s.v_f_m_s == s.v_f
    assert s.t_f_estimate_s == s.t_f_estimate and s.v_t_m_s == s.v_t
    assert s.a_g[0] == pytest.approx(s.a[0] / 9.80665)


def test_with_legacy_keys_puts_each_old_key_just_before_its_twin():
    d = {"method": "m", "t_max_s": 1.5, "a_max_g": 3.0, "v0_m_s": 40.0}
    out = with_legacy_keys(d, {"t_max_s": "t_max", "v0_m_s": "v0"})
    assert list(out.items()) == [
        ("method", "m"), ("t_max", 1.5), ("t_max_s", 1.5), ("a_max_g", 3.0), ("v0", 40.0),
        ("v0_m_s", 40.0),
    ]  # fmt: skip
    assert d == {"method": "m", "t_max_s": 1.5, "a_max_g": 3.0, "v0_m_s": 40.0}  # not changed
