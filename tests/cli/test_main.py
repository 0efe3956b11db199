"""The ``chute`` entry point itself (the subcommands have their own test modules)."""

import os
import subprocess
import sys

import chute
from chute.cli.main import BLAS_THREAD_VARS, main


def test_version_prints_the_package_version(capsys):
    assert main(["--version"]) == 0
    out = capsys.readouterr().out
    assert out == f"chute {chute.__version__}\n"
    assert out == "chute 0.1.0\n"


def test_version_through_the_real_entry_point():
    done = subprocess.run(
        [sys.executable, "-m", "chute.cli.main", "--version"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert (done.returncode, done.stdout, done.stderr) == (0, "chute 0.1.0\n", "")


def _blas_threads_after_a_command(env: dict, before: str = "") -> str:
    """Exit status, OpenBLAS thread counts and OPENBLAS_NUM_THREADS after ``chute simulate
    --json`` run by ``main()`` in a fresh process (``before``: code run first)."""
    code = (
        f"{before}\n"
        "import contextlib, io, os\n"
        "from chute.cli.main import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    rc = main(['simulate', '--json'])\n"
        "from threadpoolctl import threadpool_info\n"
        "n = sorted({i['num_threads'] for i in threadpool_info() if i['internal_api'] == 'openblas'})\n"
        "print(rc, n, os.environ.get('OPENBLAS_NUM_THREADS'))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    return done.stdout.strip()


def test_a_command_starts_openblas_with_one_thread_unless_the_environment_sets_a_count():
    """No idle BLAS pool spinning at start-up; a user's thread count and a caller's own process
    (numpy already loaded) are left alone."""
    env = {k: v for k, v in os.environ.items() if k not in BLAS_THREAD_VARS}
    two = min(2, os.cpu_count() or 1)
    assert _blas_threads_after_a_command(env) == "0 [1] 1"
    assert _blas_threads_after_a_command({**env, "OPENBLAS_NUM_THREADS": "2"}) == f"0 [{two}] 2"
    assert _blas_threads_after_a_command({**env, "OMP_NUM_THREADS": "2"}) == f"0 [{two}] None"
    rc, *_, var = _blas_threads_after_a_command(env, "import numpy").split()
    assert (rc, var) == ("0", "None")


def test_the_entry_point_exits_without_teardown_but_as_a_normal_exit_would():
    """run()/_exit(): the status, every byte written to stdout and stderr, the atexit handlers
    and the non-daemon threads of a normal exit; only the interpreter's teardown is skipped."""
    code = (
        "import atexit, sys, threading, time\n"
        "from chute.cli.main import _exit\n"
        "atexit.register(lambda: print('atexit ran'))\n"
        "threading.Thread(target=lambda: (time.sleep(0.3), print('thread done'))).start()\n"
        "sys.stdout.write('x' * 1_000_000 + '\\n')\n"
        "sys.stderr.write('to stderr')\n"
        "_exit(3)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}  # stdout buffered
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 3
    assert done.stdout == "x" * 1_000_000 + "\nthread done\natexit ran\n"
    assert done.stderr == "to stderr"


def test_the_console_script_is_the_fast_exit_entry_point():
    import tomllib
    from pathlib import Path

    pyproject = Path(__file__).resolve().parents[2] / "pyproject.toml"
    scripts = tomllib.loads(pyproject.read_text())["project"]["scripts"]
    assert scripts == {"chute": "chute.cli.main:run"}


def test_package_version_is_the_one_in_pyproject():
    import tomllib
    from pathlib import Path

    pyproject = Path(__file__).resolve().parents[2] / "pyproject.toml"
    assert tomllib.loads(pyproject.read_text())["project"]["version"] == chute.__version__


def test_a_repeated_option_is_refused_naming_it(capsys):
    from chute.cli.main import main

    assert main(["simulate", "--weight", "100 lbf", "--weight", "205 lbf"]) == 2
    err = capsys.readouterr().err
    assert "--weight: given more than once" in err


def test_bare_chute_prints_usage_to_stderr_with_exit_2(capsys):
    from chute.cli.main import main

    assert main([]) == 2
    out, err = capsys.readouterr()
    assert out == "" and "usage: chute" in err


def test_every_option_reaches_the_api_function():
    """No option is dropped on the way to chute.api: each dest of a command's parser is a keyword
    of its api function, an output of the shell (--json, --plot, --csv, --quiet), or one of the
    few the shell maps by name (listed here). ``chute synth --dsigma0`` and ``chute fit
    --dsigma0`` were accepted and ignored before."""
    import inspect

    from chute import api
    from chute.cli.main import build_parser

    shell = {"help", "json", "plot", "quiet", "csv", "func", "version"}
    mapped = {
        "synth": {"out", "flysight"},
        "fit": {"k", "t_ep"},
    }  # -> output/format, k_start, refused
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    checked = 0
    for name, command in sub.choices.items():
        if name not in api.COMMANDS:
            continue
        params = inspect.signature(getattr(api, api.COMMANDS[name])).parameters
        dests = {a.dest for a in command._actions} - shell - mapped.get(name, set())
        assert dests <= set(params), (name, sorted(dests - set(params)))
        checked += 1
    assert checked >= 14
