"""Predict a_max, t_max at another rho K (Eqs. 21-22), by power law and simulation.

Given a_max and t_max of design 1 (measured: --a-max-g, --t-max; else simulated from the
scenario options), predict design 2 with another K and/or density at the same W and v0: by Eqs.
21-22, and exactly by solving both designs.

``chute k-scaling``: argparse -> :func:`chute.api.k_scaling` -> print.
"""

from __future__ import annotations

import argparse
import sys

from chute.cli import common


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute k-scaling``."""
    p.add_argument("--a-max-g", metavar="A", help="measured peak deceleration of design 1 [g]")
    p.add_argument(
        "--t-max", metavar="Q", help="measured time of the peak of design 1, e.g. '0.46 s'"
    )
    p.add_argument("--k2", metavar="K", help="K of design 2 (default: design 1's)")
    air = p.add_mutually_exclusive_group()
    air.add_argument("--density2", metavar="Q", help="air density of design 2")
    air.add_argument("--altitude2", metavar="Q", help="altitude of design 2 (ISA)")
    common.add_flag(p, "--no-simulation", "power law only")
    p.add_argument("--json", action="store_true", help="print JSON to stdout")
    common.add_scenario_options(p)


def run(args: argparse.Namespace) -> int:
    """Run ``chute k-scaling``."""
    from chute import api
    from chute.errors import InputError

    try:
        res = api.k_scaling(**common.api_kwargs(args, api.k_scaling))
    except InputError as exc:
        names = ("a_max_g", "t_max", "density2", "altitude2")
        raise common.respelled(exc, names, "k-scaling") from None
    common.print_warnings(res.warnings, "k-scaling", fields=("k2", "density2", "altitude2"))
    d = res.to_dict()
    if args.json:
        common.print_json(d)
        return 0
    r0 = res.results[0]
    a1, t1 = r0.a_max_1_g, r0.t_max_1_s
    rk1, rk2 = res.density1_kg_m3 * res.k1, res.density2_kg_m3 * res.k2
    w = sys.stdout.write
    w(
        f"design 1 ({res.design_1}): a_max = {a1:.4g} g, t_max = {t1:.4g} s; rho K: "
        f"{rk1:.4g} -> {rk2:.4g} kg/m^3 (x{rk2 / rk1:.4g})\n"
    )
    for r in res.results:
        w(
            f"  {r.method:11s} a_max = {r.a_max_2_g:.4g} g (x{r.a_max_ratio:.4f}), "
            f"t_max = {r.t_max_2_s:.4g} s (x{r.t_max_ratio:.4f})\n"
        )
    return 0
