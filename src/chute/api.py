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


# --------------------------------------------------------------------------------------------
# dispersion, design
# --------------------------------------------------------------------------------------------


def _with_config(func: F) -> F:
    """Let a TOML file (the keyword ``config``) give the keywords a call leaves out (see
    :func:`chute.studies.dispersion.inputs.load_config`); the keywords given win."""

    @functools.wraps(func)
    def merged(**kwargs: Any) -> Any:
        path = kwargs.get("config")
        if path is not None:
            from chute.studies.dispersion.inputs import config_keywords

            names = inspect.signature(func).parameters
            from_file = config_keywords(path, SCENARIO_KEYWORDS)
            kwargs = {
                **{k: v for k, v in from_file.items() if k in names},
                **{k: v for k, v in kwargs.items() if v is not None},
            }
        return func(**kwargs)

    return merged  # type: ignore[return-value]


@command()
@_with_config
def dispersion(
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

    Returns
    -------
    chute.studies.dispersion.run.DispersionResult  ``to_dict()`` (the JSON of ``chute
    dispersion --json``), ``to_frame(table)`` (percentiles, exceedance, sensitivity) and
    ``plot(ax=...)`` (histogram, exceedance, sensitivity).
    """
    from chute.studies.dispersion.run import dispersion_study

    values = locals()
    return dispersion_study(
        _given(values, SCENARIO_KEYWORDS),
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
    )


@command()
@_with_config
def design(
    *,
    vary: str,
    range: Any,  # noqa: A002 - the option's name (``--range``)
    target: str,
    slider_mass_ref: Any = None,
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
    n: int = 100_000,
    seed: int = 0,
    rank_correlation: Any = None,
    config: str | None = None,
    chunk_size: int = 1 << 20,
):
    """The value of one design variable at which a target on a_max is just met: ``chute design``.

    Parameters
    ----------
    vary : str  The design variable: ``sigma0``, ``slider_area``, ``slider_mass``, ``v_ff``,
        ``weight`` or ``altitude`` (:data:`chute.studies.dispersion.design.VARIABLES`).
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

    Returns
    -------
    chute.studies.dispersion.design.DesignResult  ``to_dict()`` (the JSON of ``chute design
    --json``), ``to_frame()`` (the coarse scan).
    """
    from chute.studies.dispersion.design import design_study

    values = locals()
    return design_study(
        _given(values, SCENARIO_KEYWORDS),
        vary=vary,
        range=range,
        target=target,
        slider_mass_ref=slider_mass_ref,
        n=n,
        seed=seed,
        rank_correlation=rank_correlation,
        chunk_size=chunk_size,
    )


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
