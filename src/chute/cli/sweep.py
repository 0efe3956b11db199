"""Solve many designs (random or grid) into a CSV/Parquet file.

Solve N designs (random, seeded, or on a grid) into a CSV or Parquet file, in chunks, locally or
on a Dask cluster. Ranges are 'MIN,MAX' quantities with units (or one value to fix a variable);
defaults are typical of manned sport canopies.

``chute sweep``: solve N designs (random, seeded, or on a grid) into a CSV or Parquet file.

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

#: variable -> example range for the help (the default is shown in the SI unit of the
#: variable's dimension, :data:`chute.studies.sweep.VARIABLES`)
_EXAMPLES = {
    "weight": "'110 lbf,315 lbf'",
    "density": "'0.0014 slug/ft^3,0.0024 slug/ft^3'",
    "v0": "'20 m/s,60 m/s'",
    "sigma0": "'5 ft^2,40 ft^2'",
    "sigma_f": "'20 m^2,80 m^2'",
    "k": "'0.01,0.5'",
}


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute sweep``."""
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--n", type=int, metavar="N", help="number of random designs")
    mode.add_argument(
        "--grid", metavar="SPEC", help="grid counts per variable, e.g. 'weight=5,v0=4,k=10'"
    )
    p.add_argument("--seed", type=int, help="seed of the random designs (default 0)")
    from chute import api
    from chute.cli.common import add_scheduler_options, api_default, option_name
    from chute.studies.sweep import DEFAULT_RANGES, VARIABLES
    from chute.units import DIMENSIONS

    for name, r in DEFAULT_RANGES.items():
        example, dim = _EXAMPLES[name], VARIABLES[name][0]
        unit = "" if dim == "dimensionless" else DIMENSIONS[dim][0]
        text = f"{name} range, e.g. {example} (default {r.low:g}-{r.high:g}{' ' + unit if unit else ''}"
        text += ", log-uniform)" if r.log else ")"
        p.add_argument(option_name(name), metavar="MIN,MAX", dest=name, help=text)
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
    p.add_argument(
        "--resume",
        action="store_true",
        help="keep complete chunks of an interrupted run beside FILE and continue after the "
        "last one (same sweep options); the finished file equals an uninterrupted run's",
    )
    timeout = api_default(api.sweep, "scheduler_timeout")
    add_scheduler_options(p, api.sweep, timeout=f"time to connect ('{timeout}')")


def _print(kind: str, text: str) -> None:
    """Print a warning or note of the sweep on stderr, fields spelled as options."""
    import inspect

    from chute import api
    from chute.cli import common
    from chute.cli.common import option_name

    if kind != "removed" and common.QUIET:
        return
    if kind == "removed":
        text = f"removed {text} of an interrupted --resume run"
    else:
        name, _, rest = text.partition(" ")
        if name in inspect.signature(api.sweep).parameters or name.startswith("config."):
            text = f"{option_name(name, 'sweep')} {rest}"
        text = f"warning: {text}"
    print(f"chute sweep: {text}", file=sys.stderr)


class _Report:
    """The sweep's ``progress(kind, text)`` events on stderr: warnings and notes printed
    (:func:`_print`), the designs counted on a bar when ``show`` (``--progress``; by default
    only on a terminal)."""

    def __init__(self, show: bool) -> None:
        self.show = show
        self.bar = None

    def __call__(self, kind: str, text: str) -> None:
        if kind == "total":
            if self.show:
                from tqdm import tqdm

                self.bar = tqdm(total=int(text), unit="design", unit_scale=True, file=sys.stderr)
        elif kind == "designs":
            if self.bar is not None:
                self.bar.update(int(text))
        else:
            self.close()  # a note after the designs: below the finished bar
            _print(kind, text)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def run(args: argparse.Namespace) -> int:
    """Run ``chute sweep``: argparse -> :func:`chute.api.sweep` -> a JSON summary on stdout."""
    from chute import api
    from chute.cli.common import api_kwargs, respelled
    from chute.errors import InputError

    kwargs = api_kwargs(args, api.sweep, skip=("progress",))
    show = sys.stderr.isatty() if args.progress is None else args.progress
    report = _Report(show)
    try:
        result = api.sweep(**kwargs, progress=report)
    except InputError as exc:
        if exc.message.startswith("give "):  # names other inputs: spell them as options
            raise respelled(exc, ("n", "grid", "config", "density", "altitude"), "sweep") from None
        raise
    finally:
        report.close()
    print(json.dumps(result.to_dict()))
    return 0
