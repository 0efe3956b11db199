"""The core imports no units or plotting library (poliastro-style import contract), and the
simulate command does not import the heavy optional stacks."""

import subprocess
import sys


def _modules_after(code: str) -> set[str]:
    out = subprocess.run(
        [sys.executable, "-c", code + "\nimport sys; print(' '.join(sys.modules))"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return set(out.split())


def test_core_is_free_of_units_and_plotting():
    mods = _modules_after(
        "import chute.core.solve, chute.core.inputs, chute.core.two_stage, chute.core.atmosphere, "
        "chute.core.opening.solve, chute.core.opening.solution, chute.core.opening.energy"
    )
    assert not {m for m in mods if m.split(".")[0] in {"pint", "matplotlib", "pandas"}}


def test_simulate_json_imports_no_plotting_or_dataframes():
    mods = _modules_after(
        "import contextlib, io\nfrom chute.cli.main import main\n"
        "with contextlib.redirect_stdout(io.StringIO()): main(['simulate', '--json'])"
    )
    # (dask itself may appear: pint imports dask.base whenever dask is installed)
    assert not {
        m for m in mods if m.split(".")[0] in {"matplotlib", "pandas", "numba", "distributed"}
    }
