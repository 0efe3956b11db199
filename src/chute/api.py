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

The command line (the ``cli`` package) and the web page (``web``) are thin shells over these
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


def command(
    name: str | None = None,
    *,
    shared: dict[str | None, tuple[str, ...]] | None = None,
    config: bool = False,
) -> Callable[[F], F]:
    """Register a function of this module as the library twin of ``chute NAME``.

    The wrapper refuses positional arguments and unknown keywords with an :class:`InputError`
    naming the keyword (not Python's ``TypeError``), so that a typo in a notebook reads like a
    typo on the command line.

    ``shared`` declares the keyword groups that several commands take (the scenario's
    :data:`SCENARIO_KEYWORDS`, the whole-opening model's :data:`SEQUENCE_KEYWORDS`): own keyword
    -> the group that follows it in the signature (``None``: the group comes first). The function
    takes them as ``**scenario`` (only those given, not None); its published signature
    (``help()``, :func:`inspect.signature`, :func:`defaults`) names each, default None.
    ``config`` lets a TOML file (the keyword ``config``) give the keywords a call leaves out
    (:func:`chute.studies.dispersion.inputs.config_keywords`); the keywords given win.
    """

    def wrap(func: F) -> F:
        sig = _signature(func, shared or {})
        allowed = [p for p in sig.parameters if not p.startswith("_")]
        grouped = {n for group in (shared or {}).values() for n in group}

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
            if config:
                kwargs = _with_config(kwargs, sig.parameters)
            return func(**{k: v for k, v in kwargs.items() if v is not None or k not in grouped})

        # the published signature, on the function too (what tools that unwrap it show)
        func.__signature__ = checked.__signature__ = sig  # type: ignore[attr-defined]
        COMMANDS[name or func.__name__.replace("_", "-")] = func.__name__
        return checked  # type: ignore[return-value]

    return wrap


def _signature(func: Callable[..., Any], shared: dict[str | None, tuple[str, ...]]):
    """``func``'s signature with its ``**`` keywords replaced by the ``shared`` groups, each
    after the keyword it is keyed by (see :func:`command`)."""
    sig = inspect.signature(func)

    def group(after: str | None) -> list[inspect.Parameter]:
        kind = inspect.Parameter.KEYWORD_ONLY
        return [
            inspect.Parameter(n, kind, default=None, annotation=_ANNOTATIONS.get(n, "Any"))
            for n in shared.get(after, ())
        ]

    params = group(None)
    for p in sig.parameters.values():
        if p.kind is not inspect.Parameter.VAR_KEYWORD:
            params += [p, *group(p.name)]
    return sig.replace(parameters=params)


#: annotations of the shared keywords that are not ``Any``
_ANNOTATIONS = {"rigid_lines": "bool | None"}


def _with_config(kwargs: dict[str, Any], names) -> dict[str, Any]:
    """The keywords of a call with those that the TOML file ``config`` gives (and the call
    leaves out, or gives as None) added (see :func:`chute.studies.dispersion.inputs.load_config`)."""
    path = kwargs.get("config")
    if path is None:
        return kwargs
    if kwargs.get("_allow_files") is False:
        raise InputError("config", "this server reads no files named in a request")
    from chute.studies.dispersion.inputs import config_keywords

    from_file = config_keywords(path, SCENARIO_KEYWORDS)
    return {
        **{k: v for k, v in from_file.items() if k in names},
        **{k: v for k, v in kwargs.items() if v is not None},
    }


def defaults(func: Callable[..., Any]) -> dict[str, Any]:
    """The default of every keyword of a ``chute.api`` function (what ``--help`` shows)."""
    sig = inspect.signature(func)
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


#: scenario keywords of ``size_scaling`` (v0 comes from Eq. 8)
SIZE_SCALING_KEYWORDS: tuple[str, ...] = tuple(n for n in SCENARIO_KEYWORDS if n != "v0")

#: scenario keywords of ``synth`` (the scenario but v0 and dsigma0)
RISER_SCENARIO_KEYWORDS: tuple[str, ...] = tuple(
    n for n in SCENARIO_KEYWORDS if n not in ("v0", "dsigma0")
)

#: scenario keywords of ``fit`` (those of ``synth`` but t_ep, which is measured)
FIT_SCENARIO_KEYWORDS: tuple[str, ...] = tuple(n for n in RISER_SCENARIO_KEYWORDS if n != "t_ep")

#: keywords of the whole-opening model that ``fit`` takes with ``model="sequence"``
FIT_SEQUENCE_KEYWORDS: tuple[str, ...] = tuple(
    n for n in SEQUENCE_KEYWORDS if n != "line_frequency"
)


def _given(values: dict[str, Any], names: tuple[str, ...]) -> dict[str, Any]:
    """The keywords among ``names`` that were given (not None)."""
    return {n: values[n] for n in names if values.get(n) is not None}


@command(shared={"model": SCENARIO_KEYWORDS + SEQUENCE_KEYWORDS})
def simulate(
    *,
    model: str = "ipm",
    **given: Any,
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
    scenario = _given(given, SCENARIO_KEYWORDS)
    sequence = _given(given, SEQUENCE_KEYWORDS)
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
    chute.catalog.Catalog  The canopies, each value with its provenance, and beside each the
    a_max of its reference deployment and what the size laws predict from the Sabre 150 (with
    the reason for a difference: :func:`chute.catalog.size_law_check`); ``to_dict()`` is the
    list ``chute canopies --json`` prints, ``to_frame()`` one row a canopy.
    """
    from chute.catalog import catalog

    return catalog(check=True)


# --------------------------------------------------------------------------------------------
# compare
# --------------------------------------------------------------------------------------------


@command(shared={None: SCENARIO_KEYWORDS})
def compare(
    *,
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
    **scenario: Any,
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
    options = dict(locals())
    from chute.studies.compare import comparison

    return comparison(scenario=options.pop("scenario"), **options)


# --------------------------------------------------------------------------------------------
# dispersion, design
# --------------------------------------------------------------------------------------------


@command(shared={None: SCENARIO_KEYWORDS}, config=True)
def dispersion(
    *,
    n: int = 10_000,
    seed: int = 0,
    limit: Any = (),
    rank_correlation: Any = None,
    config: str | None = None,
    chunk_size: int = 1 << 20,
    sensitivity_n: int = 1 << 14,
    human_n: int = 500,
    altitude_loss: bool = True,
    scheduler: Any = None,
    scheduler_timeout: Any = "30 s",
    progress: Any = None,
    _allow_files: bool = True,
    _uploads: Any = None,
    **scenario: Any,
):
    """Monte Carlo of a scenario whose inputs may hold distributions: ``chute dispersion``.

    Parameters
    ----------
    canopy, weight, mass, density, altitude, temperature_offset, v0, v_ff, t_ep, k, sigma0,
    sigma_f, dsigma0, area, cd_final, slider_area, sigma0_factor, gravity
        The scenario, as for :func:`simulate`; any of the dispersable inputs
        (:data:`chute.studies.dispersion.spec.INPUTS`) may instead hold a distribution string:
        ``"normal(205 lbf, 15 lbf)"``, ``"uniform(lo, hi)"``, ``"lognormal(median, log_sd)"``,
        ``"triangular(lo, mode, hi)"``, ``"empirical(FILE, COLUMN[, UNIT])"``,
        ``"flysight(JUMPS.json)"``; truncate with ``lo=Q, hi=Q``.
    n : int  Samples [-].
    seed : int  Seed; the same seed gives the same samples whatever the chunking [-].
    limit : sequence of quantity  Exceedance limits on a_max [e.g. ["5 g", "6 g"]; "g" is g0].
    rank_correlation : sequence of str or dict, optional  Spearman rank correlations of two
        dispersed inputs, ``["weight,v_ff=0.5"]`` or ``{"weight,v_ff": 0.5}``.
    config : str, optional  A TOML file giving the scenario, n, seed, limits, chunk_size,
        sensitivity_n, human_n and rank_correlation; keywords given here win over it.
    chunk_size : int  Samples per chunk (per Dask task) [-].
    sensitivity_n : int  Base sample of the Sobol' indices, N (d + 2) more solves; 0 skips [-].
    human_n : int  Human-factors metrics over the first min(n, human_n) samples (~10 ms each;
        0 skips) [-].
    altitude_loss : bool  Compute the altitude loss (about 10 % of the solve's time).
    scheduler : str, optional  Dask scheduler address [e.g. "tcp://host:8786"].
    scheduler_timeout : quantity  Time to connect to the scheduler [e.g. "30 s"].
    progress : bool or callable, optional  A progress bar on stderr (None: only when stderr is a
        terminal), or a function called with the samples of each finished chunk.
    _allow_files : bool  Internal (``chute serve``): False refuses the forms that read a file
        (``empirical(FILE, ...)``, ``flysight(FILE)``, ``config``) unless FILE is in
        ``_uploads``.
    _uploads : mapping of str to bytes, optional  Internal: the files of a request, by name.

    Returns
    -------
    chute.studies.dispersion.run.DispersionResult  ``to_dict()`` (the JSON of ``chute
    dispersion --json``), ``to_frame(table)`` (percentiles, exceedance, sensitivity) and
    ``plot(ax=...)`` (histogram, exceedance, sensitivity).
    """
    from chute.studies.dispersion.run import dispersion_study

    return dispersion_study(
        scenario,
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
        allow_files=_allow_files,
        uploads=_uploads,
    )


@command(shared={"slider_mass_ref": SCENARIO_KEYWORDS}, config=True)
def design(
    *,
    vary: str,
    range: Any,  # noqa: A002 - the option's name (``--range``)
    target: str,
    slider_mass_ref: Any = None,
    n: int = 100_000,
    seed: int = 0,
    rank_correlation: Any = None,
    config: str | None = None,
    chunk_size: int = 1 << 20,
    progress: bool | None = None,
    **scenario: Any,
):
    """The value of one design variable at which a target on a_max is just met: ``chute design``.

    Parameters
    ----------
    vary : str  The design variable: ``sigma0``, ``slider_area``, ``slider_mass``, ``v_ff``,
        ``weight``, ``altitude``, ``k``, ``t_ep`` or ``area`` (the canopy's planform area: the
        canopy resized by the size laws) (:data:`chute.studies.dispersion.design.VARIABLES`).
    range : str or pair of quantity  Its range, ``"LO,HI"`` or ``("150 ft/s", "220 ft/s")``; the
        answer is written in the unit of HI.
    target : str  ``"a_max <= 4 g"`` (single scenario) or ``"p99(a_max) <= 4 g"`` (under
        distributions).
    slider_mass_ref : quantity, optional  Slider mass at which the scenario's K holds, with
        ``vary="slider_mass"`` (K proportional to 1/m_slider, Eq. 7) [e.g. "1 lb"].
    canopy, weight, ..., gravity
        The scenario, as for :func:`dispersion` (inputs may hold distributions).
    n : int  Samples per evaluation under distributions (1 without) [-].
    seed : int  Seed (common random numbers across evaluations) [-].
    rank_correlation : sequence of str or dict, optional  As for :func:`dispersion`.
    config : str, optional  A TOML file as for :func:`dispersion` (scenario, n, seed,
        chunk_size, rank_correlation); keywords given here win over it.
    chunk_size : int  Samples per chunk of each evaluation [-].
    progress : bool, optional  A progress bar of the evaluations on stderr (None: only when
        stderr is a terminal and inputs are dispersed).

    Returns
    -------
    chute.studies.dispersion.design.DesignResult  ``to_dict()`` (the JSON of ``chute design
    --json``), ``to_frame()`` (the coarse scan).
    """
    from chute.studies.dispersion.design import design_study

    return design_study(
        scenario,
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
    output: Any,
    n: int | None = None,
    grid: Any = None,
    seed: int | None = None,
    weight: Any = None,
    density: Any = None,
    v0: Any = None,
    sigma0: Any = None,
    sigma_f: Any = None,
    k: Any = None,
    altitude: Any = None,
    log: Any = None,
    linear: Any = None,
    config: str | None = None,
    chunk_size: int | None = None,
    resume: bool = False,
    scheduler: Any = None,
    scheduler_timeout: Any = "30 s",
    progress: bool | None = None,
    _notify: Callable[[str, str], None] | None = None,
):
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
    config : str, optional  TOML file of ranges, n, seed, grid, chunk_size (inputs win).
    chunk_size : int, optional  Designs per chunk (default 2^20).
    resume : bool  Continue an interrupted run of the same sweep (complete chunks kept beside
        the file); the finished file equals an uninterrupted run's.
    scheduler : str or distributed.Client, optional  Dask scheduler, e.g. "tcp://h:8786".
    scheduler_timeout : quantity  Time to connect to the scheduler [e.g. "30 s"].
    progress : bool, optional  Progress bar on stderr (None: only on a terminal).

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
        config=config,
        chunk_size=chunk_size,
    )
    timeout = parse_quantity(scheduler_timeout, "scheduler_timeout", "time")
    if not 0.0 < timeout <= 3600.0:
        raise InputError("scheduler_timeout", f"must be in 0-3600 s, got {timeout:g} s")
    return sweep_file(
        spec,
        output,
        chunk_size=chunk,
        warnings=warnings,
        resume=resume,
        scheduler=scheduler,
        timeout=timeout,
        progress=progress,
        notify=_notify,
    )


@command()
def scaling(
    *,
    input: str | None = None,
    n: int = 2000,
    seed: int = 1,
    all_peaks: bool = False,
):
    """Fit the scaling laws (Eqs. 11-13) over a sweep and compare with the paper: ``chute scaling``.

    Parameters
    ----------
    input : str, optional  A sweep file (.csv or .parquet from ``chute sweep``); default an own
        random sweep of ``n`` designs (default ranges) solved in memory.
    n : int  Designs of the own sweep.
    seed : int  Seed of the own sweep.
    all_peaks : bool  Also use designs whose peak is at the start or end of slider descent.

    Returns
    -------
    chute.studies.scaling.fit.ScalingResult  ``to_dict()``, ``to_frame()`` (the designs
    fitted) and ``plot(ax=...)`` (Fig. 9).
    """
    from chute.studies.scaling.fit import scaling_study

    return scaling_study(input=input, n=n, seed=seed, all_peaks=all_peaks)


@command()
def universal(*, r_p: Any, z0: Any, sigma_ratio: Any, check: bool = False):
    """Look up the universal map of the dimensionless IPM: ``chute universal``.

    Parameters
    ----------
    r_p : float, str or list  R_p [-]: one value or a comma list (``"1e3,1e4"``).
    z0 : float, str or list  Z0 = (v0/v_T)^2 [-].
    sigma_ratio : float, str or list  Sigma_f/Sigma0 [-].
    check : bool  Also solve each point directly and report both.

    Returns
    -------
    chute.core.universal.UniversalTable  ``to_dict()`` (one object a point), ``to_frame()``.
    """
    from chute.core.universal import universal_table

    return universal_table(r_p, z0, sigma_ratio, check=check)


@command("design-map", shared={"z": SCENARIO_KEYWORDS})
def design_map(
    *,
    x: Any = None,
    x_range: Any = None,
    y: Any = None,
    y_range: Any = None,
    n: Any = 100,
    z: str = "a_max",
    **scenario: Any,
):
    """a_max/g (or t_f) over a grid of two inputs around a design (the web page's design map).

    Parameters
    ----------
    x, y : str  Inputs along the axes: weight, density, v0, sigma0, sigma_f, k, altitude,
        v_ff, t_ep (different).
    x_range, y_range : str  ``"MIN,MAX"`` with units [e.g. "500 N,1400 N"].
    n : int  Points along each axis (2-400).
    z : str  ``"a_max"`` (a_max/g) or ``"t_f"`` (end of slider descent [s]).
    canopy, weight, ... gravity
        The design (:func:`chute.scenario.resolve_inputs`), as for :func:`simulate`.

    Returns
    -------
    chute.studies.design_map.DesignMap  ``to_dict()`` (the JSON of ``/api/map``),
    ``to_frame()``, ``plot(ax=...)``.
    """
    from chute.studies.design_map import design_map as run

    return run(x=x, x_range=x_range, y=y, y_range=y_range, n=n, z=z, **scenario)


@command("scaling-view", shared={None: SCENARIO_KEYWORDS})
def scaling_view(**scenario: Any):
    """a_max/g vs R_p around a design: Eq. 11 and the exact curve with K varied (the web
    page's scaling view, the paper's Fig. 9 with the design on it).

    Parameters
    ----------
    canopy, weight, ... gravity
        The design (:func:`chute.scenario.resolve_inputs`), as for :func:`simulate`.

    Returns
    -------
    chute.studies.design_map.ScalingView  ``to_dict()`` (the JSON of ``/api/scaling``),
    ``to_frame()``.
    """
    from chute.studies.design_map import scaling_view as run

    return run(**scenario)


# --------------------------------------------------------------------------------------------
# size_scaling, k_scaling
# --------------------------------------------------------------------------------------------


@command("size-scaling", shared={"opening": SIZE_SCALING_KEYWORDS})
def size_scaling(
    *,
    sigma: Any = "0.89",
    opening: str = "both",
    **scenario: Any,
):
    """Size scaling of a_max and t_max (Eqs. 14-20, Fig. 10): ``chute size-scaling``.

    Chute 2 = chute 1 with all lengths x sigma (Sigma0, Sigma_f ~ sigma^2, t_ep ~ sigma,
    K ~ sigma^3; v0 from Eq. 8, or v0 = v_ff for instant openings), by the paper's power laws
    (Eqs. 15-18) and by full IPM simulation.

    Parameters
    ----------
    sigma : str, float or list  Scale factor(s) [-]: one value or a comma list (default 0.89,
        Sabre 120/150).
    opening : str  ``"nominal"``, ``"instant"`` or ``"both"``.
    canopy, weight, ... gravity
        Chute 1 (:func:`chute.scenario.resolve_inputs`; v0 comes from Eq. 8), default the
        catalog's Sabre 150 reference deployment.

    Returns
    -------
    chute.studies.scaling.size.SizeScalingResult  ``to_dict()`` (one object a point),
    ``to_frame()``, ``plot(ax=...)`` (Fig. 10).
    """
    from chute.studies.scaling.size import size_scaling_study

    return size_scaling_study(sigma=sigma, opening=opening, **scenario)


@command("k-scaling", shared={"no_simulation": SCENARIO_KEYWORDS})
def k_scaling(
    *,
    a_max_g: Any = None,
    t_max: Any = None,
    k2: Any = None,
    density2: Any = None,
    altitude2: Any = None,
    no_simulation: bool = False,
    **scenario: Any,
):
    """Predict a_max and t_max at another rho K (Eqs. 21-22): ``chute k-scaling``.

    Parameters
    ----------
    a_max_g : float, optional  Measured peak deceleration of design 1 [g] (with ``t_max``;
        default: design 1 simulated from the scenario).
    t_max : quantity, optional  Measured time of that peak [e.g. "0.46 s"].
    k2 : float, optional  K of design 2 [-] (default: design 1's).
    density2 : quantity, optional  Air density of design 2 (default: design 1's).
    altitude2 : quantity, optional  Altitude of design 2 for the ISA, instead of ``density2``.
    no_simulation : bool  The power law only.
    canopy, weight, ... gravity
        Design 1 (:func:`chute.scenario.resolve_inputs`), as for :func:`simulate`.

    Returns
    -------
    chute.studies.scaling.k.KScalingStudy  ``to_dict()``, ``to_frame()`` (one row a method).
    """
    from chute.studies.scaling.k import k_scaling_study

    return k_scaling_study(
        a_max_g=a_max_g,
        t_max=t_max,
        k2=k2,
        density2=density2,
        altitude2=altitude2,
        no_simulation=no_simulation,
        **scenario,
    )


# --------------------------------------------------------------------------------------------
# fit, synth
# --------------------------------------------------------------------------------------------


@command(shared={"population": RISER_SCENARIO_KEYWORDS})
def synth(
    *,
    out: Any = None,
    flysight: Any = None,
    n: int = 1,
    same_canopy: bool = False,
    kind: str | None = None,
    population: str = "default",
    rate: Any = "1000 Hz",
    noise: Any = "20 N",
    f_n: Any = "6 Hz",
    zeta: Any = "0.15",
    fluctuation: Any = "0.02",
    snatch: Any = None,
    payload_mass: Any = None,
    seed: int = 0,
    units: str = "lbf",
    hand_switch: bool = False,
    switch_delay: Any = "0.15 s",
    **scenario: Any,
):
    """Write a synthetic jump with its truth: ``chute synth``.

    Parameters
    ----------
    out : path
        The riser-load CSV to write (its truth goes beside it as ``NAME.truth.json``): snatch
        pulse, early pressurization at Sigma0, the IPM slider descent, a line/riser
        spring-damper with a stochastic drag fluctuation, and Gaussian sensor noise
        (:mod:`chute.riser.synth`).
    flysight : path
        Instead of ``out``: a folder for synthetic FlySight 2 jumps (TRACK.CSV, SENSOR.CSV and
        truth.json; in ``flysight/jump_NNN`` with ``n > 1``), seeded, with real-log artefacts
        (:mod:`chute.flysight.synth`).
    n : int  With ``flysight``: the number of jumps [1, 10000].
    same_canopy : bool  With ``flysight``: one jumper and canopy (W, Sigma0, Sigma_f, K) for all.
    kind : str, optional  With ``flysight``: ``"free_fall"`` or ``"hop_and_pop"`` (default:
        60/40 at random).
    population : str  With ``flysight``: ``"default"`` or ``"real"`` (jumps built to issue
        21's statistics of 49 real free falls: plateau, Sigma0, v0, peaks, weak peak-v_ff
        correlation; :func:`chute.flysight.synth.config.real_config`).
    canopy, weight, mass, density, altitude, temperature_offset, v_ff, t_ep, k, sigma0, sigma_f,
    area, cd_final, slider_area, sigma0_factor, gravity
        The scenario of the riser-load jump (:func:`chute.scenario.resolve_inputs`; default the
        paper's Sabre 150 reference deployment); v0 by Eq. 8 from ``v_ff`` and ``t_ep``.
    rate : quantity  Sample rate [e.g. "1000 Hz"].
    noise : quantity  Sensor noise standard deviation [force, e.g. "20 N"].
    f_n : quantity  Line natural frequency [e.g. "6 Hz"].
    zeta : number  Line damping ratio [-].
    fluctuation : number  Relative rms of the drag fluctuation [-].
    snatch : quantity, optional  Snatch pulse height [force] (default: the weight).
    payload_mass : quantity, optional  Mass on the risers (default the total mass).
    seed : int  Random seed (with ``flysight``: of the first jump, the next ones seed + 1, ...).
    units : str  Force unit of the CSV: ``"lbf"`` or ``"N"``.
    hand_switch : bool  Record a hand-switch channel.
    switch_delay : quantity  The jumper's hand-switch reaction delay [time].

    Returns
    -------
    chute.riser.synth.SynthResult (``out``: ``to_dict()``, ``to_frame()`` the record) or
    chute.flysight.synth.write.FlysightSynthResult (``flysight``: one row a jump).
    """
    if flysight is not None:
        from chute.flysight.synth.write import synth_flysight

        if out is not None:
            raise InputError("flysight", "writes a folder: give flysight without out")
        return synth_flysight(
            flysight, seed=seed, n=n, kind=kind, same_canopy=same_canopy, population=population
        )
    if out is None:
        raise InputError("out", "give the output CSV (or flysight, a folder)")
    from chute.riser.synth import synth_record

    return synth_record(
        out,
        scenario=scenario,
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


@command(shared={"model": FIT_SCENARIO_KEYWORDS, "fit_fill_time": FIT_SEQUENCE_KEYWORDS})
def fit(
    *,
    reference: Any,
    predict: Any = (),
    model: str = "ipm",
    payload_mass: Any = None,
    fit_sigma0: bool = False,
    fit_t_ep: bool = True,
    stage_source: str = "auto",
    line_frequency: Any = "auto",
    fit_line_frequency: bool = False,
    fit_fill_time: bool = False,
    **given: Any,
):
    """Fit K on a reference riser-load jump, predict other jumps by their v0: ``chute fit``.

    Detects the snatch and slider-descent peaks, takes v0 from Eq. 8 with the measured t_ep and
    the given v_ff, fits K (and t_ep, optionally Sigma0) to the slider-descent part of the
    reference record, then predicts each ``predict`` jump with the same K, Sigma0, Sigma_f, W, rho
    and its own v0 (:mod:`chute.riser.fit`). t_ep is measured, not an input.

    Parameters
    ----------
    reference : path  The reference jump (riser-load CSV, :func:`chute.io.riser.read_riser_csv`).
    predict : sequence of path  Other jumps of the same configuration (``model="ipm"`` only).
    model : str
        ``"ipm"`` (default): the two-stage IPM on the slider descent. ``"sequence"``: the
        whole-opening model over the whole record (:mod:`chute.riser.fit_sequence`).
    canopy, weight, mass, density, altitude, temperature_offset, v_ff, sigma0, sigma_f, area,
    cd_final, slider_area, sigma0_factor, gravity
        The configuration (:func:`chute.scenario.resolve_inputs`), quantities with units;
        ``v_ff`` is needed for Eq. 8 (default the reference deployment's).
    k : number, optional  Start value of K [-] (default 0.08, the start of
        :func:`chute.riser.fit.fit_reference`, with ``"ipm"``; the canopy's K with ``"sequence"``).
    payload_mass : quantity, optional  Mass on the risers m_p in a = F/m_p - g (default the
        total mass; ``"ipm"`` only).
    fit_sigma0 : bool  Fit Sigma0 as well.
    fit_t_ep : bool  Fit t_ep (default); False keeps the detected t_ep on the reference.
    stage_source : str  Start of slider descent from the hand switch when present
        (``"auto"``), the peak rule (``"peak"``) or the switch (``"switch"``).
    line_frequency : str or quantity  Line natural frequency in the fit: ``"auto"`` (the
        record's spectral peak), ``"none"`` (no line dynamics; rigid lines with ``"sequence"``)
        or e.g. ``"6 Hz"`` [Hz].
    fit_line_frequency, fit_fill_time : bool  ``"sequence"`` only: fit the line frequency (start
        value ``line_frequency``) and the drag area's growth time to Sigma0 (start ``fill_time``).
    canopy_mass, line_ea, line_damping, path_angle, glide_ratio, snatch_speed, line_length,
    apparent_mass_coeff, payload_drag_area, glide_sink, glide_tau, glide_duration, fill_time,
    rigid_lines
        ``"sequence"`` only: the whole-opening model's inputs (as :func:`simulate`).

    Returns
    -------
    chute.riser.fit_results.RiserFit (``"ipm"``) or chute.riser.fit_results.SequenceFitResult
    (``"sequence"``): ``to_dict()`` (``{"reference", "predictions", ...}``), ``to_frame()`` (one
    row a jump) and ``plot(ax=...)``.
    """
    values = locals()
    if model not in ("ipm", "sequence"):
        raise InputError("model", f"must be 'ipm' or 'sequence', got {model!r}")
    if stage_source not in ("auto", "peak", "switch"):
        raise InputError("stage_source", f"must be auto, peak or switch, got {stage_source!r}")
    if isinstance(predict, str) or not hasattr(predict, "__iter__"):
        predict = [predict]
    predict = list(predict)
    scenario = _given(given, FIT_SCENARIO_KEYWORDS)
    sequence = _given(given, FIT_SEQUENCE_KEYWORDS)
    if given.get("rigid_lines") is False:
        sequence.pop("rigid_lines", None)
    from chute.riser.fit import fit_jumps, fit_whole_opening

    common = dict(fit_t_ep=fit_t_ep, fit_sigma0=fit_sigma0, stage_source=stage_source)
    _check_fit_model(values, predict, sequence)
    if model == "sequence":
        return fit_whole_opening(
            reference,
            scenario=scenario,
            sequence=sequence,
            fit_line_frequency=fit_line_frequency,
            fit_fill_time=fit_fill_time,
            line_frequency=line_frequency,
            **common,
        )
    k = scenario.pop("k", None)
    return fit_jumps(
        reference,
        predict,
        scenario=scenario,
        payload_mass=payload_mass,
        k=k,
        line_frequency=line_frequency,
        **common,
    )


def _check_fit_model(values: dict[str, Any], predict: list, sequence: dict[str, Any]) -> None:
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
    track: Any,
    sensor: Any = None,
    reference: Any = None,
    speed: str = "total",
    half_width: Any = "0.25 s",
    leap_seconds: Any = "0 s",
    canopy: Any = None,
    weight: Any = None,
    mass: Any = None,
    density: Any = None,
    altitude: Any = None,
    temperature_offset: Any = None,
    sigma0: Any = None,
    sigma_f: Any = None,
    area: Any = None,
    cd0: Any = None,
    cd_final: Any = None,
    k: Any = None,
    model: str = "ipm",
    canopy_mass: Any = None,
    line_frequency: Any = None,
    line_damping: Any = None,
    glide_ratio: Any = None,
    compare_models: str = "default",
    workers: int | None = None,
    scheduler: Any = None,
    scheduler_timeout: Any = "30 s",
    progress: bool | None = None,
    output: Any = None,
    resume: bool = False,
):
    """Find the opening in FlySight logs and fit t_ep, v0 and K: ``chute flysight``.

    Parameters
    ----------
    track : path
        A FlySight 1 or 2 track CSV (one jump), or a folder of them (every jump analysed in
        parallel, with a summary; a FlySight 2 ``TRACK.CSV`` uses the ``SENSOR.CSV`` beside it).
    sensor : path, optional  One jump: the FlySight 2 SENSOR.CSV (IMU peak).
    reference : path, optional  Folder mode: the jump whose fitted K predicts the others (each
        with its own v_ff and t_ep, the same Sigma0, Sigma_f, W; K scaled with rho).
    speed : str  Speed fitted: ``"total"`` (3-D ground speed), ``"vertical"`` or ``"air"``
        (3-D minus the free-fall wind).
    half_width : quantity  Half-width of the differentiating window [0.05 s, 2 s].
    leap_seconds : quantity  GPS-UTC offset removed from the SENSOR $TIME clock [0 s, 60 s].
    canopy, weight, mass, density, altitude, temperature_offset, sigma0, sigma_f
        Jumper and canopy, quantities with units (default the paper's Sabre 150 reference
        deployment; density from the ISA at the deployment altitude).
    area : quantity, optional  Canopy area S: Sigma0 = cd0 S, Sigma_f = cd_final S.
    cd0, cd_final : number, optional  With ``area`` (defaults 20/150 and the catalog's 2.5).
    k : number, optional  Hold K at this value [-] (fit t_ep only).
    model : str  ``"ipm"`` (two-stage IPM) or ``"sequence"`` (snatch, elastic lines, glide).
    canopy_mass, line_frequency, line_damping, glide_ratio
        ``model="sequence"`` only (defaults 3 kg, 6 Hz, 0.15, 2.5).
    compare_models : str  Models compared on each jump's residuals (``model_selection``):
        ``"default"`` (the IPM and the power-law drag-area growth), ``"all"`` (and the
        whole-opening sequence model: slow) or ``"none"``.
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
    a jump) and ``plot(ax=...)``.
    """
    from pathlib import Path

    from chute.flysight.report import OPTION_KEYS

    values = locals()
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
