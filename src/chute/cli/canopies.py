"""``chute canopies``: argparse -> :func:`chute.api.canopies` -> print."""

from __future__ import annotations

import argparse

from chute.cli.common import print_json
from chute.units import from_si


def register(sub: argparse._SubParsersAction) -> None:
    """Add the canopies subcommand."""
    c = sub.add_parser("canopies", help="list the canopy catalog (the paper's Table 1)")
    c.add_argument("--json", action="store_true", help="print the catalog as JSON (SI units)")
    c.set_defaults(func=run_canopies)


def run_canopies(args: argparse.Namespace) -> int:
    """Run ``chute canopies``."""
    from chute import api

    result = api.canopies()
    cat = result.canopies
    if args.json:
        print_json(result.to_dict())
        return 0
    print(
        f"{'canopy':<14}{'cells':>6}{'S [ft^2]':>10}{'Sigma0 [ft^2]':>15}{'Sigma_f [ft^2]':>16}"
        f"{'K':>8}  manufacturer; modifications"
    )
    for c in cat:
        print(
            f"{c.name:<14}{c.cells:>6}{from_si(c.area_m2, 'area', 'ft^2'):>10.0f}{from_si(c.sigma0_m2, 'area', 'ft^2'):>15.1f}"
            f"{from_si(c.sigma_f_m2, 'area', 'ft^2'):>16.1f}{c.k:>8.4f}  {c.manufacturer}; {c.modifications}"
        )
    print(
        "Values from the paper's Table 1 and text; Sigma0 and K partly assumed: "
        "'chute canopies --json' gives each value's provenance."
    )
    return 0
