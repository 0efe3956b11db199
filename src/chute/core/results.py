"""The result protocol: what every result of a :mod:`chute.api` function offers.

- ``to_dict() -> dict``: JSON-ready, SI units in the key names (``_s``, ``_m_s``, ``_m2``, ``_n``,
  ``_kg``, ``_g`` ...); a key and the attribute of the same value have the same name.
- ``to_frame()``: a pandas DataFrame (one row a point, a jump, a canopy ...).
- ``plot(ax=None)``: draws the result and returns what it drew on. ``ax`` is None (a new
  figure), one matplotlib Axes, or, for a result drawn on several panels, a sequence of exactly
  that many Axes (the result's ``PANELS`` names them, main panel first). With one Axes a
  multi-panel result draws its main panel there. Anything else is refused with
  ``InputError("ax", ...)``.
- ``save(path)``: the result's figure (:meth:`Result.figure`, what ``--plot`` writes) written to
  ``path`` atomically (a temporary file beside it, then a rename), in the format of its suffix:
  one of :data:`FIGURE_SUFFIXES`; any other suffix is refused with ``InputError`` naming the
  field (``path``, or the ``field`` given).

**The printed JSON** (``chute COMMAND --json`` and the web routes) is :func:`json_document`:
``to_dict()``, except for the three results whose JSON has always been a list (the canopy
catalog, the universal-map table and the size-scaling study). Those declare the key of that
list in ``JSON_LIST`` and ``to_dict()`` holds it beside the other fields; the printed document is
``to_dict()[JSON_LIST]``, byte for byte what it was.

This module is in the core (it imports nothing of chute but :mod:`chute.errors`), so that results
of every layer follow it; matplotlib is imported only when a figure is drawn or written.
"""

from __future__ import annotations

import os
import sys
import warnings
from pathlib import Path
from typing import Any, ClassVar

from chute.core.atomic import atomic_path
from chute.errors import InputError

#: the figure formats :meth:`Result.save` writes (the suffix of the path, case ignored)
FIGURE_SUFFIXES: tuple[str, ...] = (".png", ".pdf", ".svg")


def deprecated_alias(record: Any, old: str, new: str) -> Any:
    """``record.new``, with a :class:`DeprecationWarning` that ``old`` is its deprecated name
    (the body of a deprecated property; kept for one release)."""
    warnings.warn(
        f"{type(record).__name__}.{old} is deprecated; use .{new}",
        DeprecationWarning,
        stacklevel=3,
    )
    return getattr(record, new)


class Renamed:
    """A deprecated attribute name, kept for one release: ``old = Renamed("new")`` in a class
    body makes ``obj.old`` warn (:func:`deprecated_alias`) and give ``obj.new``."""

    def __init__(self, new: str) -> None:
        self.new = new
        self.old = ""

    def __set_name__(self, owner: type, name: str) -> None:
        self.old = name

    def __get__(self, obj: Any, objtype: type | None = None) -> Any:
        if obj is None:
            return self
        return deprecated_alias(obj, self.old, self.new)

    @staticmethod
    def names(cls: type) -> dict[str, str]:
        """``{new name: deprecated name}`` of the :class:`Renamed` attributes of ``cls`` and its
        bases: where the JSON keeps a legacy key beside its renamed twin, these are the two
        (:func:`chute.core.records.with_legacy_keys`)."""
        return {
            value.new: name
            for klass in reversed(cls.__mro__)
            for name, value in vars(klass).items()
            if isinstance(value, Renamed)
        }


def json_document(result: Any) -> Any:
    """The JSON document of a result as ``chute COMMAND --json`` prints it: ``to_dict()``, or,
    for a result that declares ``JSON_LIST``, the list under that key of its ``to_dict()``."""
    d = result.to_dict()
    key = getattr(result, "JSON_LIST", None)
    return d[key] if key else d


def figure_format(path: str | os.PathLike, field: str = "path") -> str:
    """The figure format of ``path``'s suffix (``"png"``, ``"pdf"``, ``"svg"``); an
    :class:`InputError` naming ``field`` for any other suffix, or none."""
    suffix = Path(os.fspath(path)).suffix.lower()
    if suffix not in FIGURE_SUFFIXES:
        raise InputError(
            field,
            f"cannot write a figure to {os.fspath(path)!r}: the suffix "
            f"{suffix or '(none)'!r} is not one of {', '.join(FIGURE_SUFFIXES)}",
        )
    return suffix[1:]


def _pyplot():
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:  # a notebook's backend stays
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _is_axes(ax: Any) -> bool:
    from matplotlib.axes import Axes

    return isinstance(ax, Axes)


def _describe(ax: Any) -> str:
    text = repr(ax)
    return text if len(text) <= 60 else text[:57] + "..."


def one_axes(ax: Any = None, figsize: tuple[float, float] = (7.0, 4.5)):
    """The Axes a one-panel ``plot`` draws on: ``ax`` (one Axes, or a sequence of one), or a
    new figure's when None; anything else is refused with ``InputError("ax", ...)``."""
    if ax is None:
        _, ax = _pyplot().subplots(figsize=figsize, constrained_layout=True)
        return ax
    if _is_axes(ax):
        return ax
    items = _sequence(ax)
    if items is not None and len(items) == 1 and _is_axes(items[0]):
        return items[0]
    raise InputError("ax", f"expected one matplotlib Axes (or None), got {_describe(ax)}")


def finish_log_axes(
    ax: Any, xlabel: str, ylabel: str, title: tuple[str, str], legend_size: str = "small"
) -> Any:
    """The end of a log-log ``plot``: the axis labels, ``title`` (the text, its font size), a
    grid on the major and minor ticks and the legend; returns ``ax``."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title[0], fontsize=title[1])
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=legend_size)
    return ax


def _sequence(ax: Any) -> list | None:
    if isinstance(ax, str | bytes | dict):
        return None
    try:
        import numpy as np

        return list(np.ravel(np.asarray(ax, dtype=object)))
    except (TypeError, ValueError):
        return None


def panel_axes(
    ax: Any,
    panels: tuple[str, ...],
    figsize: tuple[float, float],
    rows: int = 1,
) -> tuple[list, Any]:
    """The Axes of a multi-panel ``plot``, one a name of ``panels`` (main panel first), and what
    ``plot`` returns.

    ``ax`` None: a new figure of ``len(panels)`` panels (``rows`` rows) -> (its Axes, their
    array). One Axes: the main panel there, the others not drawn -> ([ax, None, ...], ax). A
    sequence of ``len(panels)`` Axes -> (them, them). Anything else: ``InputError("ax", ...)``.
    """
    n = len(panels)
    if ax is None:
        cols = -(-n // rows)
        _, axs = _pyplot().subplots(rows, cols, figsize=figsize, constrained_layout=True)
        import numpy as np

        flat = list(np.ravel(axs))
        for extra in flat[n:]:
            extra.set_visible(False)
        return flat[:n], axs
    if _is_axes(ax):
        return [ax] + [None] * (n - 1), ax
    items = _sequence(ax)
    if items is not None and len(items) == n and all(_is_axes(a) for a in items):
        return items, ax
    raise InputError(
        "ax",
        f"expected one matplotlib Axes (the {panels[0]} panel) or a sequence of {n} Axes "
        f"({', '.join(panels)}), got {_describe(ax)}",
    )


def axes_list(ax: Any, n_max: int, main: str, each: str) -> list:
    """``ax`` as a list of 1 to ``n_max`` Axes (one Axes: ``[ax]``), for a ``plot`` drawing a
    variable number of panels (``main``: what one Axes gets; ``each``: what a sequence holds);
    anything else is refused with ``InputError("ax", ...)``."""
    if _is_axes(ax):
        return [ax]
    items = _sequence(ax)
    if items is not None and 1 <= len(items) <= n_max and all(_is_axes(a) for a in items):
        return items
    raise InputError(
        "ax",
        f"expected one matplotlib Axes ({main}) or a sequence of 1 to {n_max} Axes ({each}), "
        f"got {_describe(ax)}",
    )


def first_axes(drawn: Any):
    """The first Axes of what a ``plot`` returned (one Axes, or an array or sequence of them)."""
    if hasattr(drawn, "figure") and not isinstance(drawn, list | tuple):
        return drawn
    items = _sequence(drawn) or []
    return next(a for a in items if a is not None)


def write_figure(
    fig, path: str | os.PathLike, field: str = "path", dpi: int = 120, fmt: str | None = None
) -> Path:
    """Write ``fig`` to ``path`` in ``fmt``, or else the format of its suffix
    (:func:`figure_format`), atomically: a temporary ``.NAME.PID.XXXX.part`` beside it
    (:func:`chute.core.atomic.atomic_path`), renamed onto ``path`` once complete; then close the
    figure. Returns the path. Every figure chute writes goes through here."""
    if fmt is None:
        fmt = figure_format(path, field)
    target = Path(os.fspath(path))
    try:
        with atomic_path(target, field) as tmp:
            fig.savefig(tmp, format=fmt, dpi=dpi)
    finally:
        _pyplot().close(fig)
    return target


class Result:
    """Mixin of a result record: :meth:`save` and :meth:`figure` from its ``plot``.

    A result sets ``JSON_LIST`` when its printed JSON is one list of its ``to_dict()``
    (:func:`json_document`), ``PANELS`` when it draws several panels (their names, main first),
    and overrides :meth:`figure` when what it saves is more than ``plot()`` on a new figure.
    """

    JSON_LIST: ClassVar[str | None] = None
    PANELS: ClassVar[tuple[str, ...]] = ()
    #: resolution of a saved raster figure [dots per inch]
    SAVE_DPI: ClassVar[int] = 120

    def figure(self):
        """The figure :meth:`save` writes (and ``chute COMMAND --plot``): :meth:`plot` on a new
        figure. Returns the matplotlib Figure."""
        return first_axes(self.plot()).figure  # type: ignore[attr-defined]

    def save(self, path: str | os.PathLike, *, field: str = "path") -> Path:
        """Write :meth:`figure` to ``path`` (png, pdf or svg, from the suffix), atomically.

        Raises
        ------
        InputError  (naming ``field``) for another suffix or a folder that cannot be written;
            nothing is drawn then.
        """
        figure_format(path, field)
        return write_figure(self.figure(), path, field, dpi=self.SAVE_DPI)
