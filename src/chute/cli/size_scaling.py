"""Size scaling of a_max, t_max (Eqs. 14-20, Fig. 10): power laws and simulation.

Chute 2 = chute 1 with all lengths x sigma (Sigma0, Sigma_f ~ sigma^2, t_ep ~ sigma, K ~
sigma^3; v0 from Eq. 8, or v0 = v_ff for instant openings), by the paper's power laws (Eqs.
15-18) and by full IPM simulation. Chute 1 defaults to the catalog's Sabre 150 reference
deployment.

``chute size-scaling``: argparse -> :func:`chute.api.size_scaling` -> print/plot.
"""

from __future__ import annotations

import argparse
import sys

from chute.cli import common


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute size-scaling``."""
    from chute import api

    sigma = common.api_default(api.size_scaling, "scale")
    p.add_argument(
        "--sigma",
        dest="scale",
        metavar="SIGMA",
        help=f"scale factor(s): one value or a comma list (default {sigma}, Sabre 120/150)",
    )
    p.add_argument("--opening", choices=("nominal", "instant", "both"))
    p.add_argument("--json", action="store_true", help="print JSON to stdout")
    p.add_argument("--plot", metavar="FILE", help="draw Fig. 10 (a_max ratio vs sigma) to FILE")
    common.add_scenario_options(p, include_v0=False)


def _print_warnings(warnings) -> None:
    """The warnings on stderr, the scale factor (``scale``) spelled ``--sigma`` in the envelope's
    texts."""
    for text in warnings:
        if text.startswith("scale "):
            text = "--sigma " + text.removeprefix("scale ")
        head, sep, rest = text.partition(": scale ")
        if sep:
            text = f"{head}: --sigma {rest}"
        common.print_warnings([text], "size-scaling")


def run(args: argparse.Namespace) -> int:
    """Run ``chute size-scaling``."""
    from chute import api

    common.check_outputs(args, plot="plot")
    res = api.size_scaling(**common.api_kwargs(args, api.size_scaling))
    _print_warnings(res.warnings)
    if args.plot:
        common.save_plot(res, args.plot)
    if args.json:
        common.print_json(res)
        return 0
    ref = res.reference
    w = sys.stdout.write
    w(
        f"chute 1: v0 = {ref.v0():.4g} m/s (Eq. 8; v_ff = {ref.v_ff:.4g} m/s, t_ep = "
        f"{ref.t_ep:.4g} s), K = {ref.k:.4g}, Sigma0 = {ref.sigma0:.4g} m^2\n"
    )
    w(
        f"{'sigma':>6s} {'opening':8s} {'method':11s} {'v0 ratio':>9s} {'a_max ratio':>12s} "
        f"{'t_max ratio':>12s} {'a_max [g]':>10s} {'t_max [s]':>10s}  peak\n"
    )
    for p in res.points:
        w(
            f"{p.scale:6.3f} {p.opening:8s} {p.method:11s} {p.v0_ratio:9.4f} {p.a_max_ratio:12.4f} "
            f"{p.t_max_ratio:12.4f} {p.a_max_g:10.4f} {p.t_max_s:10.4f}  {p.a_max_location}\n"
        )
    return 0
