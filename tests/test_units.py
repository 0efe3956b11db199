"""Plain "NUMBER UNIT" texts read without pint give pint's numbers bit for bit."""

import numpy as np
import pytest

from chute import units


def _pint_si(text, dimension):
    si_unit = units.DIMENSIONS[dimension][0]
    return float(units._parse_text(text).to(si_unit).magnitude)


@pytest.mark.parametrize(("dimension", "unit"), sorted(units._FAST_UNITS))
def test_fast_units_equal_pint_bit_for_bit(dimension, unit):
    rng = np.random.default_rng(7)
    values = [176, 1.18, 20, 205, 0.00211, 4000, 125, -3.5, 0]
    values += list(rng.uniform(0, 1000, 20)) + list(10 ** rng.uniform(-6, 6, 20))
    for v in values:
        for text in (repr(float(v)), f"{v:g}", f"{v:.3e}"):
            s = f"{text} {unit}"
            assert units._fast_si(s, dimension) == _pint_si(s, dimension), s
            assert units.parse_quantity(s, "x", dimension) == _pint_si(s, dimension), s


def test_fast_path_leaves_everything_else_to_pint():
    assert units._fast_si("176 ft / s", "speed") is None  # spaces inside the unit
    assert units._fast_si("20 ft**2", "area") is None
    assert units._fast_si("1e999 ft", "length") is None  # overflow: pint's error
    assert units._fast_si("205 lbf", "mass") is None  # not a mass
    assert units.parse_weight("190 lb") == pytest.approx(190 * 0.45359237 * 9.80665)
    assert units.parse_weight("190 lbf") == _pint_si("190 lbf", "force")
    with pytest.raises(units.InputError):
        units.parse_quantity("1e999 ft", "x", "length")
