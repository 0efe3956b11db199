"""Tests of chute.core.results, the result protocol's helpers: the figure format from a suffix,
the Axes a plot draws on, the atomic figure write and the deprecated aliases.

References: the file signatures of the formats (PNG's 8-byte magic, ``%PDF-``, an XML/SVG
text), the folder listing (no temporary file left), and matplotlib's own Axes objects.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from chute.core.results import (  # noqa: E402
    FIGURE_SUFFIXES,
    Result,
    axes_list,
    deprecated_alias,
    figure_format,
    finish_log_axes,
    json_document,
    one_axes,
    panel_axes,
    write_figure,
)
from chute.errors import InputError  # noqa: E402

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def magic_ok(path, fmt: str) -> bool:
    data = open(path, "rb").read(400)
    if fmt == "png":
        return data.startswith(PNG_MAGIC)
    if fmt == "pdf":
        return data.startswith(b"%PDF-")
    return data.lstrip().startswith(b"<?xml") and b"<svg" in data


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.mark.parametrize("name", ["a.png", "a.PDF", "dir/a.b.svg"])
def test_figure_format_is_the_suffix(name):
    assert figure_format(name) == name.rsplit(".", 1)[1].lower()


@pytest.mark.parametrize("name", ["a.txt", "a", "a.jpg", "a.png.part"])
def test_figure_format_refuses_other_suffixes_naming_the_field_and_the_accepted(name):
    with pytest.raises(InputError) as exc:
        figure_format(name, "plot")
    assert exc.value.field == "plot"
    assert all(s in exc.value.message for s in FIGURE_SUFFIXES)


def test_one_axes_takes_an_axes_or_a_sequence_of_one_and_refuses_the_rest():
    _, ax = plt.subplots()
    assert one_axes(ax) is ax
    assert one_axes([ax]) is ax
    assert one_axes(np.array([ax])) is ax
    new = one_axes(None)
    assert new is not ax and new.figure is not ax.figure
    _, pair = plt.subplots(1, 2)
    for bad in ("ax", 3, pair, [ax, ax], {"ax": ax}, ax.figure):
        with pytest.raises(InputError) as exc:
            one_axes(bad)
        assert exc.value.field == "ax"


def test_panel_axes_one_axes_gets_the_main_panel_a_sequence_all_of_them():
    panels = ("main", "second", "third")
    _, ax = plt.subplots()
    axs, drawn = panel_axes(ax, panels, figsize=(6, 2))
    assert axs == [ax, None, None] and drawn is ax
    _, three = plt.subplots(1, 3)
    axs, drawn = panel_axes(three, panels, figsize=(6, 2))
    assert axs == list(three) and drawn is three
    axs, drawn = panel_axes(list(three), panels, figsize=(6, 2))
    assert axs == list(three)
    axs, drawn = panel_axes(None, panels, figsize=(6, 2))
    assert len(axs) == 3 and len({a.figure for a in axs}) == 1 and drawn.shape == (3,)
    _, two = plt.subplots(1, 2)
    for bad in (two, [ax, "x", ax], "ax", 1.0):
        with pytest.raises(InputError) as exc:
            panel_axes(bad, panels, figsize=(6, 2))
        assert exc.value.field == "ax" and "3 Axes" in exc.value.message


def test_panel_axes_hides_the_spare_cells_of_a_grid():
    axs, drawn = panel_axes(None, ("a", "b", "c"), figsize=(6, 4), rows=2)
    assert len(axs) == 3 and drawn.shape == (2, 2)
    assert [a.get_visible() for a in drawn.ravel()] == [True, True, True, False]


def test_axes_list_takes_one_to_n():
    _, three = plt.subplots(1, 3)
    assert axes_list(three[0], 2, "main", "each") == [three[0]]
    assert axes_list(three[:2], 2, "main", "each") == list(three[:2])
    with pytest.raises(InputError, match="1 to 2 Axes"):
        axes_list(three, 2, "main", "each")
    with pytest.raises(InputError):
        axes_list([], 2, "main", "each")


@pytest.mark.parametrize("fmt", ["png", "pdf", "svg"])
def test_write_figure_writes_the_format_of_the_suffix_atomically(tmp_path, fmt):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    target = tmp_path / f"f.{fmt}"
    target.write_bytes(b"old")
    write_figure(fig, target)
    assert magic_ok(target, fmt)
    assert os.listdir(tmp_path) == [target.name]  # no temporary file left
    assert not plt.fignum_exists(fig.number)  # closed


def test_write_figure_leaves_the_old_file_when_drawing_fails(tmp_path):
    fig, _ = plt.subplots()

    def broken(*args, **kwargs):
        raise RuntimeError("renderer failed")

    fig.savefig = broken
    target = tmp_path / "f.png"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        write_figure(fig, target)
    assert target.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["f.png"]


def test_write_figure_refuses_a_missing_folder_and_a_directory(tmp_path):
    fig, _ = plt.subplots()
    with pytest.raises(InputError, match="does not exist") as exc:
        write_figure(fig, tmp_path / "nope" / "f.png", "plot")
    assert exc.value.field == "plot"
    (tmp_path / "d.png").mkdir()
    with pytest.raises(InputError, match="directory"):
        write_figure(fig, tmp_path / "d.png")


@dataclass(frozen=True)
class _Listing(Result):
    JSON_LIST = "items"
    items: tuple = (1, 2)

    def to_dict(self):
        return {"items": list(self.items), "other": 0}

    def plot(self, ax=None):
        ax = one_axes(ax)
        ax.plot(self.items)
        return ax


@dataclass(frozen=True)
class _Plain(Result):
    def to_dict(self):
        return {"a": 1}

    def plot(self, ax=None):
        raise AssertionError("not drawn")


def test_json_document_is_the_dict_or_its_declared_list():
    assert json_document(_Listing()) == [1, 2]
    assert json_document(_Plain()) == {"a": 1}


def test_save_refuses_a_bad_suffix_before_drawing(tmp_path):
    with pytest.raises(InputError) as exc:
        _Plain().save(tmp_path / "x.txt")
    assert exc.value.field == "path" and ".png, .pdf, .svg" in exc.value.message
    with pytest.raises(InputError) as exc:
        _Plain().save(tmp_path / "x.jpg", field="plot")
    assert exc.value.field == "plot"
    assert os.listdir(tmp_path) == []


def test_save_writes_the_plot(tmp_path):
    assert _Listing().save(tmp_path / "x.svg") == tmp_path / "x.svg"
    assert b"<svg" in (tmp_path / "x.svg").read_bytes()


def test_deprecated_alias_warns_and_returns_the_new_attribute():
    @dataclass(frozen=True)
    class R:
        t_max_s: float = 1.5

        @property
        def t_max(self):
            return deprecated_alias(self, "t_max", "t_max_s")

    with pytest.warns(DeprecationWarning, match=r"R\.t_max is deprecated; use \.t_max_s"):
        assert R().t_max == 1.5
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert R().t_max_s == 1.5


def test_finish_log_axes_labels_titles_grids_and_keeps_the_legend():
    _, ax = plt.subplots()
    ax.loglog([1, 10], [1, 100], label="a line")
    assert finish_log_axes(ax, "x", "y", ("the title", "small"), legend_size="x-small") is ax
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_title()) == ("x", "y", "the title")
    assert ax.get_legend() is not None
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["a line"]
    assert any(line.get_visible() for line in ax.xaxis.get_gridlines())


def test_renamed_names_are_the_new_and_deprecated_names_of_a_class_and_its_bases():
    from chute.core.results import Renamed

    class Base:
        t_max = Renamed("t_max_s")

    class Point(Base):
        v0 = Renamed("v0_m_s")
        other = property(lambda self: 1)

    assert Renamed.names(Point) == {"t_max_s": "t_max", "v0_m_s": "v0"}
    assert Renamed.names(Base) == {"t_max_s": "t_max"}
