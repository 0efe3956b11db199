"""The ``chute`` entry point itself (the subcommands have their own test modules)."""

import subprocess
import sys

import chute
from chute.cli.main import main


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
