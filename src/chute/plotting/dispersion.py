"""Figures of a dispersion study: a_max histogram, exceedance curve with the limits marked,
Sobol' sensitivity bars. Each function takes an optional matplotlib Axes and returns it."""

from __future__ import annotations

import numpy as np

from chute.plotting.scaling import _axes


def plot_a_max_histogram(edges, counts, ax=None):
    """Histogram of a_max [g] from bin ``edges`` [g] and ``counts``."""
    ax = _axes(ax)
    ax.stairs(counts / max(1, counts.sum()) / np.diff(edges), edges, fill=True, alpha=0.6)
    ax.set_xlabel("a_max [g]")
    ax.set_ylabel("probability density [1/g]")
    ax.set_title("peak deceleration")
    return ax


def plot_exceedance(edges, counts, limits=(), ax=None):
    """P(a_max > a) against a [g] (log scale), with the exceedance limits as vertical lines.

    ``limits`` : iterable of dict  The ``exceedance`` entries (limit_g, p, ci_low, ci_high).
    """
    ax = _axes(ax)
    total = max(1, counts.sum())
    p = 1.0 - np.cumsum(counts) / total
    ax.step(edges[1:], np.where(p > 0, p, np.nan), where="post")
    for e in limits:
        ax.axvline(e["limit_g"], color="C3", ls="--", lw=1)
        ax.errorbar(
            [e["limit_g"]],
            [max(e["p"], 1e-12)],
            yerr=[[max(e["p"], 1e-12) - e["ci_low"]], [e["ci_high"] - e["p"]]],
            fmt="o",
            color="C3",
            capsize=3,
        )
        ax.annotate(
            f"{e['limit_g']:g} g: {e['p']:.3g}",
            (e["limit_g"], max(e["p"], 1e-12)),
            textcoords="offset points",
            xytext=(4, 6),
            fontsize=8,
        )
    ax.set_yscale("log")
    ax.set_xlabel("a [g]")
    ax.set_ylabel("P(a_max > a)")
    ax.set_title("exceedance")
    return ax


def plot_sensitivity(sensitivity: dict, ax=None):
    """Sobol' first-order and total indices per input (bars with 1.96 standard errors)."""
    ax = _axes(ax)
    names = list(sensitivity)
    x = np.arange(len(names))
    for off, key, label in ((-0.2, "first_order", "first order"), (0.2, "total", "total")):
        vals = [sensitivity[n][key] for n in names]
        err = [1.96 * sensitivity[n][key + "_se"] for n in names]
        ax.bar(x + off, vals, 0.4, yerr=err, capsize=3, label=label)
    ax.set_xticks(x, names)
    ax.set_ylabel("Sobol' index of a_max")
    ax.set_title("sensitivity")
    ax.legend()
    return ax


#: the panels of :func:`plot_dispersion`, main first
DISPERSION_PANELS = ("a_max histogram", "exceedance", "sensitivity")


def plot_dispersion(result, ax=None):
    """The three panels of a :class:`~chute.studies.dispersion.run.DispersionResult`: a_max
    histogram, exceedance with the limits, Sobol' indices.

    ``ax`` : Axes or sequence of three Axes, optional  Where to draw: three Axes
    (:data:`DISPERSION_PANELS`), or one Axes (the histogram only); default a new 15 x 4.5 in
    figure. Returns the three axes (the one Axes when one was given).
    """
    from chute.core.results import panel_axes

    axs, drawn = panel_axes(ax, DISPERSION_PANELS, figsize=(15, 4.5))
    hist = (result.values or {}).get("a_max_hist")
    if hist is not None:
        plot_a_max_histogram(*hist, ax=axs[0])
        if axs[1] is not None:
            plot_exceedance(*hist, limits=result.exceedance, ax=axs[1])
    if axs[2] is None:
        return drawn
    if result.sensitivity:
        plot_sensitivity(result.sensitivity, ax=axs[2])
    else:  # say why the panel is empty
        axs[2].set_axis_off()
        note = "Sobol' indices not computed\n(sensitivity_n 0, or no dispersed input)"
        axs[2].text(0.5, 0.5, note, ha="center", va="center", transform=axs[2].transAxes)
    axs[0].figure.suptitle(f"dispersion: {result.counts['ok']} samples, seed {result.spec.seed}")
    return drawn


def save_dispersion_figure(result, path, field: str = "plot") -> None:
    """Write :func:`plot_dispersion`'s figure to ``path`` (png, pdf or svg from the suffix;
    atomic write; ``field`` names the path in an error): the result's ``save``."""
    result.save(path, field=field)
