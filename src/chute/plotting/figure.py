"""What the figure writers share: panels stacked on one time axis, and the atomic write."""

from __future__ import annotations

import os


def stacked_panels(solution, panels, figsize: tuple[float, float]):
    """A figure of ``len(panels)`` panels on one shared time axis, each drawn by its
    ``panel(solution, ax)``, the time label on the bottom one only. Returns (fig, axes)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(panels), 1, sharex=True, figsize=figsize)
    for panel, ax in zip(panels, axes, strict=True):
        panel(solution, ax)
    for ax in axes[:-1]:
        ax.set_xlabel("")
    return fig, axes


def titled_panels(
    solution, panels, *, figsize: tuple[float, float], title: str, footer: str, pad=None
):
    """:func:`stacked_panels` with ``title`` over the top panel (``pad``: its distance in points,
    None for matplotlib's) and the inputs in a ``footer`` line (:func:`add_footer`). Returns the
    figure."""
    fig, axes = stacked_panels(solution, panels, figsize=figsize)
    axes[0].set_title(title, fontsize="medium", pad=pad)
    return add_footer(fig, (footer, 0.02))


def add_footer(fig, footer: tuple[str, float]):
    """A line of small print along the bottom of ``fig``: ``footer`` is (the text, the height
    kept free for it as a fraction of the figure), the figure laid out tightly above it.
    Returns the figure."""
    text, height = footer
    fig.text(0.01, 0.005, text, fontsize="x-small")
    fig.tight_layout(rect=(0, height, 1, 1))
    return fig


def write_figure(
    fig,
    path: str | os.PathLike,
    field: str = "plot",
    dpi: int = 120,
    fmt: str | None = "png",
    footer: tuple[str, float] | None = None,
) -> None:
    """Write ``fig`` to ``path`` atomically (``field`` names the path in an error) and close it;
    ``fmt=None``: the format of the path's suffix (PNG without one). ``footer``: (a line of
    small print along the bottom, the height kept free for it as a fraction of the figure), the
    figure then laid out tightly above it."""
    from chute.core.results import write_figure as write_atomically

    if footer is not None:
        add_footer(fig, footer)
    if fmt is None:
        fmt = os.path.splitext(str(path))[1].lstrip(".").lower() or "png"
    write_atomically(fig, path, field, dpi=dpi, fmt=fmt)
