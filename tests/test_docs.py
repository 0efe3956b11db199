"""The helpers of the documentation build (mkdocs.yml): the README as home page with its links
re-pointed into docs/, and docstring items written on one line split for the numpy parser.
The build itself runs in CI (`mkdocs build --strict`)."""

import importlib.util
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_readme_links_point_into_docs_and_repository_files_become_paths():
    pytest.importorskip("mkdocs")
    hooks = _load("mkdocs_hooks")
    readme = (
        "See [docs/serve.md](docs/serve.md#start), ![map](docs/serve_map.png), "
        "[the numbers](benchmarks/dispersion.json), [pyproject.toml](pyproject.toml), "
        "[web](https://example.org/x), [here](#quick-start), [gone](docs/nowhere.md)."
    )
    assert hooks._rewrite(readme, "", "") == (
        "See [docs/serve.md](serve.md#start), ![map](serve_map.png), "
        "the numbers (`benchmarks/dispersion.json`), `pyproject.toml`, "
        "[web](https://example.org/x), [here](#quick-start), [gone](nowhere.md)."
    )
    # from a page in docs/: its own links stay, a link out of docs/ becomes the path
    page = "[sequence.md](sequence.md) and [j](../benchmarks/dispersion.json)"
    assert hooks._rewrite(page, "docs", "") == (
        "[sequence.md](sequence.md) and j (`benchmarks/dispersion.json`)"
    )


def test_one_line_items_are_split_for_the_numpy_parser():
    pytest.importorskip("griffe")
    split = _load("griffe_docstrings").split_items
    doc = (
        "Summary with two  spaces.\n\n"
        "Parameters\n----------\n"
        "v_ff : quantity  Free-fall speed [m/s].\n"
        "density, altitude : quantity, optional  Air density, or the altitude.\n"
        "k : float\n    Already on its own line.\n\n"
        "Returns\n-------\n"
        "BatchResult  Arrays of the broadcast shape.\n"
    )
    assert split(doc) == (
        "Summary with two  spaces.\n\n"
        "Parameters\n----------\n"
        "v_ff : quantity\n    Free-fall speed [m/s].\n"
        "density, altitude : quantity, optional\n    Air density, or the altitude.\n"
        "k : float\n    Already on its own line.\n\n"
        "Returns\n-------\n"
        "BatchResult\n    Arrays of the broadcast shape.\n"
    )
