"""Plots of a FlySight opening: measured and model speed and deceleration, stages marked.

matplotlib is imported inside the functions (Agg backend), never when chute is imported.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from chute.flysight.jump import JumpAnalysis


def _stages(ax, j, t0: float) -> None:
    """Shade early pressurization and slider descent; mark deployment and the end of the opening."""
    f, op = j.fit, j.opening
    t_ls, t_sd = f.t_ls - t0, f.t_ls + f.t_ep - t0
    ax.axvspan(t_ls, t_sd, color="tab:orange", alpha=0.12, lw=0, label="early pressurization")
    ax.axvspan(
        t_sd,
        f.t_ls + f.history.t_end - t0,
        color="tab:green",
        alpha=0.10,
        lw=0,
        label="slider descent (model)",
    )
    ax.axvline(op.t_deploy - t0, color="k", ls=":", lw=1, label="deployment (detected)")
    ax.axvline(op.t_end - t0, color="tab:purple", ls="--", lw=1, label="end of opening (detected)")


#: What each opening-g basis is, in the plot's words (docs/flysight.md, "Opening g").
OPENING_G_BASIS = {
    "imu_lowpass_0.25s": "IMU |f| 0.25 s mean peak",
    "imu_raw_main_peak": "raw IMU main peak",
    "gnss_specific_force": "GNSS |dV/dt - g| peak",
}


def _mark_opening_g(ax, j: JumpAnalysis, t0: float) -> None:
    """Mark and label the jump's one opening g (``j.opening_g``, an
    :class:`~chute.flysight.jump.OpeningG`) and the model's on its basis."""
    og = getattr(j, "opening_g", None)
    if og is None or not np.isfinite(og.g) or not np.isfinite(og.utc_s):
        return
    what = OPENING_G_BASIS.get(og.basis, og.basis)
    x = og.utc_s - t0
    ax.plot(
        [x], [og.g], marker="v", ms=9, color="tab:purple", ls="none",
        label=f"opening g {og.g:.2f} g ({what}; model {og.model_g:.2f} g)",
    )  # fmt: skip
    ax.annotate(
        f"opening g {og.g:.2f} g", (x, og.g), xytext=(6, 6), textcoords="offset points",
        fontsize=8, color="tab:purple",
    )  # fmt: skip


def plot_jump(j: JumpAnalysis, axes=None, attribution: str | None = None):
    """Speed (top) and specific force |f| (bottom) of one jump: model vs IMU vs GNSS.

    Parameters
    ----------
    j : chute.flysight.jump.JumpAnalysis  The analysed jump (its curves from ``j.series()``).
    axes : sequence of 2 matplotlib Axes, optional  Where to draw; a new figure if None.
    attribution : str, optional  Why this opening g, in words
        (:class:`chute.flysight.attribution.Attribution`'s ``text``): the specific-force
        panel's title, above the data.

    Returns
    -------
    The two Axes. Times are seconds since the detected deployment [s]; speeds [m/s];
    specific force [g] (1 g in steady fall or flight).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if axes is None:
        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7.5, 6.5), constrained_layout=True)
    ax_v, ax_a = axes
    sr = j.series()
    if ax_v is not None:
        _speed_panel(ax_v, j, sr)
    if ax_a is not None:
        _force_panel(ax_a, j, sr)
        if attribution:
            _attribution_title(ax_a, attribution)
    return ax_v, ax_a


def _attribution_title(ax, text: str) -> None:
    """The attribution's line as the panel's title (wrapped; outside the data)."""
    import textwrap

    ax.set_title("\n".join(textwrap.wrap(f"why this opening g: {text}", 110)), fontsize=7.5)


def _speed_panel(ax_v, j: JumpAnalysis, sr: dict) -> None:
    """The GNSS speeds and the fitted model's [m/s] of one jump, since deployment."""
    op, f, tr = j.opening, j.fit, j.track
    t0, sel, t, v, tm, vm = sr["t0"], sr["sel"], sr["t"], sr["v"], sr["tm"], sr["v_model"]
    ax_v.plot(t - t0, v, "o", ms=3, color="tab:blue", label=f"GNSS {op.speed_kind} speed")
    ax_v.plot(t - t0, tr.vel_d[sel], ".", ms=2, color="0.6", label="GNSS velD")
    ax_v.plot(
        t - t0,
        tr.horizontal_speed[sel],
        ".",
        ms=2,
        color="tab:olive",
        label="GNSS horizontal speed",
    )
    ax_v.plot(tm - t0, vm, "-", color="tab:red", lw=1.5, label=f"{f.model} model (fitted)")
    _stages(ax_v, j, t0)
    k_txt = "fixed" if f.k_fixed else f"+/- {f.k_sd:.2g}"
    ax_v.set_title(
        f"{tr.path.split('/')[-1]}: t_ep {f.t_ep:.2f} s, v0 {f.v0:.1f} m/s, K {f.k:.3g} ({k_txt})",
        fontsize=9,
    )
    ax_v.set_ylabel("speed [m/s]")
    ax_v.legend(fontsize=7, loc="upper right")


def _force_panel(ax_a, j: JumpAnalysis, sr: dict) -> None:
    """The specific force |f| [g] of one jump: GNSS, IMU and the model, since deployment."""
    op, f = j.opening, j.fit
    t0, t, tm = sr["t0"], sr["t"], sr["tm"]
    f_gnss = sr["f_gnss"]
    ax_a.plot(t - t0, f_gnss, "o-", ms=3, lw=0.8, color="tab:blue", label="GNSS |dV/dt - g|")
    if j.imu is not None:
        ti = sr["imu_t"] - t0
        ax_a.plot(ti, sr["imu_f"], "-", color="0.6", lw=0.6, label="IMU |f| (raw)")
        ax_a.plot(
            ti, sr["imu_f_mean"], "-", color="k", lw=1,
            label=f"IMU |f|, mean over +/- {op.half_width:g} s",
        )  # fmt: skip
    ax_a.plot(tm - t0, sr["f_model"], "-", color="tab:red", lw=1.5, label=f"{f.model} model |f|")
    _mark_opening_g(ax_a, j, t0)
    _stages(ax_a, j, t0)
    ax_a.axhline(1.0, color="0.8", lw=0.8)
    ax_a.set_xlabel("time since deployment [s]")
    ax_a.set_ylabel("specific force |f| [g]")
    ax_a.legend(fontsize=7, loc="upper right")


def plot_jumps(jumps, attributions=None):
    """One row of (speed, deceleration) per jump; returns the Figure. ``attributions``: one
    text (or None) a jump, as :func:`plot_jump`'s ``attribution``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(jumps)
    fig, axes = plt.subplots(n, 2, figsize=(13, 3.6 * n), squeeze=False, constrained_layout=True)
    texts = list(attributions) if attributions is not None else [None] * n
    for j, row, text in zip(jumps, axes, texts, strict=True):
        plot_jump(j, row, text)
        row[1].set_xlabel("time since deployment [s]")
    return fig
