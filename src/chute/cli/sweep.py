"""``chute sweep``: solve N designs (random, seeded, or on a grid) into a CSV or Parquet file.

Ranges are min,max pairs of quantities with units (``--weight "110 lbf,315 lbf"``,
``--v0 "20 m/s,60 m/s"``, ``--k "0.01,0.5"``), or one value for a fixed variable, from options
or a TOML file (``--config``; options win). Defaults: typical manned sport canopies, see
:mod:`chute.studies.sweep`. The output is streamed in chunks (bounded memory) to a temporary
file renamed onto ``--output`` when complete. ``--scheduler ADDRESS`` runs the chunks as tasks
on a Dask cluster; the file is byte-identical to a local run with the same chunk size.
A JSON summary goes to stdout.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

#: variable -> (option, dimension for chute.units)
RANGE_OPTIONS = {
    "weight": ("--weight", "force"),
    "density": ("--density", "density"),
    "v0": ("--v0", "speed"),
    "sigma0": ("--sigma0", "area"),
    "sigma_f": ("--sigma-f", "area"),
    "k": ("--k", "dimensionless"),
}
#: variable -> (example for the help, SI unit of the default shown)
_HELP = {
    "weight": ("'110 lbf,315 lbf'", "N"),
    "density": ("'0.0014 slug/ft^3,0.0024 slug/ft^3'", "kg/m^3"),
    "v0": ("'20 m/s,60 m/s'", "m/s"),
    "sigma0": ("'5 ft^2,40 ft^2'", "m^2"),
    "sigma_f": ("'20 m^2,80 m^2'", "m^2"),
    "k": ("'0.01,0.5'", ""),
}


def register(subparsers) -> None:
    """Add the ``sweep`` subcommand."""
    p = subparsers.add_parser(
        "sweep",
        help="solve many designs (random or grid) into a CSV/Parquet file",
        description=(
            "Solve N designs (random, seeded, or on a grid) into a CSV or Parquet file, in "
            "chunks, locally or on a Dask cluster. Ranges are 'MIN,MAX' quantities with units "
            "(or one value to fix a variable); defaults are typical of manned sport canopies."
        ),
    )
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--n", type=int, metavar="N", help="number of random designs")
    mode.add_argument(
        "--grid", metavar="SPEC", help="grid counts per variable, e.g. 'weight=5,v0=4,k=10'"
    )
    p.add_argument("--seed", type=int, help="seed of the random designs (default 0)")
    from chute.studies.sweep import DEFAULT_RANGES

    for name, (opt, _dim) in RANGE_OPTIONS.items():
        r = DEFAULT_RANGES[name]
        example, unit = _HELP[name]
        text = f"{name} range, e.g. {example} (default {r.low:g}-{r.high:g}{' ' + unit if unit else ''}"
        text += ", log-uniform)" if r.log else ")"
        p.add_argument(opt, metavar="MIN,MAX", dest=f"range_{name}", help=text)
    p.add_argument(
        "--altitude",
        metavar="MIN,MAX",
        help="density range from ISA altitudes MSL instead of --density, e.g. '0 ft,15000 ft'",
    )
    p.add_argument("--log", metavar="NAMES", help="variables sampled in log, e.g. 'k,sigma0'")
    p.add_argument("--linear", metavar="NAMES", help="variables sampled linearly")
    p.add_argument("--config", metavar="FILE.toml", help="ranges/n/seed/grid from a TOML file")
    p.add_argument("--chunk-size", type=int, metavar="N", help="designs per chunk (2^20)")
    p.add_argument("--output", required=True, metavar="FILE", help="output .csv or .parquet")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler, e.g. tcp://h:8786")
    p.add_argument(
        "--scheduler-timeout", metavar="Q", default="30 s", help="time to connect ('30 s')"
    )
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bar on stderr (default: only on a terminal)",
    )
    p.set_defaults(func=run_sweep)


def _names(text, field: str) -> list[str]:
    from chute.errors import InputError

    items = text if isinstance(text, list) else [s.strip() for s in str(text).split(",")]
    names = [str(s) for s in items if str(s)]
    for name in names:
        if name not in RANGE_OPTIONS:
            raise InputError(field, f"unknown variable {name!r}; expected {list(RANGE_OPTIONS)}")
    return names


def parse_bounds(value, field: str, dimension: str) -> tuple[float, float]:
    """``"min,max"`` (or a list of two, or one value) -> (low, high) in SI."""
    from chute.errors import InputError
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
    return low, high


def _altitude_density(value, field: str) -> tuple[float, float]:
    from chute.core.atmosphere import isa_density

    lo, hi = parse_bounds(value, field, "length")
    return isa_density(hi), isa_density(lo)


def build_spec(args: argparse.Namespace):
    """The :class:`~chute.studies.sweep.SweepSpec` and chunk size from options and config."""
    from chute.errors import InputError
    from chute.studies import sweep as sw

    cfg = sw.load_config(args.config) if args.config else {}
    cfg_ranges = dict(cfg.get("ranges", {}))
    unknown = set(cfg_ranges) - set(RANGE_OPTIONS) - {"altitude"}
    if unknown:
        raise InputError("--config", f"unknown ranges {sorted(unknown)}")
    log = {name for name, r in sw.DEFAULT_RANGES.items() if r.log}
    for src, field in ((cfg.get("log"), "--config log"), (args.log, "--log")):
        if src is not None:
            log |= set(_names(src, field))
    for src, field in ((cfg.get("linear"), "--config linear"), (args.linear, "--linear")):
        if src is not None:
            log -= set(_names(src, field))
    ranges = {}
    for name, (opt, dim) in RANGE_OPTIONS.items():
        value = getattr(args, f"range_{name}")
        if value is not None:
            low, high = parse_bounds(value, opt, dim)
        elif name == "density" and args.altitude is not None:
            low, high = _altitude_density(args.altitude, "--altitude")
        elif name in cfg_ranges:
            low, high = parse_bounds(cfg_ranges[name], f"--config ranges.{name}", dim)
        elif name == "density" and "altitude" in cfg_ranges:
            low, high = _altitude_density(cfg_ranges["altitude"], "--config ranges.altitude")
        else:
            low, high = sw.DEFAULT_RANGES[name].low, sw.DEFAULT_RANGES[name].high
        ranges[name] = sw.Range(low, high, log=name in log)
    if args.range_density is not None and args.altitude is not None:
        raise InputError("--altitude", "give either --density or --altitude, not both")
    seed = args.seed if args.seed is not None else int(cfg.get("seed", 0))
    grid = None
    if args.grid is not None:
        grid = {}
        for item in args.grid.split(","):
            name, _, count = item.partition("=")
            try:
                grid[name.strip()] = int(count)
            except ValueError:
                raise InputError("--grid", f"expected NAME=COUNT items, got {item!r}") from None
    elif args.n is None and "grid" in cfg:
        grid = {str(k): int(v) for k, v in dict(cfg["grid"]).items()}
    n = args.n if args.n is not None else cfg.get("n")
    if grid is None and n is None:
        raise InputError("--n", "give --n N (random designs) or --grid (or either in --config)")
    spec = sw.make_spec(ranges, n=None if grid is not None else int(n), seed=seed, grid=grid)
    chunk = args.chunk_size
    if chunk is None:
        chunk = int(cfg.get("chunk_size", sw.DEFAULT_CHUNK))
    if chunk < 1:
        raise InputError("--chunk-size", f"must be >= 1, got {chunk}")
    return spec, chunk


def run_sweep(args: argparse.Namespace) -> int:
    """Run ``chute sweep``; prints a JSON summary, returns the exit status."""
    from chute.io.sweep_output import output_format, sweep_writer
    from chute.studies import sweep as sw
    from chute.units import parse_quantity

    fmt = output_format(args.output)
    spec, chunk = build_spec(args)
    timeout = parse_quantity(args.scheduler_timeout, "--scheduler-timeout", "time")
    show = sys.stderr.isatty() if args.progress is None else args.progress
    bar = None
    if show:
        from tqdm import tqdm

        bar = tqdm(total=spec.n, unit="design", unit_scale=True, file=sys.stderr)
    t0 = time.perf_counter()
    try:
        with sweep_writer(args.output, sw.COLUMNS) as writer:
            counts = sw.run_sweep(
                spec,
                writer,
                chunk_size=chunk,
                scheduler=args.scheduler,
                progress=bar.update if bar is not None else None,
                timeout=timeout,
            )
    finally:
        if bar is not None:
            bar.close()
    seconds = time.perf_counter() - t0
    summary = {
        "output": str(args.output),
        "format": fmt,
        "mode": "grid" if spec.grid is not None else "random",
        "seed": spec.seed,
        "grid": dict(zip(sw.VARIABLES, spec.grid, strict=True)) if spec.grid else None,
        "chunk_size": chunk,
        "scheduler": args.scheduler,
        "ranges": {name: [r.low, r.high, "log" if r.log else "linear"] for name, r in spec.ranges},
        **counts,
        "seconds": seconds,
        "designs_per_s": counts["designs"] / seconds if seconds > 0 else None,
    }
    print(json.dumps(summary))
    return 0
