"""Options and helpers shared by the ``chute`` subcommands."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from chute.api import SCENARIO_KEYWORDS
from chute.errors import InputError

#: the scenario's keywords (of chute.api.simulate and most commands), one option each
SCENARIO_OPTIONS: tuple[str, ...] = SCENARIO_KEYWORDS


#: API field -> its CLI spelling, where that is not ``--`` + the field with dashes (positional
#: arguments, renamed options). ``(command, field)`` keys apply to one command only. This is the
#: one place where the library's field names (``v_ff``) become the command line's (``--v-ff``).
OPTION_NAMES: dict[str | tuple[str, str], str] = {
    ("fit", "reference"): "REF.csv",
    ("synth", "out"): "OUT.csv",
    ("synth", "output"): "OUT.csv",
    ("fit", "k_start"): "--k",
    ("size-scaling", "scale"): "--sigma",
    ("flysight", "track"): "TRACK",
}


#: ``--quiet`` of the running command (set by chute.cli.main): warnings and notes not printed
QUIET = False


#: API fields that hold a table (a TOML file): ``config.ranges.v0`` -> ``--config ranges.v0``
TABLE_FIELDS: tuple[str, ...] = ("config",)


def option_name(field: str, command: str | None = None) -> str:
    """The CLI spelling of an API field name: ``v_ff`` -> ``--v-ff`` (see :data:`OPTION_NAMES`).

    A key inside a table input (:data:`TABLE_FIELDS`) keeps its dotted path after the option:
    ``config.ranges.v0`` -> ``--config ranges.v0``. A field that is already an option
    (``--x``), a positional's metavar (``FILE``) or a path is returned unchanged.
    """
    head, dot, key = field.partition(".") if field else ("", "", "")
    if dot and head in TABLE_FIELDS and key:
        return f"{option_name(head, command)} {key}"
    if (command, field) in OPTION_NAMES:
        return OPTION_NAMES[(command, field)]
    if field in OPTION_NAMES:
        return OPTION_NAMES[field]
    if (
        not field
        or field.startswith("-")
        or not field.replace("_", "").isalnum()
        or field.isupper()
    ):
        return field
    return "--" + field.replace("_", "-")


def respelled(exc: InputError, names, command: str | None = None) -> InputError:
    """``exc`` with the API fields among ``names`` that its message names re-spelled as
    options (``give both a_max_g and t_max`` -> ``give both --a-max-g and --t-max``)."""
    import re

    message = exc.message
    for name in names:
        message = re.sub(
            rf"(?<![\w-]){re.escape(name)}(?![\w-])", option_name(name, command), message
        )
    return InputError(exc.field, message)


def api_kwargs(args: argparse.Namespace, func, skip: tuple[str, ...] = ()) -> dict[str, Any]:
    """The options given (not None) whose dest is a keyword of the ``chute.api`` function
    ``func``: the CLI's whole translation of a command line into a library call."""
    import inspect

    names = inspect.signature(func).parameters
    return {
        k: v
        for k, v in vars(args).items()
        if k in names and k not in skip and v is not None and k != "func"
    }


def api_default(func, name: str) -> Any:
    """The library's default of keyword ``name`` of ``chute.api`` function ``func`` (for help
    texts: defaults live once, in the library)."""
    from chute.api import defaults

    return defaults(func)[name]


def print_warnings(warnings, command: str | None = None, fields=()) -> None:
    """Print a result's warnings on stderr, each field re-spelled as its option (the scenario's
    and those in ``fields``, e.g. the keywords of the command's ``chute.api`` function)."""
    if QUIET:
        return
    prog = f"chute {command}" if command else "chute"
    for text in warnings:
        print(f"{prog}: warning: {cli_text(text, command, fields)}", file=sys.stderr)


#: API keywords a warning or note may name in its text, re-spelled as options on the CLI
def _known_fields() -> set[str]:
    return set(SCENARIO_OPTIONS) | {d for d, _, _ in _OPTIONS} | {"rigid_lines"}


def cli_text(text: str, command: str | None = None, fields=()) -> str:
    """A library warning or note with the API keywords it names spelled as options:
    ``glide_duration`` -> ``--glide-duration``. A leading field name (``weight 5000 N is ...``)
    and every keyword with an underscore are re-spelled; a plain word inside the text (``area``,
    ``weight``) is not, since it may be the English word."""
    import re

    known = _known_fields() | set(fields)
    name, sep, rest = text.partition(" ")
    head = ""
    if name.replace("_", "").isalnum() and name in known:
        head, text = option_name(name, command) + sep, rest

    def sub(m: re.Match) -> str:
        word = m.group(0)
        return option_name(word, command) if word in known else word

    return head + re.sub(r"(?<![\w.-])[a-z][a-z0-9]*(?:_[a-z0-9]+)+(?![\w(^-])", sub, text)


def print_notes(lines, command: str | None = None, fields=()) -> None:
    """Print ``note: ...`` lines on stdout (the options re-spelled; nothing with --quiet)."""
    if QUIET:
        return
    for text in lines:
        print(f"note: {cli_text(text, command, fields)}")


#: scenario option -> (metavar, help): the one description of each, shared by every command
SCENARIO_HELP: dict[str, tuple[str, str]] = {
    "canopy": (
        "NAME",
        "catalog canopy (see 'chute canopies'), or 'custom' with --area or the drag areas",
    ),
    "weight": ("Q", "total suspended weight, e.g. '205 lbf' or '93 kg'"),
    "mass": ("Q", "total mass (default weight / 9.80665 m/s^2)"),
    "density": ("Q", "air density, e.g. '0.00211 slug/ft^3'"),
    "altitude": ("Q", "altitude MSL for the ISA, e.g. '4000 ft'"),
    "temperature_offset": ("Q", "ISA temperature deviation, e.g. '10 K'"),
    "v0": ("Q", "speed at the start of slider descent"),
    "v_ff": ("Q", "free-fall speed at deployment (Eq. 8)"),
    "t_ep": ("Q", "early-pressurization time (Eq. 8)"),
    "k": ("K", "spreading-rate constant K (dimensionless)"),
    "sigma0": ("Q", "drag area before slider descent"),
    "sigma_f": ("Q", "drag area at the end of slider descent"),
    "dsigma0": ("Q", "initial drag-area rate (default '0 m^2/s')"),
    "area": (
        "Q",
        "the canopy's planform area S, e.g. '170 ft^2': resizes the canopy (default the "
        "Sabre 150) by sigma = sqrt(S/S_ref): Sigma0 x sigma^2, K x sigma^3, t_ep x sigma where "
        "not given, Sigma_f = C_D(t_f) x S",
    ),
    "cd_final": ("CD", "C_D(t_f) with --area (default 2.5)"),
    "slider_area": ("Q", "slider area: Sigma0 = factor x slider area"),
    "sigma0_factor": ("F", "Sigma0 / slider area (default 6.5)"),
    "gravity": ("Q", "local gravity W/m (default standard 9.80665 m/s^2)"),
}

SCENARIO_TITLE = (
    "scenario (quantities with units, e.g. '205 lbf', '38 m/s', '20 ft^2'; defaults: the "
    "paper's Sabre 150 reference deployment)"
)


def add_scenario_options(
    parser: argparse.ArgumentParser,
    include_v0: bool = True,
    *,
    only: tuple[str, ...] | None = None,
    without: tuple[str, ...] = (),
    title: str = SCENARIO_TITLE,
    help_for: dict[str, str] | None = None,
):
    """Add the scenario options (strings with units, parsed by :func:`chute.scenario.resolve_inputs`):
    all of :data:`SCENARIO_HELP` (less ``--v0`` without ``include_v0``), or those in ``only``,
    less those in ``without`` (the command's api function does not take them: argparse then
    refuses them instead of their being dropped), with the help texts of ``help_for`` where a
    command says more. Returns the option group."""
    names = only or tuple(n for n in SCENARIO_OPTIONS if include_v0 or n != "v0")
    names = tuple(n for n in names if n not in without)
    g = parser.add_argument_group(title)
    air = g.add_mutually_exclusive_group()  # --density or --altitude
    for name in names:
        metavar, text = SCENARIO_HELP[name]
        target = air if name in ("density", "altitude") else g
        target.add_argument(
            option_name(name), metavar=metavar, help=(help_for or {}).get(name, text)
        )
    return g


def add_flag(parser, option: str, help: str) -> None:  # noqa: A002 - argparse's keyword
    """A ``store_true`` option that is None when not given, so that the library's default holds
    (:func:`api_kwargs` passes only the options given)."""
    parser.add_argument(option, action="store_true", default=None, help=help)


def add_progress_option(
    parser,
    help: str = "progress bar on stderr (default: only on a terminal)",  # noqa: A002
) -> None:
    """``--progress/--no-progress``, None when not given (the library decides: a terminal)."""
    parser.add_argument(
        "--progress", action=argparse.BooleanOptionalAction, default=None, help=help
    )


def add_scheduler_options(
    parser, func, scheduler: str = "Dask scheduler, e.g. tcp://h:8786", timeout: str | None = None
) -> None:
    """``--scheduler ADDRESS`` and ``--scheduler-timeout Q`` (its default read from the
    ``chute.api`` function ``func``), then ``--progress``."""
    if timeout is None:
        timeout = f"time to connect (default {api_default(func, 'scheduler_timeout')!r})"
    parser.add_argument("--scheduler", metavar="ADDRESS", help=scheduler)
    parser.add_argument("--scheduler-timeout", metavar="Q", help=timeout)
    add_progress_option(parser)


#: kind of output -> accepted extensions (None: any)
OUTPUT_KINDS: dict[str, tuple[str, ...] | None] = {
    "csv": (".csv",),
    "sweep": (".csv", ".parquet", ".pq"),
}


def check_outputs(args: argparse.Namespace, **dests: str) -> None:
    """Check the output paths given (``dest=kind``; kinds: csv, sweep, plot) before any work:
    an empty name, a directory, an unwritable folder or an unknown extension is refused."""
    from chute.core.results import FIGURE_SUFFIXES
    from chute.io.atomic import check_output

    for dest, kind in dests.items():
        value = getattr(args, dest, None)
        if value is None:
            continue
        field = "OUT.csv" if dest == "out" else option_name(dest)
        check_output(value, field, FIGURE_SUFFIXES if kind == "plot" else OUTPUT_KINDS[kind])


def print_json(obj: Any) -> None:
    """Print one JSON document to stdout (non-finite floats become null; chute.io.jsonout).

    ``obj`` is a result (anything with ``to_dict()``: its document is
    :func:`chute.core.results.json_document`, the one rule of every command) or a plain dict or
    list."""
    from chute.core.results import json_document
    from chute.io.jsonout import dumps

    sys.stdout.write(dumps(json_document(obj) if hasattr(obj, "to_dict") else obj))


def save_plot(result: Any, path: str) -> None:
    """Write ``--plot``: the result's figure through its ``save`` (png, pdf or svg, from the
    suffix; :class:`chute.core.results.Result`)."""
    result.save(path, field=option_name("plot"))


#: option dest -> keyword of chute.api.simulate with model 'sequence'
_OPTIONS = (
    ("canopy_mass", "Q", "canopy mass with lines and slider (default '3 kg')"),
    ("line_frequency", "Q", "line/riser axial natural frequency (default '6 Hz')"),
    ("line_ea", "Q", "axial stiffness EA of all lines in parallel (instead of --line-frequency)"),
    ("line_damping", "X", "damping ratio of the line mode (default 0.15)"),
    ("path_angle", "Q", "path angle below the horizontal at line stretch (default '90 deg')"),
    ("glide_ratio", "X", "glide ratio of the flying canopy (default 2.5; 0 = no lift)"),
    ("snatch_speed", "Q", "canopy speed below the jumper's at line stretch (default '10 m/s')"),
    ("line_length", "Q", "payload-to-canopy rest length (default '3 m')"),
    ("apparent_mass_coeff", "X", "c_a in m_a = c_a rho Sigma^1.5 (default 0.02)"),
    ("payload_drag_area", "Q", "jumper's drag area (default '0.5 m^2')"),
    ("glide_sink", "Q", "steady vertical speed in glide (default '5 m/s')"),
    ("glide_tau", "Q", "time constant of the surge to flying coefficients (default '1 s')"),
    ("glide_duration", "Q", "time simulated after full inflation (default '4 s')"),
    ("fill_time", "Q", "drag area grows linearly to Sigma0 over this time (default '0 s')"),
)


def add_sequence_options(parser: argparse.ArgumentParser, skip: tuple[str, ...] = ()) -> None:
    """Add the ``--model`` choice and the sequence-only options (but those in ``skip``)."""
    parser.add_argument(
        "--model",
        choices=("ipm", "sequence"),
        default="ipm",
        help="ipm (default): early pressurization + IPM slider descent; sequence: line stretch, "
        "snatch, early pressurization, slider descent and glide, two bodies on elastic lines",
    )
    g = parser.add_argument_group("--model sequence (see docs/sequence.md)")
    for dest, metavar, text in _OPTIONS:
        if dest in skip:
            continue
        g.add_argument(option_name(dest), dest=dest, metavar=metavar, help=text)
    g.add_argument(
        "--rigid-lines", action="store_true", default=None, help="rigid lines (one body)"
    )


class StoreOnce(argparse._StoreAction):
    """argparse's ``store`` that refuses a second occurrence of the option (``--weight A
    --weight B`` is exit 2 naming ``--weight``, not the last one silently winning). Every
    single-valued option of ``chute`` uses it (:class:`chute.cli.main.OneLineParser` registers
    it as the default action); options meant to repeat use ``append``."""

    def __call__(self, parser, namespace, values, option_string=None):
        seen = namespace.__dict__.setdefault("_chute_once", set())
        if option_string is not None and self.dest in seen:
            parser.error(f"{option_string}: given more than once; give it once")
        seen.add(self.dest)
        super().__call__(parser, namespace, values, option_string)
