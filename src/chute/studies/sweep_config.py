"""The inputs of a sweep: range strings, variable lists, grid counts and the TOML config file
(``chute sweep --config FILE.toml``), checked and turned into a :class:`~chute.studies.sweep.SweepSpec`.

Every key of a config is checked (type, range, known name) and an error names it as a dotted
field under ``config``, e.g. ``config.ranges.v0`` or ``config.n`` (the CLI spells them
``--config ranges.v0``).
"""

from __future__ import annotations

from typing import Any

from chute.errors import InputError
from chute.studies.sweep import MAX_CHUNK, MAX_DESIGNS, VARIABLES


def load_config(path: str) -> dict[str, Any]:
    """Read a sweep TOML file: ``[ranges]`` of ``name = ["min", "max"]`` (quantities with units,
    or one value), optional ``log = [names]`` / ``linear = [names]`` (sampling), ``n``, ``seed``,
    ``chunk_size`` and ``[grid]``
    ``name = count``. Returns the raw tables (parsed by :func:`build_spec` with chute.units), checked
    against the schema (:func:`validate_config`)."""
    return validate_config(read_toml(path))


def read_toml(path: str) -> dict[str, Any]:
    """Read a TOML file for ``config``; one-line InputError (field ``config``) when it cannot be
    read."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise InputError("config", f"file {path!r} not found") from None
    except IsADirectoryError:
        raise InputError("config", f"{path!r} is a directory") from None
    except (OSError, ValueError) as exc:  # TOMLDecodeError, UnicodeDecodeError are ValueErrors
        text = " ".join(str(exc).split())[:120]
        raise InputError("config", f"cannot read {path!r} as TOML: {text}") from None
    return data


#: The keys of a sweep config.
CONFIG_KEYS = ("n", "seed", "chunk_size", "grid", "ranges", "log", "linear")


def _int_key(data, key: str, low: int, high: int) -> None:
    if key not in data:
        return
    v = data[key]
    if isinstance(v, bool) or not isinstance(v, int):
        raise InputError(f"config.{key}", f"must be an integer, got {v!r:.40}")
    if not low <= v <= high:
        raise InputError(f"config.{key}", f"must be in {low}..{high:g}, got {v}")


def validate_config(data: dict[str, Any]) -> dict[str, Any]:
    """Check a sweep config against its schema; InputError naming the key (``config.n``).

    Schema: ``n`` int 1..MAX_DESIGNS; ``seed`` int >= 0; ``chunk_size`` int 1..MAX_CHUNK;
    ``[grid]`` variable = int count >= 1; ``[ranges]`` variable (or ``altitude``) = a quantity
    string, a number (K) or a list of one or two of them; ``log``/``linear`` a list of
    variable names (or one comma-separated string). Unknown keys are refused.
    """
    unknown = [k for k in data if k not in CONFIG_KEYS]
    if unknown:
        raise InputError(
            f"config.{unknown[0]}", f"unknown key; expected one of {', '.join(CONFIG_KEYS)}"
        )
    _int_key(data, "n", 1, MAX_DESIGNS)
    _int_key(data, "seed", 0, 2**63 - 1)
    _int_key(data, "chunk_size", 1, MAX_CHUNK)
    for table in ("grid", "ranges"):
        if table in data and not isinstance(data[table], dict):
            raise InputError(f"config.{table}", f"must be a table [{table}]")
    for name, count in data.get("grid", {}).items():
        if name not in VARIABLES:
            raise InputError(f"config.grid.{name}", f"unknown variable; expected {list(VARIABLES)}")
        _int_key({f"grid.{name}": count}, f"grid.{name}", 1, MAX_DESIGNS)
    for name, value in data.get("ranges", {}).items():
        if name not in VARIABLES and name != "altitude":
            raise InputError(
                f"config.ranges.{name}", f"unknown variable; expected {list(VARIABLES)}"
            )
        items = value if isinstance(value, list) else [value]
        if not 1 <= len(items) <= 2 or not all(
            isinstance(v, str | int | float) and not isinstance(v, bool) for v in items
        ):
            raise InputError(
                f"config.ranges.{name}",
                f'expected ["MIN", "MAX"] or one value (quantities with units), got {value!r:.60}',
            )
    for key in ("log", "linear"):
        if key in data:
            v = data[key]
            ok = isinstance(v, str) or (isinstance(v, list) and all(isinstance(x, str) for x in v))
            if not ok:
                raise InputError(f"config.{key}", f"expected a list of names, got {v!r:.60}")
    return data


def parse_names(text: Any, field: str) -> list[str]:
    """Variable names from ``"k,sigma0"`` or a list; InputError ``field`` for an unknown one."""
    items = text if isinstance(text, list | tuple) else [s.strip() for s in str(text).split(",")]
    names = [str(s) for s in items if str(s)]
    for name in names:
        if name not in VARIABLES:
            raise InputError(field, f"unknown variable {name!r}; expected {list(VARIABLES)}")
    return names


def parse_bounds(
    value: Any,
    field: str,
    dimension: str,
    name: str | None = None,
    warnings: list[str] | None = None,
) -> tuple[float, float]:
    """``"min,max"`` (or a list of two, or one value) -> (low, high) in SI.

    Parameters
    ----------
    value : str, quantity or list  ``"20 m/s,60 m/s"``, ``["20 m/s", "60 m/s"]`` or one value.
    field : str  The input named in errors (``v0``, ``config.ranges.v0``).
    dimension : str  Dimension for :mod:`chute.units` (``"force"``, ``"dimensionless"``, ...).
    name : str, optional  A key of :data:`chute.core.envelope.ENVELOPE`: both bounds are checked
        against the envelope; impossible bounds raise InputError, unusual ones append to
        ``warnings``.
    """
    from chute.units import parse_dimensionless, parse_quantity, parse_weight

    parts = list(value) if isinstance(value, list | tuple) else str(value).split(",")
    if not 1 <= len(parts) <= 2:
        raise InputError(field, f"expected 'MIN,MAX' or one value, got {value!r}")

    def one(v):
        if dimension == "dimensionless":
            return parse_dimensionless(v, field)
        if dimension == "force":
            return parse_weight(v if not isinstance(v, str) else v.strip(), field)
        return parse_quantity(v if not isinstance(v, str) else v.strip(), field, dimension)

    bounds = [one(v) for v in parts]
    low, high = bounds[0], bounds[-1]
    if low > high:
        raise InputError(field, f"min must not exceed max, got {value!r}")
    if name is not None:
        from chute.core import envelope

        for b in dict.fromkeys((low, high)):
            text = envelope.check(name, b, field)
            if text and warnings is not None:
                warnings.append(text)
    return low, high


def altitude_density(value: Any, field: str, warnings: list[str]) -> tuple[float, float]:
    """A range of ISA altitudes MSL [e.g. "0 ft,15000 ft"] -> the density range [kg/m^3]."""
    from chute.core.atmosphere import isa_density

    lo, hi = parse_bounds(value, field, "length", "altitude", warnings)
    return isa_density(hi), isa_density(lo)


def parse_grid(text: Any, field: str = "grid") -> dict[str, int]:
    """Grid counts ``"weight=5,v0=4"`` (or a dict) -> ``{"weight": 5, "v0": 4}``."""
    if isinstance(text, dict):
        return {str(k): int(v) for k, v in text.items()}
    grid: dict[str, int] = {}
    for item in str(text).split(","):
        name, _, count = item.partition("=")
        name = name.strip()
        if name in grid:
            raise InputError(field, f"{name!r} is given twice")
        try:
            grid[name] = int(count)
        except ValueError:
            raise InputError(field, f"expected NAME=COUNT items, got {item!r}") from None
    return grid


def build_spec(
    *,
    n: int | None = None,
    grid: Any = None,
    seed: int | None = None,
    ranges: dict[str, Any] | None = None,
    altitude: Any = None,
    log: Any = None,
    linear: Any = None,
    config: str | None = None,
    chunk_size: int | None = None,
):
    """The :class:`~chute.studies.sweep.SweepSpec`, the chunk size and the warnings of a sweep
    from its inputs (those of :func:`chute.api.sweep`) and an optional TOML config (the inputs
    win over the config).

    Returns
    -------
    (SweepSpec, int, list of str)
    """
    from chute.studies import sweep as sw

    cfg = load_config(config) if config else {}
    cfg_ranges = dict(cfg.get("ranges", {}))
    given = {k: v for k, v in (ranges or {}).items() if v is not None}
    warnings: list[str] = []
    logs = {name for name, r in sw.DEFAULT_RANGES.items() if r.log}
    for src, field in ((cfg.get("log"), "config.log"), (log, "log")):
        if src is not None:
            logs |= set(parse_names(src, field))
    for src, field in ((cfg.get("linear"), "config.linear"), (linear, "linear")):
        if src is not None:
            logs -= set(parse_names(src, field))
    out = {}
    for name, (dim, _col) in VARIABLES.items():
        if name in given:
            low, high = parse_bounds(given[name], name, dim, name, warnings)
        elif name == "density" and altitude is not None:
            low, high = altitude_density(altitude, "altitude", warnings)
        elif name in cfg_ranges:
            field = f"config.ranges.{name}"
            low, high = parse_bounds(cfg_ranges[name], field, dim, name, warnings)
        elif name == "density" and "altitude" in cfg_ranges:
            field = "config.ranges.altitude"
            low, high = altitude_density(cfg_ranges["altitude"], field, warnings)
        else:
            low, high = sw.DEFAULT_RANGES[name].low, sw.DEFAULT_RANGES[name].high
        out[name] = sw.Range(low, high, log=name in logs)
    if "density" in given and altitude is not None:
        raise InputError("altitude", "give either density or altitude, not both")
    if n is not None and grid is not None:
        raise InputError("grid", "give either n (random designs) or grid, not both")
    seed = seed if seed is not None else int(cfg.get("seed", 0))
    grid_counts = None
    if grid is not None:
        grid_counts = parse_grid(grid)
    elif n is None and "grid" in cfg:
        grid_counts = {str(k): int(v) for k, v in dict(cfg["grid"]).items()}
    n = n if n is not None else cfg.get("n")
    if grid_counts is None and n is None:
        raise InputError("n", "give n (random designs) or grid (or either in config)")
    spec = sw.make_spec(
        out, n=None if grid_counts is not None else int(n), seed=seed, grid=grid_counts
    )
    chunk = chunk_size
    if chunk is None:
        chunk = int(cfg.get("chunk_size", sw.DEFAULT_CHUNK))
    if not 1 <= chunk <= sw.MAX_CHUNK:
        raise InputError("chunk_size", f"must be in 1..{sw.MAX_CHUNK}, got {chunk}")
    s0, sf = out["sigma0"], out["sigma_f"]
    if sf.high <= s0.low:
        raise InputError(
            "sigma_f",
            f"every design is invalid: the Sigma_f range ({sf.low:g}-{sf.high:g} m^2) is not "
            f"above the Sigma0 range ({s0.low:g}-{s0.high:g} m^2)",
        )
    if sf.low <= s0.high:
        warnings.append(
            "the Sigma_f and Sigma0 ranges overlap: designs with Sigma_f <= Sigma0 are invalid "
            "(status 2)"
        )
    if out["k"].high == 0.0:
        raise InputError("k", "every design is invalid: K = 0 never opens the canopy")
    return spec, chunk, warnings
