"""The package's layers, read from the source with ``ast`` (imports inside functions included):

- the shells: nothing outside ``chute.cli`` and ``chute.web`` imports them; ``chute.web`` never
  imports ``chute.cli``; ``chute.cli`` imports ``chute.web`` only in ``chute/cli/serve.py``;
- the core imports nothing of chute but ``chute.core.*`` and ``chute.errors``;
- ``chute.methods`` (the classical methods) does not import ``chute.riser`` or ``chute.flysight``;
- no import cycles among modules, counting module-level imports (those run at import time);
- argparse stays in the CLI: no ``parse_args``/``build_parser`` and no ``InputError("--...")``
  (an option spelling as the error field) outside ``chute/cli/``;

and, at run time, the core loads no units or plotting library and ``chute simulate --json`` loads
no plotting or dataframe stack (poliastro-style import contract).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from dataclasses import dataclass
from functools import cache
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PKG = SRC / "chute"


@dataclass(frozen=True)
class Import:
    importer: str  # dotted module name
    imported: str  # dotted module name (a submodule where ``from pkg import sub`` names one)
    line: int
    top_level: bool  # runs at import time (not inside a function, not under TYPE_CHECKING)

    def __str__(self) -> str:
        where = "" if self.top_level else " (not at module level)"
        return f"{_path(self.importer)}:{self.line}: {self.importer} -> {self.imported}{where}"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _path(module: str) -> str:
    base = SRC.joinpath(*module.split("."))
    path = base / "__init__.py" if base.is_dir() else base.with_suffix(".py")
    return str(path.relative_to(SRC.parent))


@cache
def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PKG.rglob("*.py"))}


@cache
def _tree(module: str) -> ast.Module:
    path = _modules()[module]
    return ast.parse(path.read_text(encoding="utf-8"), str(path))


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _walk(node: ast.AST, top_level: bool):
    """(node, top_level) for every node; top_level turns False inside functions and under
    ``if TYPE_CHECKING:`` (neither runs when the module is imported)."""
    for child in ast.iter_child_nodes(node):
        inner = top_level
        if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            inner = False
        yield child, top_level
        if isinstance(child, ast.If) and _is_type_checking(child.test):
            for grandchild in child.body:
                yield grandchild, False
                yield from _walk(grandchild, False)
            for grandchild in child.orelse:
                yield grandchild, top_level
                yield from _walk(grandchild, top_level)
        else:
            yield from _walk(child, inner)


def _resolve(module: str, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    package = module if _path(module).endswith("__init__.py") else module.rpartition(".")[0]
    base = package.split(".")
    if node.level > 1:
        base = base[: -(node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


@cache
def _imports() -> tuple[Import, ...]:
    """Every import of a chute module by a chute module."""
    found = []
    modules = _modules()
    for module in modules:
        for node, top in _walk(_tree(module), True):
            targets = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(module, node)
                for alias in node.names:
                    sub = f"{base}.{alias.name}"
                    targets.append(sub if sub in modules else base)
            for target in targets:
                if target == "chute" or target.startswith("chute."):
                    found.append(Import(module, target, node.lineno, top))
    return tuple(found)


def _within(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def _fail(rule: str, offenders) -> str:
    lines = sorted(map(str, offenders), key=lambda s: (s.split(":")[0], int(s.split(":")[1])))
    return rule + ":\n  " + "\n  ".join(lines)


def _imports_of(package: str, by) -> list[Import]:
    return [i for i in _imports() if _within(i.imported, package) and by(i.importer)]


def _library(module: str) -> bool:
    return not (_within(module, "chute.cli") or _within(module, "chute.web"))


def _argparse_names(tree: ast.AST) -> list[tuple[int, str]]:
    """(line, name) of every use or definition of parse_args/build_parser."""
    found = []
    for node, _ in _walk(tree, True):
        if isinstance(node, ast.Name):
            name = node.id
        elif isinstance(node, ast.Attribute):
            name = node.attr
        elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            name = node.name
        elif isinstance(node, ast.ImportFrom):
            found += [(node.lineno, a.name) for a in node.names if a.name in ARGPARSE_NAMES]
            continue
        else:
            continue
        if name in ARGPARSE_NAMES:
            found.append((node.lineno, name))
    return found


ARGPARSE_NAMES = {"parse_args", "build_parser"}


def _option_fields(tree: ast.AST) -> list[tuple[int, str]]:
    """(line, field) of every InputError("--...", ...) (plain or f-string field)."""
    found = []
    for node, _ in _walk(tree, True):
        if not (isinstance(node, ast.Call) and node.args):
            continue
        func = node.func
        if (
            getattr(func, "id", None) != "InputError"
            and getattr(func, "attr", None) != "InputError"
        ):
            continue
        field = node.args[0]
        if isinstance(field, ast.JoinedStr) and field.values:
            field = field.values[0]
        if isinstance(field, ast.Constant) and str(field.value).startswith("--"):
            found.append((node.lineno, field.value))
    return found


def _outside_cli(scan) -> dict[str, list[str]]:
    """module -> offending lines, for the modules outside chute/cli/ where scan finds any."""
    found = {}
    for module in _modules():
        if not _within(module, "chute.cli"):
            hits = [f"{_path(module)}:{line}: {what}" for line, what in scan(_tree(module))]
            if hits:
                found[module] = hits
    return found


def test_the_scan_sees_imports_in_functions_and_relative_ones():
    imports = _imports()
    assert any(i.importer == "chute.cli.serve" and i.imported == "chute.web.app" for i in imports)
    assert any(not i.top_level for i in imports) and any(i.top_level for i in imports)
    tree = ast.parse("from . import x\nif TYPE_CHECKING:\n    import chute.cli\n")
    assert [top for node, top in _walk(tree, True) if isinstance(node, ast.Import)] == [False]


def test_the_scan_sees_argparse_names_and_option_fields():
    tree = ast.parse(
        "from chute.cli.main import build_parser\n"
        "def f(x):\n"
        "    a = build_parser('fit').parse_args([])\n"
        "    raise InputError(f'--{x}', 'bad') if a else errors.InputError('--weight', 'bad')\n"
        "InputError('weight', '--weight must be > 0')\n"
    )
    assert {n for _, n in _argparse_names(tree)} == ARGPARSE_NAMES
    assert [line for line, _ in _option_fields(tree)] == [4, 4]


def test_the_library_imports_neither_cli_nor_web():
    bad = _imports_of("chute.cli", _library) + _imports_of("chute.web", _library)
    assert not bad, _fail("modules outside chute.cli/chute.web that import them", bad)


def test_web_never_imports_cli():
    bad = _imports_of("chute.cli", lambda m: _within(m, "chute.web"))
    assert not bad, _fail("chute.web imports chute.cli", bad)


def test_cli_imports_web_only_to_serve_it():
    bad = _imports_of("chute.web", lambda m: _within(m, "chute.cli") and m != "chute.cli.serve")
    assert not bad, _fail("chute.cli imports chute.web outside chute/cli/serve.py", bad)


def test_core_imports_only_core_and_errors():
    bad = [
        i
        for i in _imports_of("chute", lambda m: _within(m, "chute.core"))
        if not (_within(i.imported, "chute.core") or i.imported == "chute.errors")
    ]
    assert not bad, _fail("chute.core imports chute modules outside chute.core/chute.errors", bad)


def test_methods_import_no_riser_or_flysight():
    bad = [
        i
        for i in _imports_of("chute", lambda m: _within(m, "chute.methods"))
        if _within(i.imported, "chute.riser") or _within(i.imported, "chute.flysight")
    ]
    assert not bad, _fail("chute.methods imports chute.riser/chute.flysight", bad)


def _find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the directed graph as [a, b, ..., a], or None (iterative DFS)."""
    white, grey = 0, 1
    colour = dict.fromkeys(graph, white)
    for start in sorted(graph):
        if colour[start] != white:
            continue
        colour[start] = grey
        stack = [(start, iter(sorted(graph[start])))]
        while stack:
            node, children = stack[-1]
            child = next(children, None)
            if child is None:
                colour[node] = 2
                stack.pop()
            elif colour.get(child) == grey:
                path = [n for n, _ in stack]
                return path[path.index(child) :] + [child]
            elif colour.get(child) == white:
                colour[child] = grey
                stack.append((child, iter(sorted(graph[child]))))
    return None


def test_find_cycle_finds_one_and_only_one():
    assert _find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert _find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_no_import_cycles_at_module_level():
    graph: dict[str, set[str]] = {m: set() for m in _modules()}
    lines: dict[tuple[str, str], int] = {}
    for imp in _imports():
        if imp.top_level and imp.imported in graph and imp.imported != imp.importer:
            graph[imp.importer].add(imp.imported)
            lines.setdefault((imp.importer, imp.imported), imp.line)
    cycle = _find_cycle(graph)
    assert cycle is None, _fail(
        "import cycle among module-level imports",
        [f"{_path(a)}:{lines[a, b]}: {a} -> {b}" for a, b in zip(cycle, cycle[1:])],  # noqa: B905
    )


def test_no_argparse_outside_cli():
    bad = [h for hits in _outside_cli(_argparse_names).values() for h in hits]
    assert not bad, _fail("parse_args/build_parser outside chute/cli/", bad)


def test_library_input_errors_name_api_fields_not_options():
    """The library names the API keyword (``weight``), never the option (``--weight``); the CLI
    re-spells fields in one place (chute.cli.common.option_name)."""
    bad = [h for hits in _outside_cli(_option_fields).values() for h in hits]
    assert not bad, _fail('InputError("--...") outside chute/cli/', bad)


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
