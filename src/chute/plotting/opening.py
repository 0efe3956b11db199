"""Plots of a whole-opening solve: every stage on one figure, stage boundaries marked."""

from __future__ import annotations

import os

from chute.plotting.figure import titled_panels, write_figure
from chute.plotting.timeseries import _axes

_COLORS = ("#f2d7d5", "#d6eaf8", "#d5f5e3", "#fcf3cf")


def _finish(ax, ylabel: str, xlabel: str = "time since line stretch [s]"):
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize="x-small")
    return ax


def mark_stages(solution, ax, t_offset: float = 0.0):
    """Shade each stage, draw its boundaries and name it along the top. Returns the Axes.

    ``t_offset`` [s] is added to the model's times (e.g. the record time of line stretch).
    """
    for i, st0 in enumerate(solution.stages):
        st = _shifted(st0, t_offset)
        if st.t_end > st.t_start:
            ax.axvspan(st.t_start, st.t_end, color=_COLORS[i % 4], alpha=0.6, lw=0)
            ax.text(
                0.5 * (st.t_start + st.t_end),
                1.0,
                st.name.replace("_", " "),
                transform=ax.get_xaxis_transform(),
                ha="center",
                va="bottom",
                fontsize="x-small",
                rotation=0 if st.t_end - st.t_start > 0.6 else 30,
            )
        ax.axvline(st.t_start, color="0.3", lw=0.8, ls="--")
    ax.axvline(solution.stages[-1].t_end + t_offset, color="0.3", lw=0.8, ls="--")
    return ax


def _shifted(stage, dt: float):
    import dataclasses

    return dataclasses.replace(stage, t_start=stage.t_start + dt, t_end=stage.t_end + dt)


def _stage_curves(solution, ax, curves, **kw):
    """Stages marked, then each ``(attribute, label, style)`` of ``curves`` of the solution vs
    time (``style`` and ``kw``: matplotlib keywords). Returns the Axes."""
    ax = _axes(ax)
    mark_stages(solution, ax)
    for name, label, style in curves:
        ax.plot(solution.t, getattr(solution, name), label=label, **style, **kw)
    return ax


def plot_opening_loads(solution, ax=None, **kw):
    """Payload specific force |f| (IMU) and deceleration in g vs time, stages marked.

    Parameters
    ----------
    solution : OpeningSolution  The solve.
    ax : matplotlib Axes, optional  Where to draw (a new figure if None).
    Returns the Axes.
    """
    s = solution
    curves = (
        ("imu_g", "payload specific force |f| (IMU)", {}),
        ("decel_g", "payload deceleration", {"lw": 1.0}),
    )
    ax = _stage_curves(s, ax, curves, **kw)
    for st in s.stages:
        if st.peak_g == st.peak_g:
            ax.plot([st.t_peak], [st.peak_g], "kv", ms=4)
    ax.plot([s.t_max], [s.a_max_g], "ro", ms=5, label=f"a_max {s.a_max_g:.2f} g ({s.a_max_stage})")
    return _finish(ax, "[g]")


def plot_opening_speeds(solution, ax=None, **kw):
    """Payload and canopy speeds and the payload's vertical speed vs time, stages marked."""
    curves = [("speed_p", "payload speed", {}), ("w_p", "payload vertical speed", {})]
    if not solution.rigid:
        curves.append(("speed_c", "canopy airspeed", {"lw": 0.8}))
    return _finish(_stage_curves(solution, ax, curves, **kw), "speed [m/s]")


def plot_opening_areas(solution, ax=None, **kw):
    """Drag-area state Sigma and the drag area acting (Sigma_D) vs time, stages marked."""
    curves = (
        ("sigma", "Sigma (spreading, Eq. 6)", {}),
        ("sigma_drag", "drag area acting", {"ls": "--"}),
    )
    return _finish(_stage_curves(solution, ax, curves, **kw), "drag area [m^2]")


def opening_figure(solution, title: str = ""):
    """Loads, speeds and drag areas on one figure (stages marked), the inputs in a footer: the
    Figure of ``chute simulate --model sequence --plot``."""
    panels = (plot_opening_loads, plot_opening_speeds, plot_opening_areas)
    p = solution.params
    lines = "rigid lines" if solution.rigid else f"k_l {p.line_stiffness:.4g} N/m"
    footer = (
        f"m_p {p.m_p:.1f} kg, m_c {p.m_c:.2f} kg, rho {p.density:.4f} kg/m^3, v_ff {p.v_ff:.2f} "
        f"m/s, t_ep {p.t_ep:.3g} s, K {p.k:.4g}, Sigma0 {p.sigma0:.3g}, Sigma_f {p.sigma_f:.3g} "
        f"m^2, {lines}, zeta {p.line_damping:.3g}"
    )
    title = title or "whole opening"
    return titled_panels(solution, panels, figsize=(8, 9), title=title, footer=footer, pad=14)


def save_opening_figure(
    solution, path: str | os.PathLike, title: str = "", field: str = "plot"
) -> None:
    """:func:`opening_figure`, written atomically as PNG."""
    write_figure(opening_figure(solution, title), path, field)


def plot_sequence_fit(fit, ax=None):
    """Measured and fitted riser force vs record time, the model's stages marked. Returns Axes."""
    ax = _axes(ax)
    t0 = fit.t_line_stretch
    mark_stages(fit.solution, ax, t_offset=t0)
    ax.plot(fit.t, fit.force_data, lw=0.6, color="0.4", label="measured riser force")
    ax.plot(fit.t, fit.force_model, color="C3", label=f"sequence model, K {fit.k:.4g}")
    return _finish(ax, "riser force [N]", "record time [s]")


def sequence_fit_figure(fit):
    """The sequence fit on one figure, titled: the Figure of ``chute fit --model sequence
    --plot``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    plot_sequence_fit(fit, ax)
    ax.set_title(f"{fit.file}: whole-opening fit", fontsize="medium", pad=14)
    fig.tight_layout()
    return fig


def save_sequence_fit_figure(fit, path: str | os.PathLike, field: str = "plot") -> None:
    """:func:`sequence_fit_figure`, written atomically as PNG."""
    write_figure(sequence_fit_figure(fit), path, field)
