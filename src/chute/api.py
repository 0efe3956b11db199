"""The library face of chute: one function per ``chute`` command.

>>> from chute import api
>>> sim = api.simulate(weight="205 lbf", altitude="4000 ft", v_ff="176 ft/s", t_ep="1.18 s")
>>> round(sim.solution.a_max_g, 2)  # doctest: +SKIP
4.65

Conventions, the same for every function here:

- **Keyword inputs only**, each written in the function's signature with its type (an editor, a
  type checker and :func:`inspect.signature` see them; chute ships ``py.typed``). Dimensional
  inputs are :data:`~chute.units.QuantityLike`: strings with units (``"205 lbf"``) or pint
  Quantities of any registry; a bare number for a dimensional input is refused. Dimensionless
  inputs (K, C_D, counts, seeds) are plain numbers (numpy scalars included).
- **One scenario.** The commands that model an opening take the fields of
  :class:`chute.scenario.Scenario` as keywords (``canopy``, ``weight``, ... ``gravity``), and a
  whole record as ``scenario=``; a keyword given beside the record wins over its field.
  ``area`` is the canopy's planform area S in every command (the size laws resize the canopy).
- **Defaults live here**, in each signature. ``None`` means "from the canopy catalog or the
  paper's reference deployment" (:func:`chute.scenario.reference_defaults`); :func:`defaults`
  gives each keyword's effective default and ``chute COMMAND --help`` reads them from here.
- **Errors** are :class:`chute.errors.InputError` with ``field`` the keyword's name: a bad value,
  an unknown keyword (``simulate(foo=1)`` names ``foo``), a missing required one, a positional
  argument; and :class:`chute.errors.ModelError` when the model cannot reach its end state.
- **Results** follow one protocol (:mod:`chute.core.results`): ``to_dict()`` (a dict: the JSON
  of ``chute COMMAND --json``, SI units in the key names; the three commands whose JSON is a
  list print the dict's one list field), ``to_frame()`` (pandas), ``plot(ax=None)`` (one Axes,
  or the result's ``PANELS`` sequence; one Axes gets the main panel) and ``save(path)`` (png,
  pdf or svg from the suffix, written atomically).
- **Renamed keywords** keep their old name for one release, with a ``DeprecationWarning``:
  ``size_scaling(sigma=)`` is ``scale``, ``synth(out=)`` is ``output`` and ``synth(flysight=DIR)``
  is ``output=DIR, format="flysight"``, ``fit(k=)`` is ``k_start``.

The command line (the ``cli`` package) and the web page (``web``) are thin shells over these
functions; nothing in the library imports either. Heavy modules are imported inside each
function so that ``import chute.api`` stays cheap.
"""

from __future__ import annotations

import functools
import inspect
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, Literal, ParamSpec, TypeVar, cast

from chute.errors import InputError

if TYPE_CHECKING:
    from pathlib import Path

    from chute.catalog import Catalog
    from chute.core.universal import UniversalTable
    from chute.flysight.population import PopulationReport
    from chute.flysight.report import FlysightReport
    from chute.flysight.synth.write import FlysightSynthResult
    from chute.io.files import FileSource
    from chute.opening_scenario import OpeningSimulation
    from chute.riser.fit_results import RiserFit, SequenceFitResult
    from chute.riser.synth import SynthResult
    from chute.scenario import EarlyPressurization, Scenario
    from chute.simulation import Simulation
    from chute.studies.compare import Comparison
    from chute.studies.design_map import DesignMap, ScalingView
    from chute.studies.dispersion.design import DesignResult
    from chute.studies.dispersion.run import DispersionResult
    from chute.studies.scaling.fit import ScalingResult
    from chute.studies.scaling.k import KScalingStudy
    from chute.studies.scaling.size import SizeScalingResult
    from chute.studies.sweep import SweepResult
    from chute.units import NumberLike, QuantityLike

    PathLike = str | Path

P = ParamSpec("P")
R = TypeVar("R")

#: command name (as typed after ``chute``) -> function of this module
COMMANDS: dict[str, str] = {}


def command(
    name: str | None = None,
    *,
    aliases: Mapping[str, tuple[str, Mapping[str, Any]]] | None = None,
    refused: Mapping[str, str] | None = None,
    config: bool = False,
) -> Callable[[Callable[P, R]], Callable[P, R]]:
    """Register a function of this module as the library twin of ``chute NAME``.

    The function's own signature is its published one (``functools.wraps``: an editor, a type
    checker and :func:`inspect.signature` all see the source's). The wrapper turns Python's
    ``TypeError`` for a positional argument, an unknown or a missing keyword into an
    :class:`InputError` naming the keyword, so that a typo in a notebook reads like a typo on the
    command line.

    Parameters
    ----------
    name : str, optional  The command's name (default: the function's, ``_`` as ``-``).
    aliases : mapping, optional  Deprecated keyword -> (its new keyword, keywords it implies):
        the old name still works for one release, with a DeprecationWarning.
    refused : mapping, optional  Keyword -> why this command does not take it (a scenario field
        that the command computes, e.g. ``size_scaling``'s v0 from Eq. 8).
    config : bool  A TOML file (the keyword ``config``) gives the keywords a call leaves out
        (:func:`chute.studies.dispersion.inputs.config_keywords`); the keywords given win.
    """

    def wrap(func: Callable[P, R]) -> Callable[P, R]:
        sig = inspect.signature(func)
        params = sig.parameters
        required = [n for n, p in params.items() if p.default is inspect.Parameter.empty]

        @functools.wraps(func)
        def checked(*args: P.args, **kwargs: P.kwargs) -> R:
            if args:
                raise InputError(
                    next(iter(params), func.__name__),
                    f"chute.api.{func.__name__} takes keyword inputs only, e.g. "
                    f"{func.__name__}({', '.join(f'{a}=...' for a in list(params)[:2])})",
                )
            given: dict[str, Any] = dict(kwargs)
            for old, (new, implied) in (aliases or {}).items():
                if old in given:
                    _deprecated(func.__name__, old, new, implied)
                    if new in given and given[new] is not None:
                        raise InputError(old, f"give {new} (the new name of {old}), not both")
                    given[new] = given.pop(old)
                    given.update(implied)
            for key in given:
                if key in (refused or {}):
                    raise InputError(key, (refused or {})[key])
                if key not in params:
                    raise InputError(
                        key,
                        f"unknown input of chute.api.{func.__name__}; expected one of "
                        f"{list(params)}",
                    )
            if config:
                given = _with_config(given, params)
            missing = [n for n in required if n not in given]
            if missing:
                raise InputError(
                    missing[0],
                    f"is required: chute.api.{func.__name__} needs {', '.join(missing)}",
                )
            return cast("Callable[..., R]", func)(**given)

        COMMANDS[name or func.__name__.replace("_", "-")] = func.__name__
        return checked

    return wrap


def _deprecated(func: str, old: str, new: str, implied: Mapping[str, Any]) -> None:
    also = "".join(f", {k}={v!r}" for k, v in implied.items())
    warnings.warn(
        f"chute.api.{func}({old}=...) is deprecated and will be removed in the next release: "
        f"use {new}=...{also}",
        DeprecationWarning,
        stacklevel=3,
    )


def _with_config(kwargs: dict[str, Any], names: Mapping[str, Any]) -> dict[str, Any]:
    """The keywords of a call with those that the TOML file ``config`` gives (and the call
    leaves out, or gives as None) added (see :func:`chute.studies.dispersion.inputs.load_config`);
    the file is read through the call's ``files`` source (default the file system)."""
    path = kwargs.get("config")
    if path is None:
        return kwargs
    from chute.studies.dispersion.inputs import config_keywords

    from_file = config_keywords(path, SCENARIO_KEYWORDS, files=kwargs.get("files"))
    return {
        **{k: v for k, v in from_file.items() if k in names},
        **{k: v for k, v in kwargs.items() if v is not None},
    }


def defaults(func: Callable[..., Any]) -> dict[str, Any]:
    """The default of every keyword of a ``chute.api`` function, as ``--help`` shows it.

    In a command that takes a scenario (its ``scenario`` keyword), a scenario keyword whose
    signature default is None (filled from the catalog) has here the value used when it is not
    given with the default canopy, the paper's Sabre 150 reference deployment
    (:func:`chute.scenario.reference_defaults`: ``weight`` "205 lbf", ``k`` 0.0786, ...); every
    other keyword its signature default (``sweep``'s ``weight`` is a range, ``v0``'s ``density``
    has no default: they stay None).
    """
    params = inspect.signature(func).parameters
    out = {n: p.default for n, p in params.items() if p.default is not inspect.Parameter.empty}
    if "scenario" in params:
        from chute.scenario import reference_defaults

        ref = reference_defaults()
        out.update({n: ref[n] for n, v in out.items() if v is None and n in ref})
    return out


def _scenario(values: Mapping[str, Any], without: tuple[str, ...] = ()) -> dict[str, Any]:
    """The scenario of an api call: its ``scenario`` record (if any) with the scenario keywords
    given beside it put in; the fields given, less ``without`` (refused with a message naming
    the command when the record holds one)."""
    from chute.scenario import Scenario

    record = values.get("scenario")
    if record is not None and not isinstance(record, Scenario):
        raise InputError("scenario", f"expected a chute.scenario.Scenario, got {record!r:.60}")
    merged = (record or Scenario()).with_values(dict(values))
    if record is not None:
        for name in without:
            if getattr(record, name) is not None:
                raise InputError(name, "is not an input of this command (see its docstring)")
    return merged.given(without=without)


#: keywords of the IPM scenario: the fields of :class:`chute.scenario.Scenario`, in order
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

#: keywords of the whole-opening model (``model="sequence"``)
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

#: scenario keywords of ``synth`` (the scenario but v0 and dsigma0)
RISER_SCENARIO_KEYWORDS: tuple[str, ...] = tuple(
    n for n in SCENARIO_KEYWORDS if n not in ("v0", "dsigma0")
)

#: scenario keywords of ``fit`` (those of ``synth`` but t_ep, which is measured; its ``k`` is
#: the keyword ``k_start``, the start value of the fitted K)
FIT_SCENARIO_KEYWORDS: tuple[str, ...] = tuple(n for n in RISER_SCENARIO_KEYWORDS if n != "t_ep")

#: keywords of the whole-opening model that ``fit`` takes with ``model="sequence"``
FIT_SEQUENCE_KEYWORDS: tuple[str, ...] = tuple(
    n for n in SEQUENCE_KEYWORDS if n != "line_frequency"
)


def _given(values: Mapping[str, Any], names: tuple[str, ...]) -> dict[str, Any]:
    """The keywords among ``names`` that were given (not None)."""
    return {n: values[n] for n in names if values.get(n) is not None}


# --------------------------------------------------------------------------------------------
# simulate, v0, canopies
# --------------------------------------------------------------------------------------------


@command()
def simulate(
    *,
    model: Literal["ipm", "sequence"] = "ipm",
    scenario: Scenario | None = None,
    canopy: str | None = None,
    weight: QuantityLike | None = None,
    mass: QuantityLike | None = None,
    density: QuantityLike | None = None,
    altitude: QuantityLike | None = None,
    temperature_offset: QuantityLike | None = None,
    v0: QuantityLike | None = None,
    v_ff: QuantityLike | None = None,
    t_ep: QuantityLike | None = None,
    k: NumberLike | None = None,
    sigma0: QuantityLike | None = None,
    sigma_f: QuantityLike | None = None,
    dsigma0: QuantityLike | None = None,
    area: QuantityLike | None = None,
    cd_final: NumberLike | None = None,
    slider_area: QuantityLike | None = None,
    sigma0_factor: NumberLike | None = None,
    gravity: QuantityLike | None = None,
    canopy_mass: QuantityLike | None = None,
    line_frequency: QuantityLike | None = None,
    line_ea: QuantityLike | None = None,
    line_damping: NumberLike | None = None,
    path_angle: QuantityLike | None = None,
    glide_ratio: NumberLike | None = None,
    snatch_speed: QuantityLike | None = None,
    line_length: QuantityLike | None = None,
    apparent_mass_coeff: NumberLike | None = None,
    payload_drag_area: QuantityLike | None = None,
    glide_sink: QuantityLike | None = None,
    glide_tau: QuantityLike | None = None,
    glide_duration: QuantityLike | None = None,
    fill_time: QuantityLike | None = None,
    rigid_lines: bool | None = None,
) -> Simulation | OpeningSimulation:
    """Solve one opening: ``chute simulate``.

    Parameters
    ----------
    model : {"ipm", "sequence"}
        ``"ipm"`` (default): the paper's slider-descent stage (Eqs. 1 and 6) from v0, with v0 by
        Eq. 8 from ``v_ff`` and ``t_ep``. ``"sequence"``: the whole opening (line stretch,
        snatch, early pressurization, slider descent, glide) as two bodies on elastic lines.
    scenario : chute.scenario.Scenario, optional
        A whole scenario record; the keywords below, where given, win over its fields.
    canopy, weight, mass, density, altitude, temperature_offset, v0, v_ff, t_ep, k, sigma0, sigma_f, dsigma0, area, cd_final, slider_area, sigma0_factor, gravity
        The scenario (:class:`chute.scenario.Scenario`: quantities with units, K and C_D
        dimensionless); a value not given comes from the canopy (default the Sabre 150
        reference deployment of the paper's size-scaling study: 205 lbf, 0.00211 slug/ft^3,
        v_ff 176 ft/s, t_ep 1.18 s, Sigma0 20 ft^2, Sigma_f 375 ft^2, K 0.0786).
    canopy_mass, line_frequency, line_ea, line_damping, path_angle, glide_ratio, snatch_speed, line_length, apparent_mass_coeff, payload_drag_area, glide_sink, glide_tau, glide_duration, fill_time, rigid_lines
        ``model="sequence"`` only (:func:`chute.opening_scenario.resolve_opening`, defaults in
        docs/sequence.md); refused with ``model="ipm"``.

    Returns
    -------
    chute.simulation.Simulation (``model="ipm"``) or chute.opening_scenario.OpeningSimulation
    (``model="sequence"``).
    """
    values = locals()
    given = _scenario(values)
    sequence = _given(values, SEQUENCE_KEYWORDS)
    if model not in ("ipm", "sequence"):
        raise InputError("model", f"must be 'ipm' or 'sequence', got {model!r}")
    if model == "sequence":
        from chute.opening_scenario import simulate_opening

        return simulate_opening(**given, **sequence)
    if sequence:
        raise InputError(next(iter(sequence)), "applies to model 'sequence' only")
    from chute.simulation import simulate as simulate_ipm

    return simulate_ipm(**given)


@command()
def v0(
    *,
    v_ff: QuantityLike,
    t_ep: QuantityLike,
    sigma0: QuantityLike,
    weight: QuantityLike,
    mass: QuantityLike | None = None,
    density: QuantityLike | None = None,
    altitude: QuantityLike | None = None,
    temperature_offset: QuantityLike | None = None,
) -> EarlyPressurization:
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
def canopies() -> Catalog:
    """The canopy catalog (the paper's Table 1 with chute's assumptions): ``chute canopies``.

    Returns
    -------
    chute.catalog.Catalog  The canopies, each value with its provenance, and beside each the
    a_max of its reference deployment and what the size laws predict from the Sabre 150 (with
    the reason for a difference: :func:`chute.studies.canopies.size_law_check`); ``to_dict()``
    holds them under ``"canopies"`` (``chute canopies --json`` prints that list),
    ``to_frame()`` one row a canopy.
    """
    from chute.studies.canopies import checked_catalog

    return checked_catalog()


# --------------------------------------------------------------------------------------------
# compare
# --------------------------------------------------------------------------------------------


@command()
def compare(
    *,
    scenario: Scenario | None = None,
    canopy: str | None = None,
    weight: QuantityLike | None = None,
    mass: QuantityLike | None = None,
    density: QuantityLike | None = None,
    altitude: QuantityLike | None = None,
    temperature_offset: QuantityLike | None = None,
    v0: QuantityLike | None = None,
    v_ff: QuantityLike | None = None,
    t_ep: QuantityLike | None = None,
    k: NumberLike | None = None,
    sigma0: QuantityLike | None = None,
    sigma_f: QuantityLike | None = None,
    dsigma0: QuantityLike | None = None,
    area: QuantityLike | None = None,
    cd_final: NumberLike | None = None,
    slider_area: QuantityLike | None = None,
    sigma0_factor: NumberLike | None = None,
    gravity: QuantityLike | None = None,
    n_fill: NumberLike | None = None,
    j: NumberLike | None = None,
    c_x: NumberLike | None = None,
    canopy_type: str = "ram-air",
    fill_fraction: NumberLike = 1.0,
    onset_filter: QuantityLike = "3 Hz",
    limit_opening_time: QuantityLike | None = None,
    limit_altitude_loss: QuantityLike | None = None,
    riser: PathLike | None = None,
    flysight: PathLike | None = None,
    sensor: PathLike | None = None,
    payload_mass: QuantityLike | None = None,
) -> Comparison:
    """The IPM beside Pflanz, Knacke and the power-law inflation: ``chute compare``.

    Parameters
    ----------
    scenario : chute.scenario.Scenario, optional  A whole scenario (the keywords below win).
    canopy, weight, mass, density, altitude, temperature_offset, v0, v_ff, t_ep, k, sigma0, sigma_f, dsigma0, area, cd_final, slider_area, sigma0_factor, gravity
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
        metrics; ``to_dict()``, ``to_frame()`` (one row a method) and ``plot(ax=None)``.
    """
    values = locals()
    options = {n: values[n] for n in _COMPARE_OPTIONS}
    from chute.studies.compare import comparison

    return comparison(scenario=_scenario(values), **options)


#: :func:`compare`'s classical-method and human-factors keywords (the web's methods tab's
#: fields besides the scenario); with the measured opening's, all it passes on
COMPARE_METHOD_OPTIONS: tuple[str, ...] = (
    "n_fill",
    "j",
    "c_x",
    "canopy_type",
    "fill_fraction",
    "onset_filter",
    "limit_opening_time",
    "limit_altitude_loss",
)
_COMPARE_OPTIONS = COMPARE_METHOD_OPTIONS + ("riser", "flysight", "sensor", "payload_mass")


# --------------------------------------------------------------------------------------------
# dispersion, design
# --------------------------------------------------------------------------------------------


@command(config=True)
def dispersion(
    *,
    scenario: Scenario | None = None,
    canopy: str | None = None,
    weight: QuantityLike | None = None,
    mass: QuantityLike | None = None,
    density: QuantityLike | None = None,
    altitude: QuantityLike | None = None,
    temperature_offset: QuantityLike | None = None,
    v0: QuantityLike | None = None,
    v_ff: QuantityLike | None = None,
    t_ep: QuantityLike | None = None,
    k: NumberLike | None = None,
    sigma0: QuantityLike | None = None,
    sigma_f: QuantityLike | None = None,
    dsigma0: QuantityLike | None = None,
    area: QuantityLike | None = None,
    cd_final: NumberLike | None = None,
    slider_area: QuantityLike | None = None,
    sigma0_factor: NumberLike | None = None,
    gravity: QuantityLike | None = None,
    n: int = 10_000,
    seed: int = 0,
    limit: QuantityLike | Sequence[QuantityLike] = (),
    rank_correlation: Sequence[str] | Mapping[str, float] | None = None,
    config: PathLike | None = None,
    chunk_size: int = 1 << 20,
    sensitivity_n: int = 1 << 14,
    human_n: int = 500,
    altitude_loss: bool = True,
    scheduler: str | None = None,
    scheduler_timeout: QuantityLike = "30 s",
    progress: bool | Callable[[int], None] | None = None,
    files: FileSource | None = None,
) -> DispersionResult:
    """Monte Carlo of a scenario whose inputs may hold distributions: ``chute dispersion``.

    Parameters
    ----------
    scenario : chute.scenario.Scenario, optional  A whole scenario (the keywords below win).
    canopy, weight, mass, density, altitude, temperature_offset, v0, v_ff, t_ep, k, sigma0, sigma_f, dsigma0, area, cd_final, slider_area, sigma0_factor, gravity
        The scenario, as for :func:`simulate`; any of the dispersable inputs
        (:data:`chute.studies.dispersion.spec.INPUTS`) may instead hold a distribution string:
        ``"normal(205 lbf, 15 lbf)"``, ``"uniform(lo, hi)"``, ``"lognormal(median, log_sd)"``,
        ``"triangular(lo, mode, hi)"``, ``"empirical(FILE, COLUMN[, UNIT])"``,
        ``"flysight(JUMPS.json)"``; truncate with ``lo=Q, hi=Q``.
    n : int  Samples [-].
    seed : int  Seed; the same seed gives the same samples whatever the chunking [-].
    limit : quantity or sequence of quantity  Exceedance limits on a_max [e.g. ["5 g", "6 g"];
        "g" is standard gravity g0 here, never gram: :func:`chute.units.parse_g`].
    rank_correlation : sequence of str or dict, optional  Spearman rank correlations of two
        dispersed inputs, ``["weight,v_ff=0.5"]`` or ``{"weight,v_ff": 0.5}``.
    config : path, optional  A TOML file giving the scenario, n, seed, limits, chunk_size,
        sensitivity_n, human_n and rank_correlation; keywords given here win over it.
    chunk_size : int  Samples per chunk (per Dask task) [-].
    sensitivity_n : int  Base sample of the Sobol' indices, N (d + 2) more solves; 0 skips [-].
    human_n : int  Human-factors metrics over the first min(n, human_n) samples (~10 ms each;
        0 skips) [-].
    altitude_loss : bool  Compute the altitude loss (about 10 % of the solve's time).
    scheduler : str, optional  Dask scheduler address [e.g. "tcp://host:8786"].
    scheduler_timeout : quantity  Time to connect to the scheduler [e.g. "30 s"].
    progress : bool or callable, optional  Progress as the work proceeds: True a bar on stderr,
        False none, None a bar only when stderr is a terminal; a callable is called with the
        number of samples of each finished chunk (and no bar is drawn).
    files : chute.io.files.FileSource, optional  Where the files that inputs name are read
        (``empirical(FILE, ...)``, ``flysight(FILE)``, ``config``): default the file system;
        ``chute serve`` gives the request's uploads only (:class:`chute.io.files.Uploads`).

    Returns
    -------
    chute.studies.dispersion.run.DispersionResult  ``to_dict()`` (the JSON of ``chute
    dispersion --json``), ``to_frame(table)`` (percentiles, exceedance, sensitivity),
    ``plot(ax=None)`` (histogram, exceedance, sensitivity) and ``save(path)``.
    """
    from chute.studies.dispersion.run import dispersion_study

    return dispersion_study(
        _scenario(locals()),
        n=n,
        seed=seed,
        limit=limit,
        rank_correlation=rank_correlation,
        altitude_loss=altitude_loss,
        chunk_size=chunk_size,
        sensitivity_n=sensitivity_n,
        human_n=human_n,
        scheduler=scheduler,
        scheduler_timeout=scheduler_timeout,
        progress=progress,
        files=files,
    )


@command(config=True)
def design(
    *,
    vary: str,
    range: str | Sequence[QuantityLike],  # noqa: A002 - the option's name (``--range``)
    target: str,
    slider_mass_ref: QuantityLike | None = None,
    scenario: Scenario | None = None,
    canopy: str | None = None,
    weight: QuantityLike | None = None,
    mass: QuantityLike | None = None,
    density: QuantityLike | None = None,
    altitude: QuantityLike | None = None,
    temperature_offset: QuantityLike | None = None,
    v0: QuantityLike | None = None,
    v_ff: QuantityLike | None = None,
    t_ep: QuantityLike | None = None,
    k: NumberLike | None = None,
    sigma0: QuantityLike | None = None,
    sigma_f: QuantityLike | None = None,
    dsigma0: QuantityLike | None = None,
    area: QuantityLike | None = None,
    cd_final: NumberLike | None = None,
    slider_area: QuantityLike | None = None,
    sigma0_factor: NumberLike | None = None,
    gravity: QuantityLike | None = None,
    n: int = 100_000,
    seed: int = 0,
    rank_correlation: Sequence[str] | Mapping[str, float] | None = None,
    config: PathLike | None = None,
    chunk_size: int = 1 << 20,
    progress: bool | None = None,
    files: FileSource | None = None,
) -> DesignResult:
    """The value of one design variable at which a target on a_max is just met: ``chute design``.

    Parameters
    ----------
    vary : str  The design variable: ``sigma0``, ``slider_area``, ``slider_mass``, ``v_ff``,
        ``weight``, ``altitude``, ``k``, ``t_ep`` or ``area`` (the canopy's planform area: the
        canopy resized by the size laws) (:data:`chute.studies.dispersion.design.VARIABLES`).
    range : str or pair of quantity  Its range, ``"LO,HI"`` or ``("150 ft/s", "220 ft/s")``; the
        answer is written in the unit of HI.
    target : str  ``"a_max <= 4 g"`` (single scenario) or ``"p99(a_max) <= 4 g"`` (under
        distributions); "g" is standard gravity.
    slider_mass_ref : quantity, optional  Slider mass at which the scenario's K holds, with
        ``vary="slider_mass"`` (K proportional to 1/m_slider, Eq. 7) [e.g. "1 lb"].
    scenario : chute.scenario.Scenario, optional  A whole scenario (the keywords below win).
    canopy, weight, mass, density, altitude, temperature_offset, v0, v_ff, t_ep, k, sigma0, sigma_f, dsigma0, area, cd_final, slider_area, sigma0_factor, gravity
        The scenario, as for :func:`dispersion` (inputs may hold distributions).
    n : int  Samples per evaluation under distributions (1 without) [-].
    seed : int  Seed (common random numbers across evaluations) [-].
    rank_correlation : sequence of str or dict, optional  As for :func:`dispersion`.
    config : path, optional  A TOML file as for :func:`dispersion` (scenario, n, seed,
        chunk_size, rank_correlation); keywords given here win over it.
    chunk_size : int  Samples per chunk of each evaluation [-].
    progress : bool, optional  A progress bar of the evaluations on stderr (None: only when
        stderr is a terminal and inputs are dispersed).
    files : chute.io.files.FileSource, optional  Where ``config`` is read (as for
        :func:`dispersion`).

    Returns
    -------
    chute.studies.dispersion.design.DesignResult  ``to_dict()`` (the JSON of ``chute design
    --json``), ``to_frame()`` (the coarse scan).
    """
    from chute.studies.dispersion.design import design_study

    return design_study(
        _scenario(locals()),
        vary=vary,
        range=range,
        target=target,
        slider_mass_ref=slider_mass_ref,
        n=n,
        seed=seed,
        rank_correlation=rank_correlation,
        chunk_size=chunk_size,
        progress=progress,
    )


# --------------------------------------------------------------------------------------------
# sweep, scaling, universal, design_map
# --------------------------------------------------------------------------------------------


@command()
def sweep(
    *,
    output: PathLike,
    n: int | None = None,
    grid: str | Mapping[str, int] | None = None,
    seed: int | None = None,
    weight: str | Sequence[QuantityLike] | None = None,
    density: str | Sequence[QuantityLike] | None = None,
    v0: str | Sequence[QuantityLike] | None = None,
    sigma0: str | Sequence[QuantityLike] | None = None,
    sigma_f: str | Sequence[QuantityLike] | None = None,
    k: str | Sequence[NumberLike] | None = None,
    altitude: str | Sequence[QuantityLike] | None = None,
    log: str | Sequence[str] | None = None,
    linear: str | Sequence[str] | None = None,
    config: PathLike | None = None,
    chunk_size: int | None = None,
    resume: bool = False,
    scheduler: Any = None,
    scheduler_timeout: QuantityLike = "30 s",
    progress: bool | Callable[[str, str], None] | None = None,
) -> SweepResult:
    """Solve N designs (random, seeded, or on a grid) into a CSV or Parquet file: ``chute sweep``.

    Parameters
    ----------
    output : str or path  The .csv or .parquet file, written atomically when complete.
    n : int, optional  Number of random designs (or ``grid``, or either in ``config``).
    grid : str or dict, optional  Grid counts per variable, ``"weight=5,v0=4,k=10"``.
    seed : int, optional  Seed of the random designs (default 0, or the config's).
    weight, density, v0, sigma0, sigma_f, k : str or list, optional
        Ranges ``"MIN,MAX"`` of quantities with units [e.g. "110 lbf,315 lbf", "20 m/s,60 m/s";
        K dimensionless "0.01,0.5"], or one value to fix a variable; default
        :data:`chute.studies.sweep.DEFAULT_RANGES` (typical manned sport canopies).
    altitude : str, optional  Density range from ISA altitudes MSL [e.g. "0 ft,15000 ft"].
    log, linear : str or list, optional  Variables sampled in log / linearly ("k,sigma0").
    config : path, optional  TOML file of ranges, n, seed, grid, chunk_size (inputs win).
    chunk_size : int, optional  Designs per chunk (default 2^20).
    resume : bool  Continue an interrupted run of the same sweep (complete chunks kept beside
        the file); the finished file equals an uninterrupted run's.
    scheduler : str or distributed.Client, optional  Dask scheduler, e.g. "tcp://h:8786".
    scheduler_timeout : quantity  Time to connect to the scheduler [e.g. "30 s"].
    progress : bool or callable, optional  Progress as the work proceeds: True a bar on stderr,
        False none, None a bar only on a terminal; a callable is called ``progress(kind, text)``
        as things happen (a warning before a large file, a resumed chunk, ...) and no bar is
        drawn.

    Returns
    -------
    chute.studies.sweep.SweepResult  ``to_dict()`` is the JSON summary ``chute sweep`` prints;
    ``to_frame()`` reads the file back.
    """
    from chute.io.atomic import check_output
    from chute.studies.sweep import sweep_file
    from chute.studies.sweep_config import build_spec
    from chute.units import parse_quantity

    check_output(output, "output", (".csv", ".parquet", ".pq"))
    spec, chunk, warnings = build_spec(
        n=n,
        grid=grid,
        seed=seed,
        ranges={
            "weight": weight,
            "density": density,
            "v0": v0,
            "sigma0": sigma0,
            "sigma_f": sigma_f,
            "k": k,
        },
        altitude=altitude,
        log=log,
        linear=linear,
        config=None if config is None else str(config),
        chunk_size=chunk_size,
    )
    timeout = parse_quantity(scheduler_timeout, "scheduler_timeout", "time")
    if not 0.0 < timeout <= 3600.0:
        raise InputError("scheduler_timeout", f"must be in 0-3600 s, got {timeout:g} s")
    return sweep_file(
        spec,
        str(output),
        chunk_size=chunk,
        warnings=warnings,
        resume=resume,
        scheduler=scheduler,
        timeout=timeout,
        progress=progress,
    )


@command()
def scaling(
    *,
    input: PathLike | None = None,  # noqa: A002 - the option's name (``--input``)
    n: int = 2000,
    seed: int = 0,
    all_peaks: bool = False,
) -> ScalingResult:
    """Fit the scaling laws (Eqs. 11-13) over a sweep and compare with the paper: ``chute scaling``.

    Parameters
    ----------
    input : path, optional  A sweep file (.csv or .parquet from ``chute sweep``); default an own
        random sweep of ``n`` designs (default ranges) solved in memory.
    n : int  Designs of the own sweep.
    seed : int  Seed of the own sweep (0, as every seeded command's default).
    all_peaks : bool  Also use designs whose peak is at the start or end of slider descent.

    Returns
    -------
    chute.studies.scaling.fit.ScalingResult  ``to_dict()``, ``to_frame()`` (the designs
    fitted), ``plot(ax=None)`` (Fig. 9) and ``save(path)``.
    """
    from chute.studies.scaling.fit import scaling_study

    return scaling_study(
        input=None if input is None else str(input), n=n, seed=seed, all_peaks=all_peaks
    )


@command()
def universal(
    *,
    r_p: float | str | Sequence[float],
    z0: float | str | Sequence[float],
    sigma_ratio: float | str | Sequence[float],
    check: bool = False,
) -> UniversalTable:
    """Look up the universal map of the dimensionless IPM: ``chute universal``.

    Parameters
    ----------
    r_p : float, str or list  R_p [-]: one value or a comma list (``"1e3,1e4"``).
    z0 : float, str or list  Z0 = (v0/v_T)^2 [-].
    sigma_ratio : float, str or list  Sigma_f/Sigma0 [-].
    check : bool  Also solve each point directly and report both.

    Returns
    -------
    chute.core.universal.UniversalTable  ``to_dict()``, ``to_frame()`` (one row a point).
    """
    from chute.core.universal import universal_table

    return universal_table(r_p, z0, sigma_ratio, check=check)


@command("design-map")
def design_map(
    *,
    x: str | None = None,
    x_range: str | None = None,
    y: str | None = None,
    y_range: str | None = None,
    n: int = 100,
    z: Literal["a_max", "t_f"] = "a_max",
    scenario: Scenario | None = None,
    canopy: str | None = None,
    weight: QuantityLike | None = None,
    mass: QuantityLike | None = None,
    density: QuantityLike | None = None,
    altitude: QuantityLike | None = None,
    temperature_offset: QuantityLike | None = None,
    v0: QuantityLike | None = None,
    v_ff: QuantityLike | None = None,
    t_ep: QuantityLike | None = None,
    k: NumberLike | None = None,
    sigma0: QuantityLike | None = None,
    sigma_f: QuantityLike | None = None,
    dsigma0: QuantityLike | None = None,
    area: QuantityLike | None = None,
    cd_final: NumberLike | None = None,
    slider_area: QuantityLike | None = None,
    sigma0_factor: NumberLike | None = None,
    gravity: QuantityLike | None = None,
) -> DesignMap:
    """a_max/g (or t_f) over a grid of two inputs around a design (the web page's design map).

    Parameters
    ----------
    x, y : str  Inputs along the axes: weight, density, v0, sigma0, sigma_f, k, altitude,
        v_ff, t_ep (different).
    x_range, y_range : str  ``"MIN,MAX"`` with units [e.g. "500 N,1400 N"].
    n : int  Points along each axis (2-400).
    z : {"a_max", "t_f"}  ``"a_max"`` (a_max/g) or ``"t_f"`` (end of slider descent [s]).
    scenario : chute.scenario.Scenario, optional  A whole scenario (the keywords below win).
    canopy, weight, mass, density, altitude, temperature_offset, v0, v_ff, t_ep, k, sigma0, sigma_f, dsigma0, area, cd_final, slider_area, sigma0_factor, gravity
        The design, as for :func:`simulate`.

    Returns
    -------
    chute.studies.design_map.DesignMap  ``to_dict()`` (the JSON of ``/api/map``),
    ``to_frame()``, ``plot(ax=None)``.
    """
    from chute.studies.design_map import design_map as run

    values = locals()
    return run(x=x, x_range=x_range, y=y, y_range=y_range, n=n, z=z, **_scenario(values))


@command("scaling-view")
def scaling_view(
    *,
    scenario: Scenario | None = None,
    canopy: str | None = None,
    weight: QuantityLike | None = None,
    mass: QuantityLike | None = None,
    density: QuantityLike | None = None,
    altitude: QuantityLike | None = None,
    temperature_offset: QuantityLike | None = None,
    v0: QuantityLike | None = None,
    v_ff: QuantityLike | None = None,
    t_ep: QuantityLike | None = None,
    k: NumberLike | None = None,
    sigma0: QuantityLike | None = None,
    sigma_f: QuantityLike | None = None,
    dsigma0: QuantityLike | None = None,
    area: QuantityLike | None = None,
    cd_final: NumberLike | None = None,
    slider_area: QuantityLike | None = None,
    sigma0_factor: NumberLike | None = None,
    gravity: QuantityLike | None = None,
) -> ScalingView:
    """a_max/g vs R_p around a design: Eq. 11 and the exact curve with K varied (the web
    page's scaling view, the paper's Fig. 9 with the design on it).

    Parameters
    ----------
    scenario : chute.scenario.Scenario, optional  A whole scenario (the keywords below win).
    canopy, weight, mass, density, altitude, temperature_offset, v0, v_ff, t_ep, k, sigma0, sigma_f, dsigma0, area, cd_final, slider_area, sigma0_factor, gravity
        The design, as for :func:`simulate`.

    Returns
    -------
    chute.studies.design_map.ScalingView  ``to_dict()`` (the JSON of ``/api/scaling``),
    ``to_frame()``.
    """
    from chute.studies.design_map import scaling_view as run

    return run(**_scenario(locals()))


# --------------------------------------------------------------------------------------------
# size_scaling, k_scaling
# --------------------------------------------------------------------------------------------


@command(
    "size-scaling",
    aliases={"sigma": ("scale", {})},
    refused={
        "v0": "is not an input of size_scaling: chute 1's v0 comes from Eq. 8 (v_ff, t_ep, "
        "Sigma0, W, rho) for nominal openings and is v_ff for instant ones; give v_ff and t_ep"
    },
)
def size_scaling(
    *,
    scale: str | float | Sequence[float] = "0.89",
    opening: Literal["nominal", "instant", "both"] = "both",
    scenario: Scenario | None = None,
    canopy: str | None = None,
    weight: QuantityLike | None = None,
    mass: QuantityLike | None = None,
    density: QuantityLike | None = None,
    altitude: QuantityLike | None = None,
    temperature_offset: QuantityLike | None = None,
    v_ff: QuantityLike | None = None,
    t_ep: QuantityLike | None = None,
    k: NumberLike | None = None,
    sigma0: QuantityLike | None = None,
    sigma_f: QuantityLike | None = None,
    dsigma0: QuantityLike | None = None,
    area: QuantityLike | None = None,
    cd_final: NumberLike | None = None,
    slider_area: QuantityLike | None = None,
    sigma0_factor: NumberLike | None = None,
    gravity: QuantityLike | None = None,
) -> SizeScalingResult:
    """Size scaling of a_max and t_max (Eqs. 14-20, Fig. 10): ``chute size-scaling``.

    Chute 2 = chute 1 with all lengths x scale (Sigma0, Sigma_f ~ scale^2, t_ep ~ scale,
    K ~ scale^3; v0 from Eq. 8, or v0 = v_ff for instant openings), by the paper's power laws
    (Eqs. 15-18) and by full IPM simulation. (The paper calls the scale factor sigma; chute keeps
    ``sigma`` for drag areas.)

    Parameters
    ----------
    scale : str, float or list  Linear scale factor(s) [-]: one value or a comma list (default
        0.89, Sabre 120/150). Formerly ``sigma`` (deprecated alias).
    opening : {"nominal", "instant", "both"}  Which openings.
    scenario : chute.scenario.Scenario, optional  A whole scenario (the keywords below win); its
        v0 must be None.
    canopy, weight, mass, density, altitude, temperature_offset, v_ff, t_ep, k, sigma0, sigma_f, dsigma0, area, cd_final, slider_area, sigma0_factor, gravity
        Chute 1 (v0 comes from Eq. 8), default the catalog's Sabre 150 reference deployment.

    Returns
    -------
    chute.studies.scaling.size.SizeScalingResult  ``to_dict()``, ``to_frame()`` (one row a
    point), ``plot(ax=None)`` (Fig. 10) and ``save(path)``.
    """
    from chute.studies.scaling.size import size_scaling_study

    values = locals()
    return size_scaling_study(scale=scale, opening=opening, **_scenario(values, ("v0",)))


@command("k-scaling")
def k_scaling(
    *,
    a_max_g: NumberLike | QuantityLike | None = None,
    t_max: QuantityLike | None = None,
    k2: NumberLike | None = None,
    density2: QuantityLike | None = None,
    altitude2: QuantityLike | None = None,
    no_simulation: bool = False,
    scenario: Scenario | None = None,
    canopy: str | None = None,
    weight: QuantityLike | None = None,
    mass: QuantityLike | None = None,
    density: QuantityLike | None = None,
    altitude: QuantityLike | None = None,
    temperature_offset: QuantityLike | None = None,
    v0: QuantityLike | None = None,
    v_ff: QuantityLike | None = None,
    t_ep: QuantityLike | None = None,
    k: NumberLike | None = None,
    sigma0: QuantityLike | None = None,
    sigma_f: QuantityLike | None = None,
    dsigma0: QuantityLike | None = None,
    area: QuantityLike | None = None,
    cd_final: NumberLike | None = None,
    slider_area: QuantityLike | None = None,
    sigma0_factor: NumberLike | None = None,
    gravity: QuantityLike | None = None,
) -> KScalingStudy:
    """Predict a_max and t_max at another rho K (Eqs. 21-22): ``chute k-scaling``.

    Parameters
    ----------
    a_max_g : number or quantity, optional  Measured peak deceleration of design 1 [g]: a
        number in g, or an acceleration (``"4.6 g"``, g being standard gravity, or
        ``"45 m/s^2"``) (with ``t_max``; default: design 1 simulated from the scenario).
    t_max : quantity, optional  Measured time of that peak [e.g. "0.46 s"].
    k2 : number, optional  K of design 2 [-] (default: design 1's).
    density2 : quantity, optional  Air density of design 2 (default: design 1's).
    altitude2 : quantity, optional  Altitude of design 2 for the ISA, instead of ``density2``.
    no_simulation : bool  The power law only.
    scenario : chute.scenario.Scenario, optional  A whole scenario (the keywords below win).
    canopy, weight, mass, density, altitude, temperature_offset, v0, v_ff, t_ep, k, sigma0, sigma_f, dsigma0, area, cd_final, slider_area, sigma0_factor, gravity
        Design 1, as for :func:`simulate`.

    Returns
    -------
    chute.studies.scaling.k.KScalingStudy  ``to_dict()``, ``to_frame()`` (one row a method).
    """
    from chute.studies.scaling.k import k_scaling_study

    values = locals()
    return k_scaling_study(
        a_max_g=a_max_g,
        t_max=t_max,
        k2=k2,
        density2=density2,
        altitude2=altitude2,
        no_simulation=no_simulation,
        **_scenario(values),
    )


# --------------------------------------------------------------------------------------------
# fit, synth
# --------------------------------------------------------------------------------------------


@command(aliases={"out": ("output", {}), "flysight": ("output", {"format": "flysight"})})
def synth(
    *,
    output: PathLike | None = None,
    format: Literal["riser", "flysight"] = "riser",  # noqa: A002 - a file format
    n: int = 1,
    same_canopy: bool = False,
    kind: Literal["free_fall", "hop_and_pop"] | None = None,
    population: Literal["default", "real"] = "default",
    imu_rate: QuantityLike | None = None,
    scenario: Scenario | None = None,
    canopy: str | None = None,
    weight: QuantityLike | None = None,
    mass: QuantityLike | None = None,
    density: QuantityLike | None = None,
    altitude: QuantityLike | None = None,
    temperature_offset: QuantityLike | None = None,
    v_ff: QuantityLike | None = None,
    t_ep: QuantityLike | None = None,
    k: NumberLike | None = None,
    sigma0: QuantityLike | None = None,
    sigma_f: QuantityLike | None = None,
    area: QuantityLike | None = None,
    cd_final: NumberLike | None = None,
    slider_area: QuantityLike | None = None,
    sigma0_factor: NumberLike | None = None,
    gravity: QuantityLike | None = None,
    rate: QuantityLike = "1000 Hz",
    noise: QuantityLike = "20 N",
    f_n: QuantityLike = "6 Hz",
    zeta: NumberLike = "0.15",
    fluctuation: NumberLike = "0.02",
    snatch: QuantityLike | None = None,
    payload_mass: QuantityLike | None = None,
    seed: int = 0,
    units: Literal["lbf", "N"] = "lbf",
    hand_switch: bool = False,
    switch_delay: QuantityLike = "0.15 s",
) -> SynthResult | FlysightSynthResult:
    """Write a synthetic jump with its truth: ``chute synth``.

    Parameters
    ----------
    output : path
        With ``format="riser"`` (default): the riser-load CSV to write (its truth goes beside it
        as ``NAME.truth.json``): snatch pulse, early pressurization at Sigma0, the IPM slider
        descent, a line/riser spring-damper with a stochastic drag fluctuation, and Gaussian
        sensor noise (:mod:`chute.riser.synth`). With ``format="flysight"``: a folder for
        synthetic FlySight 2 jumps (TRACK.CSV, SENSOR.CSV and truth.json; in
        ``flysight/jump_NNN`` with ``n > 1``), seeded, with real-log artefacts
        (:mod:`chute.flysight.synth`). Formerly ``out`` (and ``flysight=DIR``: deprecated).
    format : {"riser", "flysight"}  What to write.
    n : int  FlySight: the number of jumps [1, 10000].
    same_canopy : bool  FlySight: one jumper and canopy (W, Sigma0, Sigma_f, K) for all.
    kind : {"free_fall", "hop_and_pop"}, optional  FlySight: the kind of jump (default: 60/40
        at random).
    population : {"default", "real"}  FlySight: ``"real"`` builds jumps to issue 21's statistics
        of 49 real free falls (:func:`chute.flysight.synth.config.real_config`).
    imu_rate : quantity, optional  FlySight: the IMU's sample rate [frequency, e.g. "416 Hz",
        newer FlySight 2 firmware's; 5-2000 Hz] (default: ~13 Hz, older firmware's). The same
        seed writes the same physical jump at every rate (same GNSS track, same truth physics);
        a faster IMU records more of the line and riser vibration in the raw maximum.
    scenario : chute.scenario.Scenario, optional  A whole scenario (the keywords below win); its
        v0 and dsigma0 must be None.
    canopy, weight, mass, density, altitude, temperature_offset, v_ff, t_ep, k, sigma0, sigma_f, area, cd_final, slider_area, sigma0_factor, gravity
        The scenario of the riser-load jump (default the paper's Sabre 150 reference
        deployment); v0 by Eq. 8 from ``v_ff`` and ``t_ep``.
    rate : quantity  Sample rate [e.g. "1000 Hz"].
    noise : quantity  Sensor noise standard deviation [force, e.g. "20 N"].
    f_n : quantity  Line natural frequency [e.g. "6 Hz"].
    zeta : number  Line damping ratio [-].
    fluctuation : number  Relative rms of the drag fluctuation [-].
    snatch : quantity, optional  Snatch pulse height [force] (default: the weight).
    payload_mass : quantity, optional  Mass on the risers (default the total mass).
    seed : int  Random seed (FlySight: of the first jump, the next ones seed + 1, ...).
    units : {"lbf", "N"}  Force unit of the CSV.
    hand_switch : bool  Record a hand-switch channel.
    switch_delay : quantity  The jumper's hand-switch reaction delay [time].

    Returns
    -------
    chute.riser.synth.SynthResult (riser: ``to_dict()``, ``to_frame()`` the record) or
    chute.flysight.synth.write.FlysightSynthResult (FlySight: one row a jump).
    """
    if format not in ("riser", "flysight"):
        raise InputError("format", f"must be 'riser' or 'flysight', got {format!r}")
    if output is None:
        raise InputError("output", "give the output (a CSV file, or a folder with flysight)")
    values = locals()
    given = _scenario(values, ("v0", "dsigma0"))
    if format != "flysight" and imu_rate is not None:
        raise InputError("imu_rate", "is FlySight's IMU rate: give it with format='flysight'")
    if format == "flysight":
        from chute.flysight.synth.write import synth_flysight

        return synth_flysight(
            output, seed=seed, n=n, kind=kind, same_canopy=same_canopy, population=population,
            imu_rate=imu_rate,
        )  # fmt: skip
    from chute.riser.synth import synth_record

    return synth_record(
        output,
        scenario=given,
        rate=rate,
        noise=noise,
        f_n=f_n,
        zeta=zeta,
        fluctuation=fluctuation,
        snatch=snatch,
        payload_mass=payload_mass,
        seed=seed,
        units=units,
        hand_switch=hand_switch,
        switch_delay=switch_delay,
    )


@command(aliases={"k": ("k_start", {})})
def fit(
    *,
    reference: PathLike,
    predict: PathLike | Sequence[PathLike] = (),
    model: Literal["ipm", "sequence"] = "ipm",
    payload_mass: QuantityLike | None = None,
    fit_sigma0: bool = False,
    fit_t_ep: bool = True,
    stage_source: Literal["auto", "peak", "switch"] = "auto",
    line_frequency: QuantityLike = "auto",
    fit_line_frequency: bool = False,
    fit_fill_time: bool = False,
    k_start: NumberLike | None = None,
    scenario: Scenario | None = None,
    canopy: str | None = None,
    weight: QuantityLike | None = None,
    mass: QuantityLike | None = None,
    density: QuantityLike | None = None,
    altitude: QuantityLike | None = None,
    temperature_offset: QuantityLike | None = None,
    v_ff: QuantityLike | None = None,
    sigma0: QuantityLike | None = None,
    sigma_f: QuantityLike | None = None,
    area: QuantityLike | None = None,
    cd_final: NumberLike | None = None,
    slider_area: QuantityLike | None = None,
    sigma0_factor: NumberLike | None = None,
    gravity: QuantityLike | None = None,
    canopy_mass: QuantityLike | None = None,
    line_ea: QuantityLike | None = None,
    line_damping: NumberLike | None = None,
    path_angle: QuantityLike | None = None,
    glide_ratio: NumberLike | None = None,
    snatch_speed: QuantityLike | None = None,
    line_length: QuantityLike | None = None,
    apparent_mass_coeff: NumberLike | None = None,
    payload_drag_area: QuantityLike | None = None,
    glide_sink: QuantityLike | None = None,
    glide_tau: QuantityLike | None = None,
    glide_duration: QuantityLike | None = None,
    fill_time: QuantityLike | None = None,
    rigid_lines: bool | None = None,
) -> RiserFit | SequenceFitResult:
    """Fit K on a reference riser-load jump, predict other jumps by their v0: ``chute fit``.

    Detects the snatch and slider-descent peaks, takes v0 from Eq. 8 with the measured t_ep and
    the given v_ff, fits K (and t_ep, optionally Sigma0) to the slider-descent part of the
    reference record, then predicts each ``predict`` jump with the same K, Sigma0, Sigma_f, W, rho
    and its own v0 (:mod:`chute.riser.fit`). t_ep is measured, not an input.

    Parameters
    ----------
    reference : path  The reference jump (riser-load CSV, :func:`chute.io.riser.read_riser_csv`).
    predict : path or sequence of path  Other jumps of the same configuration (``"ipm"`` only).
    model : {"ipm", "sequence"}
        ``"ipm"`` (default): the two-stage IPM on the slider descent. ``"sequence"``: the
        whole-opening model over the whole record (:mod:`chute.riser.fit_sequence`).
    payload_mass : quantity, optional  Mass on the risers m_p in a = F/m_p - g (default the
        total mass; ``"ipm"`` only).
    fit_sigma0 : bool  Fit Sigma0 as well.
    fit_t_ep : bool  Fit t_ep (default); False keeps the detected t_ep on the reference.
    stage_source : {"auto", "peak", "switch"}  Start of slider descent from the hand switch when
        present (``"auto"``), the peak rule (``"peak"``) or the switch (``"switch"``).
    line_frequency : str or quantity  Line natural frequency in the fit: ``"auto"`` (the
        record's spectral peak), ``"none"`` (no line dynamics; rigid lines with ``"sequence"``)
        or e.g. ``"6 Hz"`` [Hz].
    fit_line_frequency, fit_fill_time : bool  ``"sequence"`` only: fit the line frequency (start
        value ``line_frequency``) and the drag area's growth time to Sigma0 (start ``fill_time``).
    k_start : number, optional  Start value of the fitted K [-] (default 0.08, the start of
        :func:`chute.riser.fit.fit_reference`, with ``"ipm"``; the canopy's K with
        ``"sequence"``). Formerly ``k`` (deprecated alias; ``--k`` on the command line).
    scenario : chute.scenario.Scenario, optional  A whole scenario (the keywords below win); its
        v0, dsigma0, t_ep and k must be None.
    canopy, weight, mass, density, altitude, temperature_offset, v_ff, sigma0, sigma_f, area, cd_final, slider_area, sigma0_factor, gravity
        The configuration, quantities with units; ``v_ff`` is needed for Eq. 8 (default the
        reference deployment's).
    canopy_mass, line_ea, line_damping, path_angle, glide_ratio, snatch_speed, line_length, apparent_mass_coeff, payload_drag_area, glide_sink, glide_tau, glide_duration, fill_time, rigid_lines
        ``"sequence"`` only: the whole-opening model's inputs (as :func:`simulate`).

    Returns
    -------
    chute.riser.fit_results.RiserFit (``"ipm"``) or chute.riser.fit_results.SequenceFitResult
    (``"sequence"``): ``to_dict()`` (``{"reference", "predictions", ...}``), ``to_frame()`` (one
    row a jump), ``plot(ax=None)`` and ``save(path)``.
    """
    values = locals()
    if model not in ("ipm", "sequence"):
        raise InputError("model", f"must be 'ipm' or 'sequence', got {model!r}")
    if stage_source not in ("auto", "peak", "switch"):
        raise InputError("stage_source", f"must be auto, peak or switch, got {stage_source!r}")
    predicted = (
        [predict] if isinstance(predict, str) or not hasattr(predict, "__iter__") else predict
    )
    paths = list(predicted)
    given = _scenario(values, ("v0", "dsigma0", "t_ep", "k"))
    if k_start is not None:
        given["k"] = k_start
    sequence = _given(values, FIT_SEQUENCE_KEYWORDS)
    if rigid_lines is False:
        sequence.pop("rigid_lines", None)

    _check_fit_model(values, paths, sequence)
    try:
        return _fit(reference, paths, given, sequence, values)
    except InputError as exc:
        if exc.field == "k":  # the start value travels as the scenario's k
            raise InputError("k_start", exc.message) from None
        raise


def _fit(
    reference: PathLike,
    paths: list[Any],
    given: dict[str, Any],
    sequence: dict[str, Any],
    values: Mapping[str, Any],
) -> RiserFit | SequenceFitResult:
    """:func:`fit` after its checks: the IPM or the whole-opening fit."""
    from chute.riser.fit import FitSettings, fit_jumps, fit_whole_opening

    settings = FitSettings.parse(
        fit_t_ep=values["fit_t_ep"],
        fit_sigma0=values["fit_sigma0"],
        stage_source=values["stage_source"],
        line_frequency=values["line_frequency"],
    )
    if values["model"] == "sequence":
        return fit_whole_opening(
            reference,
            scenario=given,
            sequence=sequence,
            fit_settings=settings,
            fit_line_frequency=values["fit_line_frequency"],
            fit_fill_time=values["fit_fill_time"],
        )
    k = given.pop("k", None)
    return fit_jumps(
        reference,
        paths,
        scenario=given,
        payload_mass=values["payload_mass"],
        k=k,
        fit_settings=settings,
    )


def _check_fit_model(values: Mapping[str, Any], predict: list, sequence: dict[str, Any]) -> None:
    """Refuse the inputs of :func:`fit` that do not apply to its ``model``."""
    if values["model"] == "sequence":
        for name, given in (("predict", predict), ("payload_mass", values["payload_mass"])):
            if given:
                hint = " (the mass on the risers is the total minus canopy_mass)"
                raise InputError(
                    name,
                    "is not an input of fit with model 'sequence'"
                    + (hint if name == "payload_mass" else ""),
                )
        return
    if sequence:
        raise InputError(next(iter(sequence)), "applies to model 'sequence' only")
    for name in ("fit_line_frequency", "fit_fill_time"):
        if values[name]:
            raise InputError(name, "applies to model 'sequence' only")


# --------------------------------------------------------------------------------------------
# flysight
# --------------------------------------------------------------------------------------------


@command()
def flysight(
    *,
    track: PathLike,
    sensor: PathLike | None = None,
    reference: PathLike | None = None,
    speed: Literal["total", "vertical", "air"] = "total",
    half_width: QuantityLike = "0.25 s",
    leap_seconds: QuantityLike = "0 s",
    scenario: Scenario | None = None,
    canopy: str | None = None,
    weight: QuantityLike | None = None,
    mass: QuantityLike | None = None,
    density: QuantityLike | None = None,
    altitude: QuantityLike | None = None,
    temperature_offset: QuantityLike | None = None,
    k: NumberLike | None = None,
    sigma0: QuantityLike | None = None,
    sigma_f: QuantityLike | None = None,
    area: QuantityLike | None = None,
    cd0: NumberLike | None = None,
    cd_final: NumberLike | None = None,
    model: Literal["ipm", "sequence"] = "ipm",
    canopy_mass: QuantityLike | None = None,
    line_frequency: QuantityLike | None = None,
    line_damping: NumberLike | None = None,
    glide_ratio: NumberLike | None = None,
    compare_models: Literal["default", "all", "none"] = "default",
    workers: int | None = None,
    scheduler: str | None = None,
    scheduler_timeout: QuantityLike = "30 s",
    progress: bool | None = None,
    output: PathLike | None = None,
    resume: bool = False,
) -> FlysightReport | PopulationReport:
    """Find the opening in FlySight logs and fit t_ep, v0 and K: ``chute flysight``.

    Parameters
    ----------
    track : path
        A FlySight 1 or 2 track CSV (one jump), or a folder of them (every jump analysed in
        parallel, with a summary; a FlySight 2 ``TRACK.CSV`` uses the ``SENSOR.CSV`` beside it).
    sensor : path, optional  One jump: the FlySight 2 SENSOR.CSV (IMU peak).
    reference : path, optional  Folder mode: the jump whose fitted K predicts the others (each
        with its own v_ff and t_ep, the same Sigma0, Sigma_f, W; K scaled with rho).
    speed : {"total", "vertical", "air"}  Speed fitted: the 3-D ground speed, velD, or the 3-D
        speed minus the free-fall wind.
    half_width : quantity  Half-width of the differentiating window [0.05 s, 2 s].
    leap_seconds : quantity  GPS-UTC offset removed from the SENSOR $TIME clock [0 s, 60 s].
    scenario : chute.scenario.Scenario, optional  The jumper and canopy as a record (the
        keywords below win); v0, v_ff, t_ep and dsigma0 are measured on each jump, so must be
        None.
    canopy, weight, mass, density, altitude, temperature_offset, sigma0, sigma_f, area, cd_final
        Jumper and canopy, as for :func:`simulate` (default the paper's Sabre 150 reference
        deployment; density from the ISA at the deployment altitude). ``area`` is the planform
        area S, as in every command: the canopy is resized by the size laws (Sigma0 x
        scale^2, Sigma_f = cd_final S).
    cd0 : number, optional  With ``area``: Sigma0 = cd0 S instead of the size law [-].
    k : number, optional  The canopy's K, held (only t_ep is fitted) [-].
    model : {"ipm", "sequence"}  The two-stage IPM, or the whole opening (snatch, elastic lines,
        glide).
    canopy_mass, line_frequency, line_damping, glide_ratio
        ``model="sequence"`` only (defaults 3 kg, 6 Hz, 0.15, 2.5).
    compare_models : {"default", "all", "none"}  Models compared on each jump's residuals
        (``model_selection``): the IPM and the power-law drag-area growth, those and the
        whole-opening sequence model (slow), or none.
    workers : int, optional  Folder mode: processes [1, 256] (default all cores).
    scheduler : str, optional  Folder mode: run the jumps as Dask tasks on this cluster instead
        of a local process pool [e.g. "tcp://host:8786"]; its workers read the files at the
        same paths (a shared file system).
    scheduler_timeout : quantity  Time to connect to the scheduler [e.g. "30 s"].
    progress : bool, optional  Folder mode: a progress bar on stderr (None: only when stderr is
        a terminal).
    output : path, optional  Folder mode: a per-jump table, ``.csv`` or ``.parquet``: one row a
        jump (``file``, ``error``, every scalar of its JSON, and the resume columns of
        :mod:`chute.io.flysight_output`), each row journaled as it is done and the table
        renamed into place at the end.
    resume : bool  With ``output``: skip the jumps the table (or the journal of an interrupted
        run) already holds, keyed by path, size and mtime, when the options are the same.

    Returns
    -------
    chute.flysight.report.FlysightReport (one jump) or
    chute.flysight.population.PopulationReport (a folder): ``to_dict()``, ``to_frame()`` (one row
    a jump) and ``plot(ax=None)``.
    """
    from pathlib import Path

    from chute.flysight.report import OPTION_KEYS

    values = locals()
    measured = ("v0", "v_ff", "t_ep", "dsigma0")
    jumper = _scenario(values, measured)
    for name in jumper:
        if name not in OPTION_KEYS:
            raise InputError(name, "is not an input of flysight (see chute.api.flysight)")
    values.update(jumper)
    options = {key: values[key] for key in OPTION_KEYS if values.get(key) is not None}
    path = Path(track)
    if not path.exists():
        raise InputError("track", f"{str(path)!r} does not exist")
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 256
    ):
        raise InputError("workers", f"must be between 1 and 256, got {workers}")
    if path.is_file():
        from chute.flysight.report import analyse_flysight

        for name in ("reference", "scheduler", "output"):
            if values[name] is not None:
                raise InputError(name, "needs a folder of jumps as track")
        if resume:
            raise InputError("resume", "needs a folder of jumps as track")
        return analyse_flysight(path, sensor, **options)
    if sensor is not None:
        raise InputError("sensor", "in folder mode the SENSOR.CSV beside each TRACK.CSV is used")
    from chute.flysight.population import analyse_flysight_folder
    from chute.units import parse_quantity

    timeout = parse_quantity(scheduler_timeout, "scheduler_timeout", "time")
    return analyse_flysight_folder(
        path,
        reference,
        workers=workers,
        progress=progress,
        scheduler=scheduler,
        timeout=timeout,
        output=output,
        resume=bool(resume),
        **options,
    )
