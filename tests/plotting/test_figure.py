"""Tests of chute.plotting.figure.titled_panels, the stacked figure of ``chute simulate --plot``
and ``--model sequence --plot``.

References: matplotlib's own figure (its axes, title and text objects).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from chute.plotting.figure import titled_panels  # noqa: E402


def test_titled_panels_stacks_titles_and_foots():
    drawn = []

    def panel(solution, ax):
        drawn.append(solution)
        ax.plot([0, 1], [0, 1])
        ax.set_xlabel("t [s]")

    fig = titled_panels("sol", (panel, panel), figsize=(4, 5), title="T", footer="the inputs")
    axes = fig.get_axes()
    assert drawn == ["sol", "sol"] and len(axes) == 2
    assert axes[0].get_title() == "T" and axes[1].get_title() == ""
    assert [a.get_xlabel() for a in axes] == ["", "t [s]"]  # the time label on the bottom only
    assert [t.get_text() for t in fig.texts] == ["the inputs"]
    plt.close(fig)
