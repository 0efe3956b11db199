"""The stated envelope of chute's inputs: one place for every physical range, used by the API,
the CLI and the sweep.

Each input has two ranges (SI units):

- the **possible** range: outside it the value is not a parachute opening in Earth's
  atmosphere (a negative weight, air as dense as water, a speed above Mach 1 in a model with
  incompressible air, an early pressurization of a day). Such a value is refused with
  :class:`chute.errors.InputError` naming the option the user typed and the range (exit 2);
- the **usual** range: what chute's sources and tests cover (manned and cargo ram-air openings,
  the paper's inputs with margin). A possible value outside it runs, with a warning (stderr and
  the JSON ``warnings``).

Weight and mass must agree with the gravity (standard gravity G0 = 9.80665 m/s^2 unless
``gravity`` is given): W/m within 10 % of it is possible, within 1 % usual. The dimensionless
parameters get a usual range too, the domain over which the solvers were checked against each
other (the universal map's declared domain, :mod:`chute.core.universal`).
See docs/envelope.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from chute.core.constants import G0
from chute.errors import InputError


@dataclass(frozen=True)
class Limits:
    """Possible and usual range of one input [SI unit ``unit``].

    Attributes
    ----------
    unit : str  SI unit of the bounds ("" for dimensionless).
    low, high : float  Possible range; ``low`` itself is excluded unless ``low_ok``.
    usual_low, usual_high : float  Usual range (inclusive).
    why : str  Where the bounds come from, for messages and docs.
    low_ok : bool  Whether ``low`` itself is possible (e.g. t_ep = 0).
    """

    unit: str
    low: float
    high: float
    usual_low: float
    usual_high: float
    why: str
    low_ok: bool = False


_SPEED = (
    "m/s",
    0.0,
    340.0,
    1.0,
    102.0,
    "the IPM's air is incompressible: below ~0.3 Mach (~100 m/s) it holds; Mach 1 is impossible",
)
#: input name (API keyword) -> Limits
ENVELOPE: dict[str, Limits] = {
    "weight": Limits(
        "N",
        1.0,
        1e7,
        20.0,
        2e5,
        "from a ~2 kg test payload to ~20 t of cargo; under ~100 g or over 1000 t is none",
    ),
    "mass": Limits(
        "kg", 0.1, 1e6, 2.0, 2e4, "from a ~2 kg test payload to ~20 t of cargo; 100 g is none"
    ),
    "gravity": Limits("m/s^2", 0.0, 100.0, 9.76, 9.84, "Earth's surface gravity is 9.78-9.83"),
    "density": Limits(
        "kg/m^3",
        1e-5,
        2.0,
        0.003,
        1.6,
        "Earth's air: ~1.5 at a cold sea level, 0.004 at 39 km (the highest jumps), 1.6e-5 at "
        "81 km (the top of the ISA)",
    ),
    "altitude": Limits(
        "m", -610.0, 81020.0, -500.0, 40000.0, "ICAO atmosphere; the highest jumps ~41 km", True
    ),
    "temperature_offset": Limits(
        "K", -100.0, 100.0, -40.0, 40.0, "observed deviations from the ISA are within ~40 K", True
    ),
    "v0": Limits(*_SPEED),
    "v_ff": Limits(*_SPEED),
    "t_ep": Limits(
        "s", 0.0, 100.0, 0.0, 10.0, "early pressurization lasts ~0.3-3 s (the paper)", True
    ),
    "k": Limits("", 0.0, 1e3, 1e-3, 10.0, "the paper's K are ~0.01-0.2 (Eq. 7, Table 1)", True),
    "sigma0": Limits("m^2", 0.0, 1e4, 0.05, 200.0, "drag area at line stretch: 5-8 slider areas"),
    "sigma_f": Limits("m^2", 0.0, 1e5, 1.0, 5000.0, "C_D(t_f) 2-3 times canopies of ~1-2000 m^2"),
    "dsigma0": Limits("m^2/s", 0.0, 1e5, 0.0, 1e3, "initial drag-area rate", True),
    "area": Limits("m^2", 0.0, 4e4, 0.5, 2000.0, "ram-air canopies of ~5 to ~2000 m^2"),
    "cd_final": Limits("", 0.0, 10.0, 1.5, 3.5, "the paper: C_D(t_f) is 2-3"),
    "slider_area": Limits("m^2", 0.0, 1e3, 0.01, 30.0, "sliders of ~0.1-5 m^2"),
    "sigma0_factor": Limits("", 0.0, 100.0, 3.0, 10.0, "the paper: Sigma0 is 5-8 slider areas"),
}

#: Relative deviation of W/m from the gravity that is refused (possible) / warned (usual).
GRAVITY_TOLERANCE = 0.10
GRAVITY_USUAL_TOLERANCE = 0.01

#: Usual range of the dimensionless parameters: the universal map's declared domain, where the
#: single solve, the batch solver and the map were checked against each other.
DIMENSIONLESS_USUAL = {
    "R_p": (10.0, 1e6),
    "Z0": (0.02, 20.0),
    "Sigma_f/Sigma0": (1.5, 250.0),
}


def _fmt(value: float, unit: str) -> str:
    return f"{value:.6g} {unit}".rstrip()


def check(name: str, value: float, field: str | None = None) -> str | None:
    """Check one SI value against its envelope.

    Parameters
    ----------
    name : str  Input name, a key of :data:`ENVELOPE`.
    value : float  The value [SI unit of its Limits].
    field : str, optional  The option or key the user typed (default ``name``), for messages.

    Returns
    -------
    str or None  A warning when the value is possible but unusual, else None.

    Raises
    ------
    InputError  When the value is not finite or outside the possible range.
    """
    lim = ENVELOPE[name]
    field = field or name
    value = float(value)
    lo_sym = ">=" if lim.low_ok else ">"
    if not math.isfinite(value):
        raise InputError(field, f"must be a finite number, got {value}")
    too_low = value < lim.low if lim.low_ok else value <= lim.low
    if too_low or value > lim.high:
        raise InputError(
            field,
            f"{_fmt(value, lim.unit)} is impossible: the accepted range is {lo_sym} "
            f"{_fmt(lim.low, lim.unit)} and <= {_fmt(lim.high, lim.unit)} ({lim.why})",
        )
    if not lim.usual_low <= value <= lim.usual_high:
        return (
            f"{field} {_fmt(value, lim.unit)} is outside the usual range "
            f"{lim.usual_low:g}-{_fmt(lim.usual_high, lim.unit)} ({lim.why}): check it"
        )
    return None


def check_all(values: dict[str, tuple[float | None, str]]) -> list[str]:
    """:func:`check` every ``name -> (value, field)`` whose value is not None; the warnings."""
    out = []
    for name, (value, field) in values.items():
        if value is not None:
            w = check(name, value, field)
            if w:
                out.append(w)
    return out


def check_gravity(
    weight: float, mass: float, gravity: float = G0, field: str = "mass", gravity_field: str = ""
) -> str | None:
    """Check that W/m agrees with the gravity (within :data:`GRAVITY_TOLERANCE`).

    Parameters
    ----------
    weight : float  Weight [N].
    mass : float  Mass [kg].
    gravity : float  The local gravity [m/s^2] (default standard gravity G0).
    field : str  Option named in the message (the mass, usually).
    gravity_field : str  How the gravity was given, for the message ("" for the default).

    Returns a warning when the deviation exceeds :data:`GRAVITY_USUAL_TOLERANCE`.
    """
    g = weight / mass
    dev = g / gravity - 1.0
    src = gravity_field or "standard gravity (give --gravity for another)"
    if not math.isfinite(dev) or abs(dev) > GRAVITY_TOLERANCE:
        raise InputError(
            field,
            f"weight / mass = {g:.6g} m/s^2 disagrees with the gravity {gravity:.6g} m/s^2 of "
            f"{src} by more than {GRAVITY_TOLERANCE:.0%}: give a mass and a weight that match",
        )
    if abs(dev) > GRAVITY_USUAL_TOLERANCE:
        return (
            f"weight / mass = {g:.6g} m/s^2 differs from the gravity {gravity:.6g} m/s^2 by "
            f"{dev:+.1%}: check --weight and {field}"
        )
    return None


def check_dimensionless(r_p: float, z0: float, sigma_ratio: float) -> list[str]:
    """Warnings for dimensionless parameters outside :data:`DIMENSIONLESS_USUAL`."""
    out = []
    for name, value in (("R_p", r_p), ("Z0", z0), ("Sigma_f/Sigma0", sigma_ratio)):
        lo, hi = DIMENSIONLESS_USUAL[name]
        if not lo <= value <= hi:
            out.append(
                f"{name} = {value:.4g} is outside {lo:g}-{hi:g}, the range over which chute's "
                "solvers were checked against each other"
            )
    return out


def table() -> list[dict]:
    """The envelope as rows (for docs and ``--help``)."""
    return [
        {
            "input": name,
            "unit": lim.unit,
            "possible": [lim.low, lim.high],
            "usual": [lim.usual_low, lim.usual_high],
            "why": lim.why,
        }
        for name, lim in ENVELOPE.items()
    ]
