"""Units at the edge of the dispersion and design studies: scenario strings -> SI specs.

A scenario is the keywords of :func:`chute.simulation.resolve_inputs` (quantities with units), any of
which (see :data:`chute.studies.dispersion.run.INPUTS`) may instead hold a distribution string
(:mod:`chute.studies.dispersion.distributions`). The fixed values and each distribution's median are
resolved once by resolve_inputs (same defaults, same checks, same messages as ``chute
simulate``); the samples then follow the same rules in SI (:func:`scenario_arrays`).

Accelerations (``limit``, ``target``) are written in g (standard gravity, ``"5 g"``: in
this context ``g`` is g0 = 9.80665 m/s^2, not the gram) or in any acceleration unit
(``"49 m/s^2"``, ``"160 ft/s^2"``).
"""

from __future__ import annotations

from typing import Any

from chute.errors import InputError
from chute.io.files import FileSource, file_source
from chute.studies.dispersion.distributions import looks_like_distribution, parse_distribution
from chute.studies.dispersion.spec import INPUTS, Nominal, make_spec

#: dimension -> SI unit written when a median is handed to resolve_inputs
_SI_TEXT = {
    "force": "N",
    "mass": "kg",
    "density": "kg/m^3",
    "length": "m",
    "temperature_difference": "delta_degC",
    "speed": "m/s",
    "time": "s",
    "area": "m^2",
}


def value_parser(name: str):
    """``(value, field) -> float [SI]`` for a scenario input (refuses missing or wrong units)."""
    from chute.units import parse_dimensionless, parse_mass, parse_quantity, parse_weight

    dim = INPUTS[name]
    if dim == "force":
        return parse_weight
    if dim == "mass":
        return parse_mass
    if dim == "dimensionless":
        return parse_dimensionless
    return lambda v, f: parse_quantity(v, f, dim)


def si_text(name: str, value: float) -> Any:
    """An SI value written back as a quantity string resolve_inputs accepts."""
    dim = INPUTS[name]
    return value if dim == "dimensionless" else f"{value!r} {_SI_TEXT[dim]}"


def parse_acceleration_g(value: Any, field: str) -> float:
    """A limit on a_max in g (``"5 g"`` is 5 g0; ``"49 m/s^2"``; read by
    :func:`chute.units.parse_g`), > 0 [g]."""
    from chute.units import parse_g

    g = parse_g(value, field)
    if not g > 0.0:
        raise InputError(field, f"a limit on a_max must be > 0 g, got {value!r}")
    return g


def split_scenario(scenario: dict[str, Any], *, files: FileSource | None = None):
    """(fixed keywords for resolve_inputs with medians substituted, {name: Distribution}).

    ``files``: where the distributions that name a file read it, as for
    :func:`~chute.studies.dispersion.distributions.parse_distribution` (None: the file
    system)."""
    fixed, dists = {}, {}
    for name, value in scenario.items():
        if value is None:
            continue
        if looks_like_distribution(value):
            if name not in INPUTS:
                raise InputError(name, "cannot hold a distribution")
            d = parse_distribution(value, name, value_parser(name), files=files)
            dists[name] = d
            fixed[name] = si_text(name, d.median())
        else:
            fixed[name] = value
    return fixed, dists


def resolve_nominal(fixed: dict[str, Any]) -> Nominal:
    """The nominal scenario [SI] through :func:`chute.simulation.resolve_inputs`."""
    from chute.scenario import resolve_inputs
    from chute.units import parse_quantity

    r = resolve_inputs(**fixed)
    p = r.params
    if p.dsigma0 != 0.0:
        raise InputError(
            "dsigma0", "dispersion and design solve with dSigma/dt(0) = 0 (the batch solver)"
        )
    d_t = 0.0
    if fixed.get("temperature_offset") is not None:
        d_t = parse_quantity(
            fixed["temperature_offset"], "temperature_offset", "temperature_difference"
        )
    return Nominal(
        **r.values("weight", "mass", "density", "v0", "v_ff", "t_ep", "k", "sigma0", "sigma_f"),
        altitude=r.altitude,
        temperature_offset=d_t,
        weight_given=fixed.get("weight") is not None or fixed.get("mass") is None,
        area=r.area,
        sized=sized_values(r, fixed),
    )


def sized_values(r, fixed: dict[str, Any]) -> tuple[str, ...]:
    """The values of resolved inputs ``r`` that follow the canopy's size (see Nominal.sized):
    those among sigma0, sigma_f, k, t_ep not given directly (nor Sigma0 by a slider area)."""
    out = []
    for name in ("sigma0", "sigma_f", "k", "t_ep"):
        if name == "t_ep" and r.t_ep is None:
            continue
        if name == "sigma0" and fixed.get("slider_area") is not None:
            continue
        if r.sources.get(name) != "option":
            out.append(name)
    return tuple(out)


def parse_rank_correlation(items) -> dict[tuple[str, str], float]:
    """``["weight,v_ff=0.5", ...]`` or ``{"weight,v_ff": 0.5}`` -> {(a, b): rho}."""
    out: dict[tuple[str, str], float] = {}
    pairs = (
        items.items() if isinstance(items, dict) else (str(s).split("=", 1) for s in items or [])
    )
    for pair in pairs:
        try:
            key, rho = pair
            a, b = (x.strip().replace("-", "_") for x in str(key).split(","))
            out[(a, b)] = float(rho)
        except ValueError:
            raise InputError(
                "rank_correlation", f"expected 'NAME,NAME=RHO', got {pair!r}"
            ) from None
    return out


def count_input(value: Any, field: str) -> int:
    """An integer input (an int, or a string of one, as a query sends it)."""
    if isinstance(value, bool):
        raise InputError(field, f"must be an integer, got {value!r}")
    if isinstance(value, int):
        return value
    if isinstance(value, float) and value.is_integer():
        return int(value)
    try:
        return int(str(value).strip())
    except ValueError:
        raise InputError(field, f"must be an integer, got {value!r}") from None


def spec_from_scenario(
    scenario: dict[str, Any],
    *,
    n: int,
    seed: int = 0,
    limits: list | tuple | str | None = (),
    rank_correlation=None,
    percentiles=None,
    altitude_loss: bool = True,
    files: FileSource | None = None,
):
    """A :class:`~chute.studies.dispersion.run.DispersionSpec` from scenario strings.

    Parameters
    ----------
    scenario : dict  resolve_inputs keywords; values are quantities or distribution strings.
    n, seed : int  Samples, seed (an int, or a string of one, as a query sends it).
    limits : list or str  Exceedance limits, accelerations (``"5 g"``).
    rank_correlation : list of 'A,B=RHO', one such str, or dict, optional  Spearman rank
        correlations.
    percentiles : tuple of float, optional  Percentiles reported (default 50, 90, 99, 99.9).
    altitude_loss : bool  Compute the altitude lost during the opening (default True).
    files : chute.io.files.FileSource, optional  Where ``empirical(FILE, ...)`` and
        ``flysight(FILE)`` read FILE (None: the file system; the server: only the uploaded
        files, :class:`~chute.io.files.Uploads`).
    """
    n, seed = count_input(n, "n"), count_input(seed, "seed")
    limits = [limits] if isinstance(limits, str) else list(limits or ())
    if isinstance(rank_correlation, str):
        rank_correlation = [rank_correlation]
    fixed, dists = split_scenario(scenario, files=files)
    nominal = resolve_nominal(fixed)
    kw = {} if percentiles is None else {"percentiles": tuple(percentiles)}
    kw["altitude_loss"] = altitude_loss
    return make_spec(
        nominal,
        dists,
        n=n,
        seed=seed,
        limits_g=tuple(parse_acceleration_g(x, "limit") for x in limits),
        rank_correlation=parse_rank_correlation(rank_correlation) if rank_correlation else None,
        **kw,
    )


#: keys of a dispersion TOML file -> keyword of chute.api.dispersion / chute.api.design
CONFIG_KEYS: dict[str, str] = {
    "scenario": "scenario",
    "n": "n",
    "seed": "seed",
    "limits": "limit",
    "chunk_size": "chunk_size",
    "sensitivity_n": "sensitivity_n",
    "human_n": "human_n",
    "rank_correlation": "rank_correlation",
}


def load_config(path: str, files: FileSource | None = None) -> dict[str, Any]:
    """Read a dispersion TOML file: ``[scenario]`` name = "quantity or distribution", ``n``,
    ``seed``, ``limits = ["5 g", ...]``, ``chunk_size``, ``sensitivity_n``, ``human_n``,
    ``[rank_correlation]`` "a,b" = rho.

    ``files``: where to read ``path`` (None: the file system); errors name ``config``."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib

    raw = file_source(files).read(str(path), "config")
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except ValueError as exc:  # TOMLDecodeError, UnicodeDecodeError are ValueErrors
        text = " ".join(str(exc).split())[:120]
        raise InputError("config", f"cannot read {str(path)!r} as TOML: {text}") from None
    unknown = sorted(set(data) - set(CONFIG_KEYS))
    if unknown:
        raise InputError(
            "config", f"unknown key {unknown[0]!r}; expected one of {sorted(CONFIG_KEYS)}"
        )
    return data


def config_keywords(path: str, scenario_names, files: FileSource | None = None) -> dict[str, Any]:
    """The keywords of ``chute.api.dispersion``/``design`` a TOML file gives (see
    :func:`load_config`): the ``[scenario]`` entries as scenario keywords (strings), ``limits``
    as ``limit``, the counts as integers. Keywords given to the call take precedence.

    ``files``: where to read ``path``, a :class:`~chute.io.files.FileSource` (None: the file
    system; ``chute serve``: only the request's files)."""
    cfg = load_config(path, files)
    out: dict[str, Any] = {}
    for key, value in cfg.items():
        name = CONFIG_KEYS[key]
        if name == "scenario":
            if not isinstance(value, dict):
                raise InputError("config", "scenario must be a table [scenario]")
            for k, v in value.items():
                if k not in scenario_names:
                    raise InputError(
                        "config", f"unknown scenario input {k!r}; expected one of {scenario_names}"
                    )
                out[k] = str(v)
        elif name in ("n", "seed", "chunk_size", "sensitivity_n", "human_n"):
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            if isinstance(value, bool) or not isinstance(value, int):
                raise InputError("config", f"{key} must be an integer, got {value!r:.40}")
            out[name] = value
        elif name == "limit":
            out[name] = [value] if isinstance(value, str) else list(value)
        else:
            out[name] = value
    return out
