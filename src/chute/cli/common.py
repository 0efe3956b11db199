"""Options and helpers shared by the ``chute`` subcommands."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from chute.errors import InputError

#: option dest -> keyword of chute.simulation.resolve_inputs
SCENARIO_OPTIONS: dict[str, str] = {
    "canopy": "canopy",
    "weight": "weight",
    "mass": "mass",
    "density": "density",
    "altitude": "altitude",
    "temperature_offset": "temperature_offset",
    "v0": "v0",
    "v_ff": "v_ff",
    "t_ep": "t_ep",
    "k": "k",
    "sigma0": "sigma0",
    "sigma_f": "sigma_f",
    "dsigma0": "dsigma0",
    "area": "area",
    "cd_final": "cd_final",
    "slider_area": "slider_area",
    "sigma0_factor": "sigma0_factor",
    "gravity": "gravity",
}


def option_name(field: str) -> str:
    """The CLI spelling of an API field name: ``v_ff`` -> ``--v-ff``."""
    return "--" + field.replace("_", "-") if not field.startswith("-") else field


def add_scenario_options(parser: argparse.ArgumentParser, include_v0: bool = True) -> None:
    """Add the scenario options (all strings with units; parsed by :func:`resolve_args`)."""
    g = parser.add_argument_group(
        "scenario (quantities with units, e.g. '205 lbf', '38 m/s', '20 ft^2'; defaults: the "
        "paper's Sabre 150 reference deployment)"
    )
    g.add_argument("--canopy", metavar="NAME", help="catalog canopy (see 'chute canopies')")
    g.add_argument(
        "--weight", metavar="Q", help="total suspended weight, e.g. '205 lbf' or '93 kg'"
    )
    g.add_argument("--mass", metavar="Q", help="total mass (default weight / 9.80665 m/s^2)")
    g.add_argument(
        "--gravity", metavar="Q", help="local gravity W/m (default standard 9.80665 m/s^2)"
    )
    air = g.add_mutually_exclusive_group()
    air.add_argument("--density", metavar="Q", help="air density, e.g. '0.00211 slug/ft^3'")
    air.add_argument("--altitude", metavar="Q", help="altitude MSL for the ISA, e.g. '4000 ft'")
    g.add_argument(
        "--temperature-offset", metavar="Q", help="ISA temperature deviation, e.g. '10 K'"
    )
    if include_v0:
        g.add_argument("--v0", metavar="Q", help="speed at the start of slider descent")
    g.add_argument("--v-ff", metavar="Q", help="free-fall speed at deployment (Eq. 8)")
    g.add_argument("--t-ep", metavar="Q", help="early-pressurization time (Eq. 8)")
    g.add_argument("--k", metavar="K", help="spreading-rate constant K (dimensionless)")
    g.add_argument("--sigma0", metavar="Q", help="drag area before slider descent")
    g.add_argument("--sigma-f", metavar="Q", help="drag area at the end of slider descent")
    g.add_argument("--dsigma0", metavar="Q", help="initial drag-area rate (default '0 m^2/s')")
    g.add_argument("--area", metavar="Q", help="canopy area S_f: Sigma_f = C_D(t_f) x area")
    g.add_argument("--cd-final", metavar="CD", help="C_D(t_f) with --area (default 2.5)")
    g.add_argument("--slider-area", metavar="Q", help="slider area: Sigma0 = factor x slider area")
    g.add_argument("--sigma0-factor", metavar="F", help="Sigma0 / slider area (default 6.5)")


def scenario_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    """The scenario options that were given, as keywords of :func:`chute.simulation.resolve_inputs`."""
    return {
        kw: getattr(args, dest)
        for dest, kw in SCENARIO_OPTIONS.items()
        if getattr(args, dest, None) is not None
    }


def cli_field(exc: InputError) -> InputError:
    """Re-spell an API InputError's field as the CLI option (``v_ff`` -> ``--v-ff``)."""
    if exc.field in SCENARIO_OPTIONS:
        return InputError(option_name(exc.field), exc.message)
    return exc


def resolve_args(args: argparse.Namespace, **overrides: Any):
    """Resolve the scenario options into :class:`chute.simulation.ResolvedInputs`."""
    from chute.scenario import resolve_inputs

    kwargs = scenario_kwargs(args)
    kwargs.update({k: v for k, v in overrides.items() if v is not None})
    try:
        inputs = resolve_inputs(**kwargs)
    except InputError as exc:
        raise cli_field(exc) from None
    return cli_warnings(inputs, getattr(args, "command", None))


def cli_warnings(inputs, command: str | None = None):
    """Re-spell the envelope warnings of resolved inputs with the CLI options (``v_ff`` ->
    ``--v-ff``) and print them on stderr; returns the inputs with the re-spelled warnings."""
    import dataclasses

    out = []
    for text in inputs.warnings:
        name, _, rest = text.partition(" ")
        out.append(f"{option_name(name)} {rest}" if name in SCENARIO_OPTIONS else text)
        prog = f"chute {command}" if command else "chute"
        print(f"{prog}: warning: {out[-1]}", file=sys.stderr)
    return dataclasses.replace(inputs, warnings=tuple(out))


#: kind of output -> accepted extensions (None: any)
OUTPUT_KINDS: dict[str, tuple[str, ...] | None] = {
    "csv": (".csv",),
    "sweep": (".csv", ".parquet", ".pq"),
}


def check_outputs(args: argparse.Namespace, **dests: str) -> None:
    """Check the output paths given (``dest=kind``; kinds: csv, sweep, plot) before any work:
    an empty name, a directory, an unwritable folder or an unknown extension is refused."""
    from chute.io.atomic import PLOT_EXTENSIONS, check_output

    for dest, kind in dests.items():
        value = getattr(args, dest, None)
        if value is None:
            continue
        field = "OUT.csv" if dest == "out" else option_name(dest)
        check_output(value, field, PLOT_EXTENSIONS if kind == "plot" else OUTPUT_KINDS[kind])


def print_json(obj: Any) -> None:
    """Print one JSON document to stdout (non-finite floats become null; chute.io.jsonout)."""
    from chute.io.jsonout import dumps

    sys.stdout.write(dumps(obj))
