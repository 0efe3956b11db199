"""Overlay of a(t) for the IPM, the classical methods and a measured opening (chute compare)."""

from __future__ import annotations

import os

from chute.plotting.timeseries import _axes


def plot_comparison(comparison, ax=None):
    """a(t) [g] of the IPM and the power law, the Pflanz and Knacke peaks as markers (they give
    no history), and the measured opening when present. Returns the Axes."""
    ax = _axes(ax)
    c = comparison
    styles = {"ipm": dict(color="C0", lw=2), "power_law": dict(color="C2", lw=1.5, ls="--")}
    if c.measured is not None:
        ax.plot(c.measured.t, c.measured.a_g, color="0.55", lw=0.8, label=c.measured.source)
    for m in c.methods:
        label = f"{m.name}: a_max {m.a_max_g:.2f} g at {m.t_max_s:.3f} s"
        if m.t is not None:
            ax.plot(m.t, m.a_g, label=label, **styles.get(m.name, {}))
            ax.plot([m.t_max_s], [m.a_max_g], "o", color=styles.get(m.name, {}).get("color"))
        else:
            marker, color = {"pflanz": ("s", "C3"), "knacke": ("^", "C1")}.get(m.name, ("x", "k"))
            ax.plot(
                [m.t_max_s], [m.a_max_g], marker, color=color, ms=8, label=label + " (peak only)"
            )
    i, sol = c.inputs, c.solution
    if i.v_ff is not None and i.t_ep:
        from chute.core.constants import G0
        from chute.methods.human import with_early_pressurization

        t, _, a, _, _ = with_early_pressurization(
            i.params, i.v_ff, i.t_ep, sol.t[:1], sol.v[:1], sol.a[:1], sol.sigma[:1]
        )
        ax.plot(t, a / G0, color="C0", lw=1, ls=":", label="early pressurization (Eq. 8, shared)")
        ax.axvline(0.0, color="0.7", lw=0.8)
    eq = c.equivalent
    ax.set_title(
        f"{c.inputs.label}: IPM vs classical methods; IPM-equivalent n {eq.n_fill:.3g}, "
        f"C_x {eq.c_x:.3g}, j {eq.j:.3g}",
        fontsize="small",
    )
    ax.set_xlabel("time since start of slider descent [s] (line stretch at -t_ep)")
    ax.set_ylabel("payload deceleration [g]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", loc="best")
    return ax


def comparison_figure(comparison):
    """:func:`plot_comparison` with the IPM's human-factors metrics in a footer: the Figure of
    ``chute compare --plot``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from chute.plotting.figure import add_footer

    fig, ax = plt.subplots(figsize=(8, 5))
    plot_comparison(comparison, ax)
    h = comparison.human
    footer = (
        f"IPM human factors: peak {h.peak_g:.2f} g, >3 g {h.time_above_3g_s:.3f} s, onset "
        f"{h.onset_rate_g_s:.3g} g/s ({h.onset_filter_hz:g} Hz low-pass), DRI {h.dri:.3g}, "
        f"opening {h.opening_time_s:.3g} s, altitude loss {h.altitude_loss_m:.3g} m"
    )
    return add_footer(fig, (footer, 0.03))


def save_comparison_figure(comparison, path: str | os.PathLike, field: str = "plot") -> None:
    """:func:`comparison_figure`, written atomically as PNG."""
    from chute.plotting.figure import write_figure

    write_figure(comparison_figure(comparison), path, field)
