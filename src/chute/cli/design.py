"""The value of one design variable at which a target on a_max is just met.

Vary one variable over a range and find, by a monotonicity-checked scan and brentq, where a_max
(single scenario) or a percentile of it (under distributions) meets the target.

``chute design``: the value of one design variable at which a target on a_max is just met
(:func:`chute.api.design`).
"""

from __future__ import annotations

import argparse

from chute import api
from chute.cli.common import api_kwargs, print_json
from chute.cli.dispersion import add_study_options


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute design``."""
    from chute.studies.dispersion.design import VARIABLES

    add_study_options(p, api.design)
    p.add_argument("--vary", required=True, choices=list(VARIABLES))
    p.add_argument("--range", required=True, metavar="LO,HI", help="e.g. '150 ft/s,220 ft/s'")
    p.add_argument(
        "--target", required=True, metavar="T", help="'a_max <= 4 g' or 'p99(a_max) <= 4 g'"
    )
    p.add_argument(
        "--slider-mass-ref",
        metavar="Q",
        help="slider mass at which the scenario's K holds (with --vary slider_mass)",
    )
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bar of the evaluations on stderr (default: only on a terminal, with "
        "distributions)",
    )


def run(args: argparse.Namespace) -> int:
    """Run ``chute design``."""
    res = api.design(**api_kwargs(args, api.design))
    if args.json:
        print_json(res.to_dict())
    else:
        side = {"below": "at most", "above": "at least"}[res.feasible_side]
        note = " (the whole range meets the target)" if res.limited_by_range else ""
        print(
            f"{res.variable} {side} {res.value} meets {res.target.text!r}: {res.target.key} "
            f"{res.metric_g:.4f} g (residual {res.residual:.2g} g, {res.evaluations} "
            f"evaluations of {res.n} sample{'s' if res.n != 1 else ''} each, seed "
            f"{res.seed}){note}"
        )
    return 0
