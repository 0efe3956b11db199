"""Figures of the scaling studies: Fig. 9 (the cloud of designs and the fits), Fig. 10 (size
scaling), and the universal-map figure (how far the R_p-only laws are from the exact solution).

Every function takes an optional matplotlib Axes (or a pair) and returns it. matplotlib is
imported inside the functions, with the Agg backend, never at import of chute.
"""

from __future__ import annotations

import numpy as np


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _axes(ax, ncols: int = 1, figsize=(6.0, 4.5)):
    if ax is not None:
        if ncols == 1:  # one Axes, or an InputError naming ax
            from chute.core.results import one_axes

            return one_axes(ax)
        return ax
    plt = _plt()
    _, axs = plt.subplots(1, ncols, figsize=figsize, constrained_layout=True)
    return axs


#: the panels of Fig. 9 (:func:`plot_fig9`), main first
FIG9_PANELS = ("a_max", "t_max")


def plot_fig9(r_p, a_max_g, tau_max, fits=None, published=True, axes=None):
    """Fig. 9: a_max/g and t_max g/v0 vs R_p (log-log) with the fitted and published laws.

    Parameters
    ----------
    r_p, a_max_g, tau_max : arrays  R_p [-], a_max/g [-], t_max g/v0 [-] of the designs.
    fits : chute.studies.scaling.fit.ScalingFits, optional  Fitted laws to draw.
    published : bool  Also draw the paper's Eqs. 11-12 (dashed).
    axes : Axes or pair of Axes, optional  Where to draw: two Axes (a_max, t_max), or one Axes
        (the a_max panel only); default a new figure of both.

    Returns
    -------
    pair of Axes (one Axes when one was given)
    """
    from chute.core.results import panel_axes
    from chute.core.scaling import EQ11_A_MAX, EQ12_T_MAX

    axs, drawn = panel_axes(axes, FIG9_PANELS, figsize=(10.0, 4.2))
    r_p = np.asarray(r_p, dtype=float)
    xs = np.geomspace(r_p.min(), r_p.max(), 100)
    panels = (
        (axs[0], a_max_g, "$a_{max}/g$", EQ11_A_MAX, None if fits is None else fits.a_max),
        (axs[1], tau_max, "$t_{max}\\,g/v_0$", EQ12_T_MAX, None if fits is None else fits.t_max),
    )
    for ax, y, label, law, fit in panels:
        if ax is None:
            continue
        ax.loglog(
            r_p, y, ".", ms=2.5, color="0.45", alpha=0.6, label=f"IPM designs (n = {r_p.size})"
        )
        if fit is not None:
            ax.loglog(
                xs,
                fit(xs),
                "-",
                color="C3",
                lw=1.8,
                label=f"fit: {fit.coefficient:.3f} $R_p^{{{fit.exponent:.3f}}}$",
            )
        if published:
            ax.loglog(
                xs,
                law(xs),
                "--",
                color="C0",
                lw=1.4,
                label=f"paper {law.equation}: {law.coefficient:.3f} $R_p^{{{law.exponent:.3f}}}$",
            )
        ax.set_xlabel("$R_p = \\rho K v_0^6 / (2 W g^2)$")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    axs[0].set_title("Maximum deceleration (Eq. 11)")
    if axs[1] is not None:
        axs[1].set_title("Time of maximum deceleration (Eq. 12)")
    return drawn


def plot_fig10(points, large_sigma=None, ax=None, quantity: str = "a_max_ratio"):
    """Fig. 10: peak-deceleration ratio vs length scale sigma, nominal vs instant openings.

    Parameters
    ----------
    points : list of chute.studies.scaling.size.SizeScalingPoint
    large_sigma : dict, optional  :func:`chute.studies.scaling.size.large_sigma_limit` output.
    ax : Axes, optional
    quantity : str  ``"a_max_ratio"`` (Fig. 10) or ``"t_max_ratio"`` / ``"v0_ratio"``.

    Returns
    -------
    Axes
    """
    ax = _axes(ax)
    styles = {
        ("nominal", "power_law"): ("-", "C0", "nominal, power law (Eqs. 15-16)"),
        ("nominal", "simulation"): ("o", "C0", "nominal, IPM simulation"),
        ("instant", "power_law"): ("-", "C3", "instant, power law (Eqs. 17-18)"),
        ("instant", "simulation"): ("s", "C3", "instant, IPM simulation"),
    }
    for (opening, method), (style, color, label) in styles.items():
        sel = [p for p in points if p.opening == opening and p.method == method]
        if not sel:
            continue
        s = np.array([p.scale for p in sel])
        y = np.array([getattr(p, quantity) for p in sel])
        order = np.argsort(s)
        if style in ("o", "s"):
            loc = np.array([p.a_max_location for p in sel])
            inner = loc != "start"
            ax.plot(s[inner], y[inner], style, color=color, label=label, ms=4, mfc="none")
            if (~inner).any():
                ax.plot(
                    s[~inner],
                    y[~inner],
                    style,
                    color=color,
                    ms=4,
                    label=f"{opening}, simulation: peak at start of slider descent",
                )
        else:
            ax.plot(s[order], y[order], style, color=color, label=label, lw=1.8)
    if large_sigma is not None and quantity in large_sigma:
        ax.plot(
            large_sigma["sigma"],
            large_sigma[quantity],
            ":",
            color="k",
            lw=1.2,
            label="large-$\\sigma$ limit (Eqs. 19-20)",
        )
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.axvline(1.0, color="0.6", lw=0.8)
    names = {
        "a_max_ratio": "$a_{max}^{chute 2} / a_{max}^{chute 1}$",
        "t_max_ratio": "$t_{max}^{chute 2} / t_{max}^{chute 1}$",
        "v0_ratio": "$v_0^{chute 2} / v_0^{chute 1}$",
    }
    ax.set_xlabel("length scale factor $\\sigma$")
    ax.set_ylabel(names.get(quantity, quantity))
    ax.set_title("Size scaling around the Sabre 150 reference (Fig. 10)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    return ax


def plot_universal_error(
    r_p, z0, rel_error, ax=None, title: str = "", levels=None, limit: float | None = None
):
    """Map of the relative error of an R_p-only law vs the exact solution over (R_p, Z0).

    Parameters
    ----------
    r_p : 1-D array  R_p grid [-] (log axis).
    z0 : 1-D array  Z0 grid [-] (log axis).
    rel_error : 2-D array, shape (len(z0), len(r_p))  law / exact - 1 [-].
    ax : Axes, optional
    title : str  Panel title.
    levels : list of float, optional  Contour levels [%].
    limit : float, optional  Colour scale limit [%] (default: the largest |error|).

    Returns
    -------
    Axes
    """
    plt = _plt()
    ax = _axes(ax)
    from matplotlib.colors import TwoSlopeNorm

    pct = 100.0 * np.asarray(rel_error)
    lim = limit if limit is not None else max(float(np.nanmax(np.abs(pct))), 1e-3)
    mesh = ax.pcolormesh(
        r_p, z0, pct, cmap="RdBu_r", norm=TwoSlopeNorm(0.0, -lim, lim), shading="auto"
    )
    lv = levels if levels is not None else [-50, -20, -10, -5, 5, 10, 20, 50]
    cs = ax.contour(
        r_p, z0, pct, levels=[v for v in lv if -lim < v < lim], colors="k", linewidths=0.6
    )
    ax.clabel(cs, fmt="%g%%", fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("$R_p$")
    ax.set_ylabel("$Z_0 = (v_0 / v_T)^2$")
    ax.set_title(title, fontsize=9)
    plt.colorbar(mesh, ax=ax, label="law / exact - 1 [%]", extend="both" if limit else "neither")
    return ax


def save(fig_or_ax, path, field: str = "plot") -> None:
    """Save the figure of an Axes (or array of Axes) atomically to ``path`` (PNG, PDF, SVG...)."""
    from chute.plotting.figure import write_figure

    ax = np.ravel(fig_or_ax)[0] if isinstance(fig_or_ax, (list, tuple, np.ndarray)) else fig_or_ax
    fig = ax.figure if hasattr(ax, "figure") else fig_or_ax
    _plt()
    write_figure(fig, path, field, dpi=130, fmt=None)
