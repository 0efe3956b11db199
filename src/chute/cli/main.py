"""Entry point of the ``chute`` command.

Subcommands live in their own modules under :mod:`chute.cli`, one a command; each exposes
``HELP`` (the line of ``chute --help``), ``DESCRIPTION`` (of ``chute COMMAND --help``),
``add_options(parser)`` and ``run(args)`` (called with the parsed args, returning an exit
status); :func:`build_parser` makes each subparser from them. Only the invoked subcommand's module is imported, so that a call
pays for nothing it does not use.

Exit status: 0 success; 2 bad input (one line on stderr naming the field, no traceback);
1 the model could not reach its end state or another runtime failure (one line).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import NoReturn

from chute import __version__

#: subcommand -> module that registers it
COMMANDS: dict[str, str] = {
    "simulate": "chute.cli.simulate",
    "v0": "chute.cli.v0",
    "canopies": "chute.cli.canopies",
    "sweep": "chute.cli.sweep",
    "scaling": "chute.cli.scaling",
    "universal": "chute.cli.universal",
    "size-scaling": "chute.cli.size_scaling",
    "k-scaling": "chute.cli.k_scaling",
    "synth": "chute.cli.synth",
    "fit": "chute.cli.fit",
    "flysight": "chute.cli.flysight",
    "compare": "chute.cli.compare",
    "dispersion": "chute.cli.dispersion",
    "design": "chute.cli.design",
    "serve": "chute.cli.serve",
}


class OneLineParser(argparse.ArgumentParser):
    """ArgumentParser whose errors are a single line and exit status 2, and whose
    single-valued options refuse a second occurrence (:class:`chute.cli.common.StoreOnce`)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        from chute.cli.common import StoreOnce

        self.register("action", None, StoreOnce)
        self.register("action", "store", StoreOnce)

    def error(self, message: str) -> None:  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def command_texts(doc: str) -> tuple[str, str]:
    """A command module's docstring as ``(help line, description)``: its first paragraph, the
    line of ``chute --help`` (first letter lower case, no full stop), and its second, the text of
    ``chute COMMAND --help``; the paragraphs after are notes for developers."""
    paragraphs = [" ".join(p.split()) for p in doc.strip().split("\n\n")]
    first = paragraphs[0].removesuffix(".")
    return first[:1].lower() + first[1:], paragraphs[1] if len(paragraphs) > 1 else ""


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """Build the parser; with ``only``, import just the module of that subcommand."""
    parser = OneLineParser(
        prog="chute",
        description="Parachute opening dynamics: Potvin's Ideal Parachute Model (IPM).",
    )
    parser.add_argument("--version", action="version", version=f"chute {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    commands = {only: COMMANDS[only]} if only in COMMANDS else COMMANDS
    for command, name in commands.items():
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as exc:  # a subcommand not built yet
            if exc.name != name:
                raise
            continue
        help_line, description = command_texts(mod.__doc__ or "")
        p = sub.add_parser(command, help=help_line, description=description)
        mod.add_options(p)
        p.set_defaults(func=mod.run)
    for cmd in sub.choices.values():  # every command: --quiet (warnings and notes hidden)
        if "--quiet" not in cmd._option_string_actions:
            cmd.add_argument(
                "--quiet",
                action="store_true",
                help="hide warnings and notes (--json output keeps them in its 'warnings')",
            )
    return parser


#: environment variables that set OpenBLAS's thread count (a user's setting is kept)
BLAS_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")


def _one_blas_thread() -> None:
    """One OpenBLAS thread for the command (and the worker processes it starts), unless the
    environment sets a count or numpy is already loaded (a caller's own process).

    chute's linear algebra is small (least-squares steps on Jacobians of 2-4 columns, the DRI's
    4x4 ``expm``; the heavy work is in numba kernels), so a pool buys nothing; but numpy and SciPy
    each start one when they load, whose idle threads spin (~0.1 s of CPU per command on the
    project's 2-core machine) and make small calls slower under load (see
    :func:`chute.web.app.limit_blas_threads`). Results do not change: OpenBLAS runs calls this
    small on one thread anyway.
    """
    import os

    if "numpy" in sys.modules or any(v in os.environ for v in BLAS_THREAD_VARS):
        return
    os.environ["OPENBLAS_NUM_THREADS"] = "1"


class Terminated(BaseException):
    """Raised in the main thread on SIGTERM, so that temporary files are removed as on SIGINT."""


def _raise_terminated(signum, frame):
    raise Terminated


def _on_sigterm():
    """Handle SIGTERM like SIGINT (unwind, clean up, exit 143); returns the old handler."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGTERM, _raise_terminated)


def _restore(old) -> None:
    import signal

    if old is not None:
        signal.signal(signal.SIGTERM, old)


#: option dests that name a file a command writes (announced "wrote FILE" on stderr)
OUTPUT_DESTS = ("csv", "plot", "output")


def _outputs(args) -> dict[str, float | None]:
    """Output path -> its modification time before the run (None: absent)."""
    import os

    out: dict[str, float | None] = {}
    for dest in OUTPUT_DESTS:
        path = getattr(args, dest, None)
        if isinstance(path, str) and path:
            try:
                out[path] = os.stat(path).st_mtime_ns
            except OSError:
                out[path] = None
    return out


def _written(args, before: dict[str, float | None]) -> list[str]:
    """The output paths the run created or changed."""
    import os

    done = []
    for path, mtime in before.items():
        try:
            now = os.stat(path).st_mtime_ns
        except OSError:
            continue
        if mtime is None or now != mtime:
            done.append(path)
    return done


def main(argv: list[str] | None = None) -> int:
    """Run the ``chute`` command line; returns the exit status."""
    from chute.errors import ChuteError, InputError

    argv = sys.argv[1:] if argv is None else list(argv)
    _one_blas_thread()
    first = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(first)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2, already printed)
        return int(exc.code or 0)
    if not getattr(args, "func", None):  # bare `chute`: a usage error, on stderr
        parser.print_help(sys.stderr)
        return 2
    from chute.cli import common

    common.QUIET = bool(getattr(args, "quiet", False))
    before = _outputs(args)
    old = _on_sigterm()
    try:
        rc = int(args.func(args) or 0)
        if rc == 0 and not common.QUIET:
            for path in _written(args, before):
                print(f"chute {args.command}: wrote {path}", file=sys.stderr)
        return rc
    except InputError as exc:
        from chute.cli.common import option_name

        field = option_name(exc.field, args.command)
        print(f"chute {args.command}: error: {field}: {exc.message}", file=sys.stderr)
        return 2
    except ChuteError as exc:
        from chute.cli.common import print_warnings

        print_warnings(exc.warnings, args.command)
        print(f"chute {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # output piped into e.g. `head`: stop quietly
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print(f"chute {args.command}: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print(f"chute {args.command}: terminated", file=sys.stderr)
        return 143
    except Exception as exc:  # a defect: still one line, never a traceback (tests flag it)
        text = " ".join(str(exc).split())[:200]
        print(
            f"chute {args.command}: internal error: {type(exc).__name__}: {text} (please report)",
            file=sys.stderr,
        )
        return 1
    finally:
        common.QUIET = False
        _restore(old)


def _exit(code: int) -> NoReturn:
    """End the process with status ``code`` as a normal exit would, but without the teardown.

    A normal exit waits for the non-daemon threads, runs the ``atexit`` handlers (worker pools,
    Dask clusters, temporary folders, logging), flushes stdout and stderr, and then frees every
    module and object: with numba's kernels loaded that last step alone costs ~0.15 s of CPU,
    after the command's output is written. This does the first three, then ``os._exit`` (as
    mypy's ``--fast-exit`` does, and multiprocessing's forked workers); a normal exit where the
    interpreter lacks the two hooks.
    """
    import atexit
    import os
    import threading

    shutdown = getattr(threading, "_shutdown", None)
    run_exitfuncs = getattr(atexit, "_run_exitfuncs", None)
    if shutdown is None or run_exitfuncs is None:
        raise SystemExit(code)
    shutdown()
    run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            if stream is not None:
                stream.flush()
        except (OSError, ValueError):  # stdout a closed pipe: what a normal exit reports
            code = code or 120
    os._exit(code)


def run() -> NoReturn:
    """The ``chute`` command: :func:`main` on ``sys.argv``, then :func:`_exit` with its status."""
    _exit(main())


if __name__ == "__main__":
    run()
