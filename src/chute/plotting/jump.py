"""Model vs measured deceleration of one jump, in the style of the paper's Figs. 5-8."""

from __future__ import annotations

import math
import os


def _axes(ax):
    if ax is None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(7, 4))
        return ax
    from chute.core.results import one_axes

    return one_axes(ax)  # one Axes, or an InputError naming ax


def plot_jump(
    comparison, ax=None, title: str | None = None, show_raw: bool = True, speed_unit: str = "m/s"
):
    """Payload deceleration in g vs time since the snatch peak: data, its trend and the model.

    The slider-descent stage of the model (start to Sigma_f) is shaded; the early-pressurization
    part of the model is dashed. Returns the Axes.

    Parameters
    ----------
    comparison : JumpComparison  From :func:`chute.riser.fit.compare` / ``predict_jump``.
    ax : matplotlib Axes, optional  Where to draw (a new figure if None).
    title : str, optional  Axes title (default: file name, good match or not).
    show_raw : bool  Draw the raw data (thin grey) besides the 2.5 Hz trend.
    speed_unit : str  Unit of the v0 in the default title (e.g. ``"ft/s"``; default m/s).
    """
    import numpy as np

    ax = _axes(ax)
    c, m = comparison, comparison.metrics
    t0 = c.t_snatch_s
    t = c.t - t0
    keep = (t >= -0.3) & (t <= c.window[1] - t0 + 0.5)
    if show_raw:
        ax.plot(t[keep], c.a_g_data[keep], color="0.65", lw=0.5, label="data (raw)")
    ax.plot(t[keep], c.a_g_trend[keep], color="C0", lw=1.5, label="data (2.5 Hz trend)")
    sd0 = c.t_sd_start_s - t0
    sd1 = sd0 + c.solution.t_f_s
    model = np.where(keep, c.a_g_model, np.nan)
    ep = t < sd0
    ax.plot(t[ep], model[ep], color="C3", lw=1.2, ls="--", label="model, early pressurization")
    ax.plot(t[~ep], model[~ep], color="C3", lw=2.0, label=f"IPM, K = {c.k:.4g}")
    ax.axvspan(sd0, sd1, color="C3", alpha=0.08, label="slider descent (model)")
    ax.axvline(0.0, color="k", lw=0.8, ls=":")
    ax.plot([c.solution.t_max_s + sd0], [m.a_max_g_model], "v", color="C3")
    if math.isfinite(m.t_max_s_measured):
        ax.plot([m.t_max_s_measured + sd0], [m.a_max_g_measured], "^", color="C0")
    ax.set_xlabel("time since snatch peak [s]")
    ax.set_ylabel("payload deceleration [g]")
    verdict = "good match" if m.good_match else "no match"
    v0 = _speed(c.v0_m_s, speed_unit)
    ax.set_title(title or f"{c.file}: v0 {v0:.1f} {speed_unit}, {verdict}", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    return ax


def _speed(v_m_s: float, unit: str) -> float:
    """A speed [m/s] in ``unit``."""
    if unit == "m/s":
        return v_m_s
    from chute.units import from_si

    return from_si(v_m_s, "speed", unit)


def jump_figure(comparisons, speed_unit: str = "m/s"):
    """One panel per jump (reference first); returns the Figure.

    Parameters
    ----------
    comparisons : list of JumpComparison
    speed_unit : str  Unit of the v0 in the titles (e.g. ``"ft/s"``; default m/s).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(comparisons)
    cols = 1 if n == 1 else 2
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(7 * cols, 3.8 * rows), squeeze=False)
    for i, c in enumerate(comparisons):
        title = None
        if i == 0 and n > 1:
            v0 = _speed(c.v0_m_s, speed_unit)
            title = f"reference {c.file}: K = {c.k:.4g} fitted, v0 {v0:.1f} {speed_unit}"
        plot_jump(c, axes[i // cols][i % cols], title=title, speed_unit=speed_unit)
    for j in range(n, rows * cols):
        axes[j // cols][j % cols].set_visible(False)
    fig.tight_layout()
    return fig


def save_jump_plots(
    comparisons, path: str | os.PathLike, field: str = "plot", speed_unit: str = "m/s"
) -> None:
    """:func:`jump_figure`, written atomically as PNG (or any matplotlib format).

    Parameters
    ----------
    comparisons : list of JumpComparison
    path : path-like  Output image; the format follows the suffix (default PNG).
    field : str  Name of the output in error messages.
    speed_unit : str  Unit of the v0 in the titles (default m/s).
    """
    from chute.plotting.figure import write_figure

    write_figure(jump_figure(comparisons, speed_unit), path, field, dpi=110, fmt=None)
