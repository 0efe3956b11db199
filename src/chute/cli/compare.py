"""IPM vs Pflanz, Knacke and power-law inflation; human-factors metrics.

Solve one scenario (the options of 'chute simulate') with the IPM and the classical methods
(Pflanz's X1, Knacke's C_x X1, the power-law drag-area growth with gravity), print a table, the
IPM's equivalent n_fill, C_x and j, and the human-factors metrics (peak g, time above 3/5 g,
onset rate, DRI, opening time, altitude loss). Sources and assumptions: docs/methods.md.

``chute compare``: the IPM beside Pflanz, Knacke and the power-law inflation, with the IPM's
equivalent classical constants and the human-factors metrics (issue 11).
"""

from __future__ import annotations

import argparse
from functools import partial

from chute.cli import common


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute compare``."""
    from chute import api

    default = partial(common.api_default, api.compare)  # the library's default of a keyword

    common.add_scenario_options(p)
    c = p.add_argument_group("classical methods")
    c.add_argument("--n-fill", metavar="X", help="canopy fill constant n (t_f = n D_0 / v_s)")
    c.add_argument("--j", metavar="X", help="drag-area growth exponent j (default 2 for ram-air)")
    c.add_argument("--c-x", metavar="X", help="opening-force coefficient C_x (default: table)")
    c.add_argument(
        "--canopy-type",
        metavar="NAME",
        help=f"Knacke table entry (default {default('canopy_type')!r} = the flat circular entry, "
        "an assumption)",
    )
    h = p.add_argument_group("human factors")
    h.add_argument(
        "--fill-fraction",
        metavar="F",
        help=f"opening ends when the drag area reaches F x Sigma_f (default "
        f"{default('fill_fraction'):g})",
    )
    h.add_argument(
        "--onset-filter",
        metavar="Q",
        help=f"onset-rate low-pass cutoff (default {default('onset_filter')})",
    )
    h.add_argument("--limit-opening-time", metavar="Q", help="your limit, e.g. '3 s'")
    h.add_argument("--limit-altitude-loss", metavar="Q", help="your limit, e.g. '300 ft'")
    m = p.add_argument_group("measured opening")
    src = m.add_mutually_exclusive_group()
    src.add_argument("--riser", metavar="FILE", help="riser-load CSV (as 'chute fit')")
    src.add_argument("--flysight", metavar="FILE", help="FlySight TRACK.CSV")
    m.add_argument("--sensor", metavar="FILE", help="FlySight 2 SENSOR.CSV with --flysight")
    m.add_argument("--payload-mass", metavar="Q", help="mass on the risers with --riser")
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    p.add_argument("--plot", metavar="FILE", help="write a PNG of a(t) overlaid")


def table_lines(c) -> list[str]:
    """The readable table of a :class:`chute.studies.compare.Comparison`."""
    lines = [
        f"{c.inputs.label}: IPM vs classical opening-load methods",
        f"{'method':<11}{'a_max [g]':>10}{'t_max [s]':>10}{'t_open [s]':>11}{'force [N]':>11}",
    ]
    rows = list(c.methods)
    for m in rows:
        lines.append(
            f"{m.name:<11}{m.a_max_g:>10.3f}{m.t_max_s:>10.4f}{m.opening_time_s:>11.4f}"
            f"{m.force_n:>11.0f}"
        )
    if c.measured is not None:
        mm = c.measured
        lines.append(
            f"{'measured':<11}{mm.a_max_g:>10.3f}{mm.t_max_s:>10.4f}{mm.opening_time_s:>11.4f}"
            f"{mm.force_n:>11.0f}  ({mm.source}; a_max: {mm.a_max_g_basis}; t_open from line "
            "stretch)"
        )
    ci, eq = c.classical, c.equivalent
    lines += [
        "(t_open: duration of the modelled inflation, start of slider descent to full drag area)",
        f"classical inputs: {ci['canopy_type']}, D_0 {ci['d0_m']:.3f} m, n {ci['n_fill']:g}, "
        f"C_x {ci['c_x']:g}, j {ci['j']:g}, t_f {ci['t_f_s']:.4f} s, A {ci['mass_ratio']:.4g}, "
        f"X1 {ci['x1']:.4g}",
        f"IPM-equivalent constants: n_fill {eq.n_fill:.4g}, C_x {eq.c_x:.4g}, j {eq.j:.4g} "
        f"(A {eq.mass_ratio:.4g}, X1 {eq.x1:.4g}; power law with them: a_max "
        f"{eq.power_law_a_max_g:.3f} g)",
    ]

    if not common.QUIET:
        lines += [f"note: {common.cli_text(n, 'compare')}" for n in eq.notes]
    lines.append("human factors (IPM opening" + (", measured" if c.measured else "") + ")")
    hs = [("IPM", c.human)] + ([("measured", c.measured.human)] if c.measured else [])
    for name, h in hs:
        ot = "n/a" if h.opening_time_s is None else f"{h.opening_time_s:.3f} s"
        al = "n/a" if h.altitude_loss_m is None else f"{h.altitude_loss_m:.1f} m"
        lines.append(
            f"  {name:<9}peak {h.peak_g:.3f} g, >3 g {h.time_above_3g_s:.3f} s, >5 g "
            f"{h.time_above_5g_s:.3f} s, onset {h.onset_rate_g_s:.3g} g/s "
            f"(raw {h.onset_rate_raw_g_s:.3g}), DRI {h.dri:.3g}, opening {ot}, altitude loss {al}"
        )
        for k, lim in h.limits_dict().items():
            verdict = {True: "within", False: "EXCEEDS", None: "unknown vs"}[lim["within"]]
            unit = "s" if k.endswith("_s") else "m"
            lines.append(f"    {k}: {verdict} your limit {lim['limit']:g} {unit}")
    return lines


def run(args: argparse.Namespace) -> int:
    """Run ``chute compare``: argparse -> :func:`chute.api.compare` -> print/write."""
    from chute import api

    c = api.compare(**common.api_kwargs(args, api.compare))
    common.print_warnings(c.inputs.warnings, "compare")
    if args.plot:
        common.save_plot(c, args.plot)
    if args.json:
        common.print_json(c.to_dict())
    else:
        print("\n".join(table_lines(c)))
    return 0
