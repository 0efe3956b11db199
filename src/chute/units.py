"""Units at the edge: parse dimensional inputs with pint and hand SI floats to the core.

Every dimensional input is a string with a unit (``"205 lb"``, ``"38 m/s"``, ``"20 ft^2"``,
``"0.00211 slug/ft^3"``, ``"4000 ft"``) or a :class:`pint.Quantity`. A bare number for a
dimensional quantity is refused with :class:`chute.errors.InputError`.

A Quantity of any pint registry is accepted (the user's own ``pint.UnitRegistry()``, pint's
application registry, or chute's :func:`ureg`): one from another registry is re-read in chute's
by its magnitude and unit name. A plain number (``int``, ``float`` or a numpy scalar, e.g. a
value read from an array) is a number wherever a dimensionless input is expected.

**"g" means standard gravity where an acceleration is meant.** pint reads ``"4.6 g"`` as 4.6
gram; chute's inputs that hold an acceleration or a value in g (a limit on a_max, a measured
a_max_g) read ``"4.6 g"`` (also ``g0``, ``g_0``, ``G``) as 4.6 x 9.80665 m/s^2
(:func:`parse_g`). No other input of chute takes "g".

Weight accepts a force (``lbf``, ``N``) or a mass (``lb``, ``kg``); a mass is turned into a weight
with standard gravity G0 = 9.80665 m/s^2, as the field's "205 lb jumper" means 205 lbf.
"""

from __future__ import annotations

import math
import numbers
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any, TypeAlias

from chute.core.constants import G0
from chute.errors import InputError

if TYPE_CHECKING:
    import pint


@dataclass(frozen=True)
class SI:
    """A value already in SI units, handed from one part of chute to another (e.g. the FlySight
    workflow's measured air density): read as it is [the dimension's SI unit], with neither text
    nor pint in between."""

    value: float


#: a dimensional input: a string with a unit (``"205 lbf"``), a pint Quantity (any registry),
#: or chute's own :class:`SI` value
QuantityLike: TypeAlias = "str | pint.Quantity | SI"
#: a dimensionless input: a number (numpy scalars included) or a string such as ``"0.0786"``
NumberLike: TypeAlias = "float | int | str"

#: dimension name -> (SI unit string, pint dimensionality string, examples for messages)
DIMENSIONS: dict[str, tuple[str, str, str]] = {
    "force": ("N", "[force]", "'205 lbf', '912 N'"),
    "mass": ("kg", "[mass]", "'93 kg', '205 lb', '6.37 slug'"),
    "speed": ("m/s", "[velocity]", "'38 m/s', '125 ft/s', '85 mph'"),
    "area": ("m^2", "[area]", "'20 ft^2', '1.86 m^2'"),
    "density": ("kg/m^3", "[density]", "'1.0874 kg/m^3', '0.00211 slug/ft^3'"),
    "length": ("m", "[length]", "'4000 ft', '1219 m'"),
    "time": ("s", "[time]", "'1.18 s', '250 ms'"),
    "temperature_difference": ("K", "[temperature]", "'5 K', '-10 delta_degC'"),
    "frequency": ("Hz", "1/[time]", "'1000 Hz'"),
    "area_rate": ("m^2/s", "[area]/[time]", "'0.5 m^2/s', '5 ft^2/s'"),
    "acceleration": ("m/s^2", "[acceleration]", "'9.81 m/s^2', '32.17 ft/s^2'"),
}


def _import_pint():
    """Import pint without its dask interoperability when dask is not loaded yet.

    pint.compat decides at import whether dask is installed (``find_spec("dask")``) and, if so,
    imports ``dask.base`` (0.2-0.3 s, a fifth of ``chute simulate``'s start-up). chute never
    wraps dask arrays in Quantities, so while pint imports, ``sys.modules["dask"] = None`` makes
    ``find_spec`` report it absent (the documented meaning of a None entry); the entry is removed
    right after, so dask itself stays importable for the sweeps and dispersions that use it.
    """
    import sys

    if "pint" in sys.modules or "dask" in sys.modules:
        import pint

        return pint
    sys.modules["dask"] = None  # type: ignore[assignment]
    try:
        import pint
    finally:
        del sys.modules["dask"]
    return pint


@lru_cache(maxsize=1)
def ureg():
    """The shared pint UnitRegistry (created on first use; pint is imported lazily)."""
    pint = _import_pint()

    try:  # pint's own definitions cache (user cache folder) cuts registry start-up ~10x
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:")
    except Exception:  # an unwritable cache folder must not stop the program
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def _is_number(value: Any) -> bool:
    """A plain real number: int, float or a numpy scalar (not a bool, not numpy's bool)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _is_foreign_quantity(value: Any) -> bool:
    """A pint Quantity of some registry (duck-typed: pint is imported only when needed)."""
    return (
        type(value).__module__.split(".")[0] == "pint"
        and hasattr(value, "magnitude")
        and hasattr(value, "units")
    )


def _own_quantity(value: Any, field: str):
    """``value``, a Quantity of any pint registry, as a Quantity of chute's registry (by its
    magnitude and unit name), or None when it is not a Quantity."""
    reg = ureg()
    if isinstance(value, reg.Quantity):
        return value
    if not _is_foreign_quantity(value):
        return None
    try:
        return reg.Quantity(value.magnitude, str(value.units))
    except Exception:  # a unit the user defined in their own registry
        raise InputError(
            field,
            f"cannot read the unit {str(value.units)!r:.60} of {value!s:.60} in chute's registry",
        ) from None


def _to_quantity(value: Any, field: str, dimension: str):
    reg = ureg()
    examples = DIMENSIONS[dimension][2]
    own = _own_quantity(value, field)
    if own is not None:
        return own
    if isinstance(value, bool) or _is_number(value):
        raise InputError(
            field, f"needs a unit (a {dimension}, e.g. {examples}); got bare {value!r}"
        )
    if not isinstance(value, str):
        raise InputError(field, f"expected a quantity with a unit, e.g. {examples}; got {value!r}")
    try:
        q = _parse_text(value)
        if not isinstance(q, reg.Quantity) or q.dimensionless:
            raise InputError(field, f"needs a unit (a {dimension}, e.g. {examples}); got {value!r}")
    except InputError:
        raise
    except Exception:  # pint raises several kinds of errors for unparsable text
        raise InputError(
            field, f"cannot read {value!r:.80} as a {dimension}: expected e.g. {examples}"
        ) from None
    return q


#: integer literals (not part of a name, a decimal or an exponent)
_INT = re.compile(r"(?<![\w.])(?<![eE][+-])(\d+)(?![\w.])")
#: longest text accepted as a quantity
MAX_TEXT = 200


def _parse_text(value: str):
    """pint's parse of ``value`` with every integer literal made a float, so that a power such as
    ``2**1024**1024`` overflows at once instead of building a huge integer."""
    text = value.strip()
    if len(text) > MAX_TEXT:
        raise ValueError("too long")
    return ureg().Quantity(_INT.sub(r"\1.0", text))


#: Plain "NUMBER UNIT" texts read without pint (its import is ~0.25 s of a command's start-up):
#: (dimension, unit) -> pint's own factor to the SI unit, so that ``x * factor`` is pint's
#: conversion bit for bit (tests/test_units.py checks every entry against pint).
_FAST_UNITS: dict[tuple[str, str], float] = {
    ("speed", "m/s"): 1.0,
    ("speed", "ft/s"): 0.30479999999999996,
    ("speed", "mph"): 0.44704,
    ("speed", "km/h"): 0.2777777777777778,
    ("area", "m^2"): 1.0,
    ("area", "ft^2"): 0.09290303999999999,
    ("force", "N"): 1.0,
    ("force", "lbf"): 4.4482216152605005,
    ("mass", "kg"): 1.0,
    ("mass", "lb"): 0.4535923700000001,
    ("density", "kg/m^3"): 1.0,
    ("density", "slug/ft^3"): 515.3788183931964,
    ("length", "m"): 1.0,
    ("length", "ft"): 0.30479999999999996,
    ("time", "s"): 1.0,
    ("time", "ms"): 0.001,
}
_FAST_TEXT = re.compile(
    r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?) +([A-Za-z][A-Za-z/^0-9]*)\s*"
)


def _fast_si(value: Any, dimension: str) -> float | None:
    """``value`` in SI when it is a plain number and a unit of :data:`_FAST_UNITS`, else None
    (pint reads it)."""
    if type(value) is not str or len(value) > MAX_TEXT:
        return None
    m = _FAST_TEXT.fullmatch(value)
    if m is None:
        return None
    factor = _FAST_UNITS.get((dimension, m.group(2)))
    if factor is None:
        return None
    x = float(m.group(1)) * factor
    return x if math.isfinite(x) else None


def parse_quantity(value: Any, field: str, dimension: str) -> float:
    """Parse a quantity with a unit and return its magnitude in SI [see DIMENSIONS].

    Parameters
    ----------
    value : str or pint.Quantity  E.g. ``"125 ft/s"``.
    field : str  Name of the input, used in error messages.
    dimension : str  One of :data:`DIMENSIONS` (``"speed"``, ``"area"``, ...).

    Raises
    ------
    InputError  For a bare number, an unreadable string, a wrong dimension or a non-finite value.
    """
    if type(value) is SI:
        return _finite(value.value, value, field, "value")
    fast = _fast_si(value, dimension)
    if fast is not None:
        return fast
    si_unit, dims, examples = DIMENSIONS[dimension]
    q = _to_quantity(value, field, dimension)
    if dimension == "temperature_difference":
        try:
            mag = q.to("delta_degC").magnitude
        except Exception:
            raise InputError(
                field, f"{value!r} is not a {dimension}; expected e.g. {examples}"
            ) from None
    else:
        if not q.check(dims):
            raise InputError(
                field,
                f"{str(value)!r} is not a {dimension} (it is {q.dimensionality}); expected e.g. {examples}",
            )
        try:
            mag = q.to(si_unit).magnitude
        except Exception:  # overflow in the conversion
            raise InputError(field, f"cannot convert {str(value)!r} to {si_unit}") from None
    return _finite(mag, value, field, "value")


def _finite(mag: Any, value: Any, field: str, what: str) -> float:
    """``mag`` (read from ``value``) as one finite float, else InputError on ``field``."""
    try:
        mag = float(mag)
    except (TypeError, ValueError, OverflowError):
        raise InputError(field, f"expected one {what}, got {str(value)!r:.60}") from None
    if not math.isfinite(mag):
        raise InputError(field, f"must be finite, got {value!r}")
    return mag


def parse_weight(value: Any, field: str = "weight", gravity: float = G0) -> float:
    """Parse a weight [N]: a force, or a mass converted with ``gravity`` [m/s^2] (default G0);
    an :class:`SI` value is a force [N]."""
    if type(value) is SI:
        return parse_quantity(value, field, "force")
    fast = _fast_si(value, "force")
    if fast is not None:
        return fast
    fast = _fast_si(value, "mass")
    if fast is not None:
        return fast * gravity
    if _to_quantity(value, field, "force").check("[mass]"):
        return parse_quantity(value, field, "mass") * gravity
    return parse_quantity(value, field, "force")


def parse_mass(value: Any, field: str = "mass", gravity: float = G0) -> float:
    """Parse a mass [kg]: a mass, or a force converted with ``gravity`` [m/s^2] (default G0);
    an :class:`SI` value is a mass [kg]."""
    if type(value) is SI:
        return parse_quantity(value, field, "mass")
    if _to_quantity(value, field, "mass").check("[force]"):
        return parse_quantity(value, field, "force") / gravity
    return parse_quantity(value, field, "mass")


def parse_dimensionless(value: Any, field: str) -> float:
    """Parse a dimensionless number (e.g. K); a string with a unit other than none is refused."""
    if isinstance(value, bool):
        raise InputError(field, f"expected a number, got {value!r}")
    if _is_number(value):
        return _finite(value, value, field, "number")
    reg = ureg()
    own = _own_quantity(value, field)
    if own is None and not isinstance(value, str):
        raise InputError(field, f"expected a number, got {value!r:.60}")
    try:
        q = own if own is not None else _parse_text(str(value))
        if isinstance(q, reg.Quantity) and q.dimensionless:
            q = q.to("dimensionless")
    except Exception:
        raise InputError(field, f"expected a dimensionless number, got {value!r}") from None
    if isinstance(q, reg.Quantity):
        if not q.dimensionless:
            raise InputError(field, f"is dimensionless; got {value!r} with unit {q.units}")
        q = q.to("dimensionless").magnitude
    return _finite(q, value, field, "number")


def from_si(value, dimension: str, unit: str):
    """Express an SI value (float or array) of a dimension (see DIMENSIONS) in another unit.

    E.g. ``from_si(39.06, "speed", "ft/s")`` -> 128.2. For display and for writing files.
    """
    si_unit = DIMENSIONS[dimension][0]
    return ureg().Quantity(value, si_unit).to(unit).magnitude


def quantity(magnitude: float, unit: str):
    """Attach a unit to an SI float (for API results), e.g. ``quantity(38.0, "m/s")``."""
    return ureg().Quantity(magnitude, unit)


def parse_angle(value: Any, field: str) -> float:
    """Parse an angle with its unit (e.g. ``"90 deg"``, ``"1.2 rad"``) [rad]; a bare number is refused."""
    reg = ureg()
    examples = "'90 deg', '1.57 rad'"
    if isinstance(value, bool) or _is_number(value):
        raise InputError(field, f"needs a unit (an angle, e.g. {examples}); got bare {value!r}")
    own = _own_quantity(value, field)
    try:
        q = own if own is not None else reg.Quantity(str(value).strip())
    except Exception:
        raise InputError(
            field, f"cannot read {value!r} as an angle: expected e.g. {examples}"
        ) from None
    if not isinstance(q, reg.Quantity) or q.unitless:
        raise InputError(field, f"needs a unit (an angle, e.g. {examples}); got {value!r}")
    try:
        mag = float(q.to("radian").magnitude)
    except Exception:
        raise InputError(field, f"{value!r} is not an angle; expected e.g. {examples}") from None
    return _finite(mag, value, field, "angle")


#: the spellings of standard gravity in an acceleration (``"5 g"``), see the module docstring
G_UNITS = ("g", "G", "g0", "g_0")


def parse_g(value: Any, field: str, *, allow_number: bool = False) -> float:
    """An acceleration in units of standard gravity [g]: ``"5 g"`` (g is g0 = 9.80665 m/s^2 here,
    never gram), ``"49 m/s^2"``, a pint Quantity of an acceleration, or with ``allow_number`` a
    plain number already in g.

    Raises
    ------
    InputError  For an unreadable text, a bare number (without ``allow_number``), a unit that is
        not an acceleration, or a non-finite value.
    """
    if isinstance(value, bool):
        raise InputError(
            field, f"expected an acceleration, e.g. '5 g' or '49 m/s^2'; got {value!r}"
        )
    if _is_number(value):
        if allow_number:
            return _finite(value, value, field, "number")
        raise InputError(field, f"needs a unit, e.g. '5 g' or '49 m/s^2'; got bare {value!r}")
    q = _own_quantity(value, field)
    if q is None:
        if not isinstance(value, str):
            raise InputError(field, f"expected e.g. '5 g' or '49 m/s^2'; got {value!r:.60}")
        text = value.strip()
        parts = text.split()
        if len(parts) == 2 and parts[1] in G_UNITS:
            text = f"{parts[0]} g_0"
        elif allow_number and len(parts) == 1:
            return parse_dimensionless(text, field)
        try:
            q = _parse_text(text)
        except Exception:
            raise InputError(
                field, f"cannot read {value!r:.80}: expected e.g. '5 g' or '49 m/s^2'"
            ) from None
    reg = ureg()
    if not isinstance(q, reg.Quantity) or q.dimensionless:
        raise InputError(field, f"needs a unit, e.g. '5 g' or '49 m/s^2'; got {value!r}")
    if not q.check("[acceleration]"):
        raise InputError(
            field, f"{str(value)!r} is not an acceleration; expected e.g. '5 g' or '49 m/s^2'"
        )
    return _finite(q.to("m/s^2").magnitude / G0, value, field, "acceleration")
