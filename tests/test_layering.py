"""The package's layers, read from the source with ``ast`` (imports inside functions included):

- the layer order (:data:`LAYERS`, lowest first): a module imports its own layer or a lower one,
  never a higher one, at module level or inside a function; only an import under
  ``if TYPE_CHECKING:`` (which never runs) may name a higher layer, for a type;
- no import cycles among modules, counting imports inside functions too (an import inside a
  function still runs before the function can finish) and those between the modules of one
  package; only ``if TYPE_CHECKING:`` imports do not count;
- the shells: nothing outside ``chute.cli`` and ``chute.web`` imports them; ``chute.web`` never
  imports ``chute.cli``; ``chute.cli`` imports ``chute.web`` only in ``chute/cli/serve.py``;
- the core imports nothing of chute but ``chute.core.*`` and ``chute.errors``;
- ``chute.methods`` (the classical methods) does not import ``chute.riser`` or ``chute.flysight``;
- argparse stays in the CLI: no ``parse_args``/``build_parser`` and no ``InputError("--...")``
  (an option spelling as the error field) outside ``chute/cli/``;

and, at run time, the core loads no units or plotting library and ``chute simulate --json`` loads
no plotting or dataframe stack (poliastro-style import contract).

Outside the order: the root package ``chute`` (``chute/__init__.py``: the version and the lazy
re-exports of PEP 562, loaded by ``importlib`` when a name is first used) imports nothing of chute
by an import statement, and any module may import it (``from chute import __version__``);
``chute/data/`` holds data files (the catalog's TOML, the universal map), no module. Two
modules the order does not name sit in its lowest layer with ``core`` and ``errors``, since they
import nothing of chute but ``chute.errors``: ``chute.budget`` (wall-clock limits, checked by the
core's solves) and ``chute.signal`` (the filters shared by riser, FlySight and human factors).

Every rule's failure lists every offending import as ``path:line: importer -> imported``, and a
cycle as its modules in order with the import that makes each step.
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


#: where an import statement stands
MODULE, FUNCTION, TYPE_ONLY = "module", "function", "type-checking"


@dataclass(frozen=True)
class Import:
    importer: str  # dotted module name
    imported: str  # dotted module name (a submodule where ``from pkg import sub`` names one)
    line: int
    where: str  # MODULE (runs at import time), FUNCTION (when called), TYPE_ONLY (never runs)

    @property
    def top_level(self) -> bool:
        """Runs at import time (not inside a function, not under TYPE_CHECKING)."""
        return self.where == MODULE

    @property
    def runs(self) -> bool:
        """Runs at all (at import time or inside a function; not under TYPE_CHECKING)."""
        return self.where != TYPE_ONLY

    def __str__(self) -> str:
        where = {MODULE: "", FUNCTION: " (inside a function)", TYPE_ONLY: " (TYPE_CHECKING)"}
        return (
            f"{_path(self.importer)}:{self.line}: {self.importer} -> {self.imported}"
            f"{where[self.where]}"
        )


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


def _walk(node: ast.AST, where: str = MODULE):
    """(node, where) for every node: ``where`` turns FUNCTION inside functions and TYPE_ONLY
    under ``if TYPE_CHECKING:`` (neither runs when the module is imported; the second never)."""
    for child in ast.iter_child_nodes(node):
        inner = where
        if where == MODULE and isinstance(
            child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda
        ):
            inner = FUNCTION
        yield child, where
        if isinstance(child, ast.If) and _is_type_checking(child.test):
            for grandchild in child.body:
                yield grandchild, TYPE_ONLY
                yield from _walk(grandchild, TYPE_ONLY)
            for grandchild in child.orelse:
                yield grandchild, where
                yield from _walk(grandchild, where)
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
        for node, where in _walk(_tree(module)):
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
                    found.append(Import(module, target, node.lineno, where))
    return tuple(dict.fromkeys(found))  # one per statement (``from m import a, b``: one)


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
    for node, _ in _walk(tree):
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
    for node, _ in _walk(tree):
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
    tree = ast.parse(
        "from . import x\nif TYPE_CHECKING:\n    import chute.cli\nelse:\n    import chute.api\n"
        "def f():\n    import chute.web\n    if TYPE_CHECKING:\n        import chute.io\n"
        "class C:\n    def m(self):\n        import chute.core\n"
    )
    got = [(n.names[0].name, w) for n, w in _walk(tree) if isinstance(n, ast.Import)]
    assert got == [
        ("chute.cli", TYPE_ONLY),
        ("chute.api", MODULE),
        ("chute.web", FUNCTION),
        ("chute.io", TYPE_ONLY),
        ("chute.core", FUNCTION),
    ]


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


def _components(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one node of the directed graph (each a
    group of modules that import each other, directly or through others), each sorted, in
    order (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)

    for root in sorted(graph):
        if root in index:
            continue
        visit(root)
        work = [(root, iter(sorted(graph[root])))]
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    visit(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                group = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    group.append(member)
                    if member == node:
                        break
                if len(group) > 1:
                    found.append(sorted(group))
    return sorted(found)


def _shortest_cycle(graph: dict[str, set[str]], start: str) -> list[str]:
    """The shortest cycle through ``start`` as [start, ..., start] ([] if none; breadth first)."""
    came_from: dict[str, str] = {}
    frontier = [start]
    while frontier:
        following = []
        for node in frontier:
            for child in sorted(graph[node]):
                if child == start:
                    path = [node]
                    while path[-1] != start:
                        path.append(came_from[path[-1]])
                    return [start, *reversed(path[:-1]), start] if node != start else [start] * 2
                if child not in came_from:
                    came_from[child] = node
                    following.append(child)
        frontier = following
    return []


def test_components_and_cycles_of_a_graph():
    graph = {
        "a": {"b"},
        "b": {"c", "d"},
        "c": {"a"},
        "d": {"e"},
        "e": {"d"},
        "f": {"a"},
        "g": set(),
    }
    assert _components(graph) == [["a", "b", "c"], ["d", "e"]]
    assert _shortest_cycle(graph, "a") == ["a", "b", "c", "a"]
    assert _shortest_cycle(graph, "e") == ["e", "d", "e"]
    assert _shortest_cycle(graph, "f") == []
    assert _components({"a": {"b"}, "b": set(), "c": {"a", "b"}}) == []
    assert _components({"a": {"b"}, "b": {"c"}, "c": {"d"}, "d": {"b"}}) == [["b", "c", "d"]]


def _import_graph() -> tuple[dict[str, set[str]], dict[tuple[str, str], list[Import]]]:
    """The modules and the imports among them that run (at module level or inside a function;
    not those under TYPE_CHECKING), with the import statements of each edge."""
    graph: dict[str, set[str]] = {m: set() for m in _modules()}
    edges: dict[tuple[str, str], list[Import]] = {}
    for imp in _imports():
        if imp.runs and imp.imported in graph and imp.imported != imp.importer:
            graph[imp.importer].add(imp.imported)
            edges.setdefault((imp.importer, imp.imported), []).append(imp)
    return graph, edges


def _cycle_report(graph, edges) -> list[str]:
    """Each group of modules in a cycle: its members, its shortest cycle, and every import
    among its members (the statements to cut)."""
    lines = []
    for n, group in enumerate(_components(graph), 1):
        members = set(group)
        cycle = _shortest_cycle({m: graph[m] & members for m in group}, group[0])
        lines.append(f"group {n}: {', '.join(group)}")
        lines.append("  cycle: " + " -> ".join(cycle))
        inside = [i for (a, b), imps in sorted(edges.items()) if {a, b} <= members for i in imps]
        lines += [f"  {i}" for i in inside]
    return lines


def test_no_import_cycles():
    """No module imports, directly or through others, a module that imports it back: imports
    inside functions count, and so do those between the modules of one package."""
    graph, edges = _import_graph()
    report = _cycle_report(graph, edges)
    groups = sum(1 for line in report if line.startswith("group"))
    assert not report, (
        f"{groups} groups of modules import each other (imports inside functions count, "
        "TYPE_CHECKING ones do not):\n  " + "\n  ".join(report)
    )


#: the layers, lowest first: a module may import its own layer or a lower one (the name is the
#: part after ``chute.``: a module or a package; see the module docstring for budget and signal)
LAYERS: tuple[tuple[str, ...], ...] = (
    ("core", "errors", "budget", "signal"),
    ("units", "workers", "io"),
    ("methods",),  # the classical methods and human factors: pure functions on the core's
    ("catalog",),
    ("plotting",),
    ("scenario", "simulation", "opening_scenario"),
    ("riser",),
    ("flysight",),
    ("studies",),
    ("api",),
    ("cli", "web"),
)


def _layer(module: str) -> int | None:
    """The layer of a chute module (its index in :data:`LAYERS`), None outside the order (the
    root package ``chute``, ``chute.data``)."""
    top = module.split(".")[1] if "." in module else None
    return next((n for n, names in enumerate(LAYERS) if top in names), None)


def _layer_name(module: str) -> str:
    layer = _layer(module)
    return "/".join(LAYERS[layer]) if layer is not None else "none"


def test_layer_of_a_module():
    assert _layer("chute.core.opening.solve") == 0 == _layer("chute.errors")
    assert _layer("chute.io.files") == 1 and _layer("chute.studies.dispersion.run") == 8
    assert _layer("chute.web.app") == _layer("chute.cli.main") == len(LAYERS) - 1
    assert _layer("chute") is None and _layer("chute.data") is None


def test_every_module_has_a_layer():
    """A new top-level module or package of chute is placed in :data:`LAYERS`."""
    bare = [m for m in _modules() if m != "chute" and _layer(m) is None]
    assert not bare, "modules in no layer of LAYERS (place them):\n  " + "\n  ".join(bare)


def test_no_import_from_a_higher_layer():
    """Every import that runs (at module level or inside a function) names the importer's own
    layer or a lower one; only a ``TYPE_CHECKING`` import may name a higher layer."""
    bad = []
    for imp in _imports():
        low, high = _layer(imp.importer), _layer(imp.imported)
        if imp.runs and low is not None and high is not None and high > low:
            bad.append(f"{imp} [{_layer_name(imp.importer)} imports {_layer_name(imp.imported)}]")
    assert not bad, _fail(
        f"{len(bad)} imports from a higher layer (lowest first: "
        + " < ".join("/".join(names) for names in LAYERS)
        + ")",
        bad,
    )


def test_the_root_package_imports_nothing_of_chute():
    """``chute/__init__.py`` stays outside the order: its public names load lazily (PEP 562)."""
    bad = [i for i in _imports() if i.importer == "chute" and i.runs]
    assert not bad, _fail("chute/__init__.py imports chute modules", bad)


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


def _numba_function_names() -> set[str]:
    """Names of the functions defined under a numba ``@njit``/``@jit`` decorator in chute."""
    names = set()
    for module in _modules():
        for node, _ in _walk(_tree(module), True):
            if isinstance(node, ast.FunctionDef) and any(
                "jit" in ast.unparse(d).split("(")[0] for d in node.decorator_list
            ):
                names.add(node.name)
    return names


def test_flysight_calls_take_at_most_6_positional_arguments():
    """Issue 29: the FlySight pipeline passes records and keywords, not runs of positional
    arguments. Calls into its numba kernels are exempt: a compiled kernel takes arrays and floats
    positionally (no records in nopython code); ``kernels().NAME`` reaches a compiled one."""
    compiled = _numba_function_names()
    assert {"_rk4", "_two_stage_many", "accel", "integrate"} <= compiled  # the scan sees them
    bad = []
    for module in _modules():
        if not _within(module, "chute.flysight"):
            continue
        for node, _ in _walk(_tree(module), True):
            if not (isinstance(node, ast.Call) and len(node.args) > 6):
                continue
            name = ast.unparse(node.func).rsplit(".", 1)[-1]
            if name not in compiled:
                bad.append(
                    f"{_path(module)}:{node.lineno}: {ast.unparse(node.func)} ({len(node.args)})"
                )
    assert not bad, _fail("calls with more than 6 positional arguments", bad)
