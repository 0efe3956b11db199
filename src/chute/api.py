"""The library face of chute: one function per ``chute`` command.

>>> from chute import api
>>> sim = api.simulate(weight="205 lbf", altitude="4000 ft", v_ff="176 ft/s", t_ep="1.18 s")
>>> round(sim.solution.a_max_g, 2)  # doctest: +SKIP
4.65

Conventions, the same for every function here:

- **Keyword inputs only.** Dimensional inputs are strings with units (``"205 lbf"``) or pint
  Quantities; a bare number for a dimensional input is refused. Dimensionless inputs (K, C_D,
  counts, seeds) are plain numbers. A few inputs are SI floats under an ``_si`` name where that
  is the documented convention.
- **Defaults live here**, in each function's signature (``None``: taken from the canopy catalog
  or the paper's reference deployment, see :mod:`chute.catalog`); ``chute COMMAND --help`` reads
  them from here.
- **Errors** are :class:`chute.errors.InputError` with ``field`` the keyword's name (an unknown
  keyword included: ``simulate(foo=1)`` names ``foo``), and :class:`chute.errors.ModelError` when
  the model cannot reach its end state.
- **Results** are objects with ``to_dict()`` (exactly the JSON that ``chute COMMAND --json``
  prints, SI units in the key names), ``to_frame()`` where the result is tabular (pandas) and
  ``plot(ax=...)`` where the command draws a figure.

The CLI (:mod:`chute.cli`) and the web page (:mod:`chute.web`) are thin shells over these
functions; nothing in the library imports either. Heavy modules are imported inside each
function so that ``import chute.api`` stays cheap.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from typing import Any, TypeVar

from chute.errors import InputError

F = TypeVar("F", bound=Callable[..., Any])

#: command name (as typed after ``chute``) -> function of this module
COMMANDS: dict[str, str] = {}


def command(name: str | None = None) -> Callable[[F], F]:
    """Register a function of this module as the library twin of ``chute NAME``.

    The wrapper refuses positional arguments and unknown keywords with an :class:`InputError`
    naming the keyword (not Python's ``TypeError``), so that a typo in a notebook reads like a
    typo on the command line.
    """

    def wrap(func: F) -> F:
        sig = inspect.signature(func)
        allowed = [p for p in sig.parameters if not p.startswith("_")]

        @functools.wraps(func)
        def checked(*args: Any, **kwargs: Any) -> Any:
            if args:
                raise InputError(
                    allowed[0] if allowed else func.__name__,
                    f"chute.api.{func.__name__} takes keyword inputs only, e.g. "
                    f"{func.__name__}({', '.join(f'{a}=...' for a in allowed[:2])})",
                )
            for key in kwargs:
                if key not in sig.parameters:
                    raise InputError(
                        key,
                        f"unknown input of chute.api.{func.__name__}; expected one of {allowed}",
                    )
            return func(**kwargs)

        COMMANDS[name or func.__name__.replace("_", "-")] = func.__name__
        return checked  # type: ignore[return-value]

    return wrap


def defaults(func: Callable[..., Any]) -> dict[str, Any]:
    """The default of every keyword of a ``chute.api`` function (what ``--help`` shows)."""
    sig = inspect.signature(inspect.unwrap(func))
    return {n: p.default for n, p in sig.parameters.items() if p.default is not inspect._empty}


# --------------------------------------------------------------------------------------------
# simulate, v0, canopies
# --------------------------------------------------------------------------------------------

#: keywords of the IPM scenario (:func:`chute.scenario.resolve_inputs`), shared by the commands
SCENARIO_KEYWORDS: tuple[str, ...] = (
    "canopy",
    "weight",
    "mass",
    "density",
    "altitude",
    "temperature_offset",
    "v0",
    "v_ff",
    "t_ep",
    "k",
    "sigma0",
    "sigma_f",
    "dsigma0",
    "area",
    "cd_final",
    "slider_area",
    "sigma0_factor",
    "gravity",
)

#: keywords of the whole-opening model (``model="sequence"``), with their defaults
SEQUENCE_KEYWORDS: tuple[str, ...] = (
    "canopy_mass",
    "line_frequency",
    "line_ea",
    "line_damping",
    "path_angle",
    "glide_ratio",
    "snatch_speed",
    "line_length",
    "apparent_mass_coeff",
    "payload_drag_area",
    "glide_sink",
    "glide_tau",
    "glide_duration",
    "fill_time",
    "rigid_lines",
)


def _given(values: dict[str, Any], names: tuple[str, ...]) -> dict[str, Any]:
    """The keywords among ``names`` that were given (not None)."""
    return {n: values[n] for n in names if values.get(n) is not None}


@command()
def simulate(
    *,
    model: str = "ipm",
    canopy: Any = None,
    weight: Any = None,
    mass: Any = None,
    density: Any = None,
    altitude: Any = None,
    temperature_offset: Any = None,
    v0: Any = None,
    v_ff: Any = None,
    t_ep: Any = None,
    k: Any = None,
    sigma0: Any = None,
    sigma_f: Any = None,
    dsigma0: Any = None,
    area: Any = None,
    cd_final: Any = None,
    slider_area: Any = None,
    sigma0_factor: Any = None,
    gravity: Any = None,
    canopy_mass: Any = None,
    line_frequency: Any = None,
    line_ea: Any = None,
    line_damping: Any = None,
    path_angle: Any = None,
    glide_ratio: Any = None,
    snatch_speed: Any = None,
    line_length: Any = None,
    apparent_mass_coeff: Any = None,
    payload_drag_area: Any = None,
    glide_sink: Any = None,
    glide_tau: Any = None,
    glide_duration: Any = None,
    fill_time: Any = None,
    rigid_lines: bool | None = None,
):
    """Solve one opening: ``chute simulate``.

    Parameters
    ----------
    model : str
        ``"ipm"`` (default): the paper's slider-descent stage (Eqs. 1 and 6) from v0, with v0 by
        Eq. 8 from ``v_ff`` and ``t_ep``. ``"sequence"``: the whole opening (line stretch,
        snatch, early pressurization, slider descent, glide) as two bodies on elastic lines.
    canopy, weight, mass, density, altitude, temperature_offset, v0, v_ff, t_ep, k, sigma0,
    sigma_f, dsigma0, area, cd_final, slider_area, sigma0_factor, gravity
        The scenario (:func:`chute.scenario.resolve_inputs`): quantities with units, K and C_D
        dimensionless; a value not given comes from the canopy (default the Sabre 150 reference
        deployment of the paper's size-scaling study).
    canopy_mass, line_frequency, line_ea, line_damping, path_angle, glide_ratio, snatch_speed,
    line_length, apparent_mass_coeff, payload_drag_area, glide_sink, glide_tau, glide_duration,
    fill_time, rigid_lines
        ``model="sequence"`` only (:func:`chute.opening_scenario.resolve_opening`, defaults in
        docs/sequence.md); refused with ``model="ipm"``.

    Returns
    -------
    chute.simulation.Simulation (``model="ipm"``) or chute.opening_scenario.OpeningSimulation
    (``model="sequence"``); both have ``to_dict()``, ``to_frame()`` and ``plot(ax=...)``.
    """
    values = locals()
    scenario = _given(values, SCENARIO_KEYWORDS)
    sequence = _given(values, SEQUENCE_KEYWORDS)
    if model not in ("ipm", "sequence"):
        raise InputError("model", f"must be 'ipm' or 'sequence', got {model!r}")
    if model == "sequence":
        from chute.opening_scenario import simulate_opening

        return simulate_opening(**scenario, **sequence)
    if sequence:
        raise InputError(next(iter(sequence)), "applies to model 'sequence' only")
    from chute.simulation import simulate as simulate_ipm

    return simulate_ipm(**scenario)


@command()
def v0(
    *,
    v_ff: Any,
    t_ep: Any,
    sigma0: Any,
    weight: Any,
    mass: Any = None,
    density: Any = None,
    altitude: Any = None,
    temperature_offset: Any = None,
):
    """The speed at the start of slider descent by Eq. 8: ``chute v0``.

    Parameters
    ----------
    v_ff : quantity  Free-fall speed at deployment [e.g. "176 ft/s"].
    t_ep : quantity  Early-pressurization time [e.g. "1.18 s"].
    sigma0 : quantity  Drag area during early pressurization [e.g. "20 ft^2"].
    weight : quantity  Total weight [e.g. "205 lbf"].
    mass : quantity, optional  Total mass; default weight / 9.80665 m/s^2.
    density, altitude : quantity  Air density, or the altitude MSL for the ISA (one of them).
    temperature_offset : quantity, optional  ISA temperature deviation, with ``altitude``.

    Returns
    -------
    chute.scenario.EarlyPressurization  v0 and v_T [m/s], with ``to_dict()``.
    """
    from chute.scenario import early_pressurization

    if density is None and altitude is None:
        raise InputError("density", "give density or altitude")
    return early_pressurization(**_given(locals(), tuple(inspect.signature(v0).parameters)))


@command()
def canopies():
    """The canopy catalog (the paper's Table 1 with chute's assumptions): ``chute canopies``.

    Returns
    -------
    chute.catalog.Catalog  The canopies, each value with its provenance; ``to_dict()`` is the
    list ``chute canopies --json`` prints, ``to_frame()`` one row a canopy.
    """
    from chute.catalog import catalog

    return catalog()


# --------------------------------------------------------------------------------------------
# compare
# --------------------------------------------------------------------------------------------


@command()
def compare(
    *,
    canopy: Any = None,
    weight: Any = None,
    mass: Any = None,
    density: Any = None,
    altitude: Any = None,
    temperature_offset: Any = None,
    v0: Any = None,
    v_ff: Any = None,
    t_ep: Any = None,
    k: Any = None,
    sigma0: Any = None,
    sigma_f: Any = None,
    dsigma0: Any = None,
    area: Any = None,
    cd_final: Any = None,
    slider_area: Any = None,
    sigma0_factor: Any = None,
    gravity: Any = None,
    n_fill: Any = None,
    j: Any = None,
    c_x: Any = None,
    canopy_type: str = "ram-air",
    fill_fraction: Any = 1.0,
    onset_filter: Any = "3 Hz",
    limit_opening_time: Any = None,
    limit_altitude_loss: Any = None,
    riser: Any = None,
    flysight: Any = None,
    sensor: Any = None,
    payload_mass: Any = None,
):
    """The IPM beside Pflanz, Knacke and the power-law inflation: ``chute compare``.

    Parameters
    ----------
    canopy, weight, mass, density, altitude, temperature_offset, v0, v_ff, t_ep, k, sigma0,
    sigma_f, dsigma0, area, cd_final, slider_area, sigma0_factor, gravity
        The scenario, as in :func:`simulate`; ``area`` is also the canopy area S_0 of the
        classical nominal diameter D_0 = sqrt(4 S_0/pi) (default: the catalog canopy's area).
    n_fill : number, optional
        Canopy fill constant n [-], t_f = n D_0 / v_s (default: the Knacke table's).
    j : number, optional
        Drag-area growth exponent [-] (default: the table's; 2 for ram-air).
    c_x : number, optional
        Opening-force coefficient C_x [-] (default: the table's).
    canopy_type : str
        Knacke table entry; ``"ram-air"`` uses the flat circular entry (an assumption).
    fill_fraction : number
        The opening ends when the drag area reaches this fraction of Sigma_f [-], in (0, 1].
    onset_filter : quantity
        Low-pass cutoff of the filtered onset rate [e.g. "3 Hz"].
    limit_opening_time, limit_altitude_loss : quantity, optional
        Your limits [e.g. "3 s", "300 ft"]; the human-factors metrics say whether each is met.
    riser : path, optional
        A riser-load CSV (as ``chute fit``) put beside the models as the measured opening.
    flysight : path, optional
        A FlySight TRACK.CSV as the measured opening (not with ``riser``).
    sensor : path, optional
        A FlySight 2 SENSOR.CSV, with ``flysight``.
    payload_mass : quantity, optional
        The mass on the risers, with ``riser`` [e.g. "80 kg"].

    Returns
    -------
    chute.studies.compare.Comparison
        The four methods, the IPM's equivalent classical constants and the human-factors
        metrics; ``to_dict()``, ``to_frame()`` (one row a method) and ``plot(ax=...)``.
    """
    values = locals()
    from chute.studies.compare import comparison

    return comparison(
        scenario=_given(values, SCENARIO_KEYWORDS),
        **{
            name: values[name]
            for name in inspect.signature(compare).parameters
            if name not in SCENARIO_KEYWORDS
        },
    )


# --------------------------------------------------------------------------------------------
# dispersion, design
# --------------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------------
# sweep, scaling, universal, design_map
# --------------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------------
# size_scaling, k_scaling
# --------------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------------
# fit, synth
# --------------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------------
# flysight
# --------------------------------------------------------------------------------------------
