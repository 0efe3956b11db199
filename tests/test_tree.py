"""``tests/`` mirrors ``src/chute/``: every test file is named by the module it tests.

A test file ``tests/<pkg>/test_<x>.py`` (``<pkg>`` a folder path, or none for ``tests/``) tests
``src/chute/<pkg>/``: ``<x>`` is a module, subpackage or folder found under that folder (at any
depth: ``tests/web/test_tabs.py`` for ``src/chute/web/static/js/tabs/``), or starts with one
followed by an aspect (``test_opening_kernel.py``, ``test_dispersion_human.py``). A file
covering several modules may take the name of a module that is its concept from anywhere
under ``src/chute/`` (``tests/cli/test_common.py``, ``tests/web/test_serve.py`` for the
``chute serve`` server, ``tests/core/test_eq3.py``). ``tests/api/`` tests the one module
``chute/api.py``: its files are named by the api function they test (``test_dispersion.py``).

Apart, by design (:data:`CROSS_CUTTING`): ``tests/validation/`` compares several modules at once
against independent references and ``tests/regression/`` holds golden numbers of whole runs;
their files are named by the reference or the run, not by a module. The project's own checks
at the top (:data:`PROJECT_TESTS`) test the tree, not a module.
"""

from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TESTS = ROOT / "tests"
PKG = ROOT / "src" / "chute"

#: test folders named by what they check against, not by a module (see the module docstring)
CROSS_CUTTING: dict[str, str] = {
    "validation": "several modules against independent references (closed forms, other solvers)",
    "regression": "golden numbers of whole runs, which every module of the run contributes to",
}
#: the project's checks in tests/ itself, of the whole tree rather than one module: the docs, the
#: duplicated code, the glossary of public names, the layers, this file
PROJECT_TESTS: frozenset[str] = frozenset(
    {"test_docs.py", "test_duplicates.py", "test_glossary.py", "test_layering.py", "test_tree.py"}
)


def _names_under(folder: Path) -> frozenset[str]:
    """The names of every module (``x.py``), package and folder under ``folder``, any depth."""
    if not folder.is_dir():
        return frozenset()
    names = set()
    for p in folder.rglob("*"):
        if "__pycache__" in p.parts or p.name.startswith((".", "_")):
            continue
        if p.is_dir():
            names.add(p.name)
        elif p.suffix == ".py":
            names.add(p.stem)
    return frozenset(names)


@cache
def _every_module_name() -> frozenset[str]:
    return _names_under(PKG)


@cache
def _api_functions() -> frozenset[str]:
    """The public functions of ``chute/api.py``, read from its source."""
    tree = ast.parse((PKG / "api.py").read_text(encoding="utf-8"))
    return frozenset(
        n.name
        for n in tree.body
        if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef) and not n.name.startswith("_")
    )


def _named_by_module(stem: str, names: frozenset[str]) -> bool:
    """``stem`` (after ``test_``) is one of ``names`` or starts with one and an aspect."""
    words = stem.split("_")
    return any("_".join(words[:n]) in names for n in range(1, len(words) + 1))


def offence(path: Path) -> str | None:
    """Why the test file ``path`` (under tests/) is not named by a module, or None."""
    rel = path.relative_to(TESTS)
    folders, name = rel.parts[:-1], rel.name
    if folders and folders[0] in CROSS_CUTTING:
        return None
    if not folders and name in PROJECT_TESTS:
        return None
    stem = name.removeprefix("test_").removesuffix(".py")
    if folders[:1] == ("api",):
        own = _api_functions()
        where = "a function of src/chute/api.py"
    else:
        own = _names_under(PKG.joinpath(*folders))
        if not (PKG.joinpath(*folders)).is_dir():
            return f"tests/{'/'.join(folders)}/ mirrors no folder of src/chute/"
        where = f"a module or folder under src/chute/{'/'.join(folders)}"
    if _named_by_module(stem, own) or stem in _every_module_name():
        return None
    return f"{stem!r} is not {where} (nor a module name anywhere under src/chute/)"


def _test_files() -> list[Path]:
    return sorted(p for p in TESTS.rglob("test_*.py") if "__pycache__" not in p.parts)


def test_the_rule_itself():
    assert offence(TESTS / "core" / "test_opening.py") is None  # core/opening/
    assert offence(TESTS / "core" / "test_opening_kernel.py") is None  # with an aspect
    assert offence(TESTS / "web" / "test_tabs.py") is None  # web/static/js/tabs/
    assert offence(TESTS / "cli" / "test_common.py") is None
    assert offence(TESTS / "api" / "test_dispersion.py") is None  # api.dispersion
    assert offence(TESTS / "validation" / "test_vmath.py") is None
    assert offence(TESTS / "test_layering.py") is None
    assert "not a module" in offence(TESTS / "web" / "test_web_issue18.py")
    assert "not a module" in offence(TESTS / "cli" / "test_defects.py")
    assert "not a module" in offence(TESTS / "flysight" / "test_round2.py")
    assert "function of src/chute/api.py" in offence(TESTS / "api" / "test_canopy_size.py")
    assert "mirrors no folder" in offence(TESTS / "gui" / "test_x.py")
    assert {"simulate", "dispersion", "flysight"} <= _api_functions()


def test_every_test_file_is_named_by_a_module():
    bad = [f"{p.relative_to(ROOT)}: {why}" for p in _test_files() if (why := offence(p))]
    assert not bad, "test files not named by the module they test:\n  " + "\n  ".join(bad)


def test_every_test_folder_is_a_package_of_tests():
    """Each folder of tests is importable as ``tests.<pkg>`` (an ``__init__.py``), as the
    others are, so that two files of one name in two folders do not collide."""
    bad = [
        str(d.relative_to(ROOT))
        for d in sorted({p.parent for p in _test_files()})
        if not (d / "__init__.py").is_file()
    ]
    assert not bad, "test folders without __init__.py:\n  " + "\n  ".join(bad)
