"""Plots of one IPM slider-descent solve, in the style of the paper's Figs. 5-8."""

from __future__ import annotations

import os


def _axes(ax):
    if ax is None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
        return ax
    from chute.core.results import one_axes

    return one_axes(ax)  # one Axes, or an InputError naming ax


def plot_deceleration(solution, ax=None, t_offset: float = 0.0, label: str = "IPM", **kw):
    """Deceleration in g vs time, with the peak marked. Returns the Axes.

    Parameters
    ----------
    solution : IPMSolution  The solve.
    ax : matplotlib Axes, optional  Where to draw (a new figure if None).
    t_offset : float  Added to the model's time axis [s] (e.g. t_ep to align with a record).
    """
    ax = _axes(ax)
    s = solution
    ax.plot(s.t + t_offset, s.a_g, label=label, **kw)
    ax.plot(
        [s.t_max_s + t_offset],
        [s.a_max_g],
        "o",
        color=ax.lines[-1].get_color(),
        label=f"a_max {s.a_max_g:.2f} g at {s.t_max_s:.3f} s",
    )
    ax.set_xlabel("time since start of slider descent [s]" if t_offset == 0 else "time [s]")
    ax.set_ylabel("payload deceleration [g]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return ax


def plot_speed(solution, ax=None, unit: str = "m/s", **kw):
    """Descent speed vs time (m/s or ft/s). Returns the Axes."""
    return _history(ax, solution, "v", "speed", unit, f"descent speed [{unit}]", **kw)


def plot_drag_area(solution, ax=None, unit: str = "m^2", **kw):
    """Drag area Sigma = C_D S vs time (m^2 or ft^2). Returns the Axes."""
    return _history(ax, solution, "sigma", "area", unit, f"drag area Sigma [{unit}]", **kw)


def _history(ax, solution, name: str, kind: str, unit: str, ylabel: str, **kw):
    """The series ``name`` of a solve (a quantity of ``kind``) in ``unit`` vs time."""
    from chute.units import from_si

    ax = _axes(ax)
    ax.plot(solution.t, from_si(getattr(solution, name), kind, unit), **kw)
    ax.set_xlabel("time since start of slider descent [s]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    return ax


def solution_figure(solution, title: str = ""):
    """Three stacked panels, a(t) in g, v(t), Sigma(t), the inputs in a footer: the Figure of
    ``chute simulate --plot``."""
    from chute.plotting.figure import titled_panels

    panels = (plot_deceleration, plot_speed, plot_drag_area)
    p = solution.params
    footer = (
        f"W {p.weight:.0f} N, rho {p.density:.4f} kg/m^3, v0 {p.v0:.2f} m/s, "
        f"K {p.k:.4g}, Sigma0 {p.sigma0:.3g} m^2, Sigma_f {p.sigma_f:.3g} m^2, "
        f"R_p {solution.r_p:.4g}"
    )
    title = title or "IPM slider descent"
    return titled_panels(solution, panels, figsize=(7, 8), title=title, footer=footer)


def save_solution_figure(
    solution, path: str | os.PathLike, title: str = "", field: str = "plot"
) -> None:
    """:func:`solution_figure`, written atomically as PNG."""
    from chute.plotting.figure import write_figure

    write_figure(solution_figure(solution, title), path, field)
