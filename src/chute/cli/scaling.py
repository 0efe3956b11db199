"""Fit Eqs. 11-13 (a_max, t_max vs R_p) over a sweep; compare with the paper.

Fit a_max/g = c R_p^e and t_max g/v0 = c' R_p^e' (log-log least squares) over a sweep of IPM
designs, derive v0 = c'' R_p^e'' a_max t_max (Eq. 13), and print the paper's published fits
beside them.

``chute scaling``: argparse -> :func:`chute.api.scaling` -> print/plot.
"""

from __future__ import annotations

import argparse
import sys

from chute.cli import common


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute scaling``."""
    from chute import api

    n, seed = common.api_default(api.scaling, "n"), common.api_default(api.scaling, "seed")
    p.add_argument(
        "--input", metavar="SWEEP", help="sweep file (.csv or .parquet from chute sweep)"
    )
    p.add_argument("--n", type=int, help=f"designs of the own sweep (default {n})")
    p.add_argument("--seed", type=int, help=f"seed of the own sweep (default {seed})")
    common.add_flag(
        p, "--all-peaks", "also use lanes whose peak is at the start or the end of slider descent"
    )
    p.add_argument("--json", action="store_true", help="print JSON to stdout")
    p.add_argument("--plot", metavar="FILE", help="draw Fig. 9 (log-log cloud and fits) to FILE")


NAMES = {
    "a_max": "a_max/g = c R_p^e (Eq. 11)",
    "t_max": "t_max g/v0 = c' R_p^e' (Eq. 12)",
    "ipm": "v0 = c'' R_p^e'' a t (Eq. 13)",
}


def run(args: argparse.Namespace) -> int:
    """Run ``chute scaling``."""
    import numpy as np

    from chute import api

    common.check_outputs(args, plot="plot")
    res = api.scaling(**common.api_kwargs(args, api.scaling))
    if args.plot:
        common.save_plot(res, args.plot)
    if args.json:
        common.print_json(res.to_dict())
        return 0
    fits, pub, source = res.fits, res.published, res.source
    w = sys.stdout.write
    w(
        f"IPM scaling laws from {fits.n} designs (R_p {fits.r_p_range[0]:.3g} .. "
        f"{fits.r_p_range[1]:.3g}); excluded: "
        + ", ".join(f"{k} {v}" for k, v in res.excluded.items())
        + "\n"
    )
    w(f"{'law':34s} {'coefficient':>22s} {'exponent':>24s} {'R^2':>7s} {'rms log10':>9s}   paper\n")
    for key, f in (("a_max", fits.a_max), ("t_max", fits.t_max), ("ipm", fits.ipm)):
        c_lo, c_hi = f.coefficient_ci95
        e_lo, e_hi = f.exponent_ci95
        w(
            f"{NAMES[key]:34s} {f.coefficient:7.4f} [{c_lo:6.4f},{c_hi:6.4f}] "
            f"{f.exponent:+8.4f} [{e_lo:+.4f},{e_hi:+.4f}] {f.r_squared:7.4f} {f.rms_log10:9.4f}"
            f"   {pub[key]['coefficient']:.3f} R_p^{pub[key]['exponent']:+.3f}\n"
        )
    v = fits.ipm(np.array([1e3, 1e4]))
    w(f"Eq. 13 at R_p = 1e3, 1e4: v0 = {v[0]:.3f}, {v[1]:.3f} x a_max t_max (paper: ~2.2)\n")
    if "solver" in source:
        w(
            f"sweep: {source['n_designs']} random designs, seed {source['seed']}, {source['solver']}\n"
        )
    return 0
