"""Universal map lookup: A_max, tau_max, tau_f from (R_p, Z0, Sigma_f/Sigma0).

Interpolate the packaged universal map of the dimensionless IPM (new relative to the paper):
a_max/g, t_max g/v0 and t_f g/v0 as functions of R_p, Z0 = (v0/v_T)^2 and Sigma_f/Sigma0.

``chute universal``: argparse -> :func:`chute.api.universal` -> print.
"""

from __future__ import annotations

import argparse
import sys

from chute.cli import common


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute universal``."""
    p.add_argument("--r-p", required=True, help="R_p (one value or a comma list)")
    p.add_argument("--z0", required=True, help="Z0 (one value or a comma list)")
    p.add_argument("--sigma-ratio", required=True, help="Sigma_f/Sigma0 (value or comma list)")
    common.add_flag(p, "--check", "also solve directly and report the error")
    p.add_argument("--json", action="store_true", help="print JSON to stdout")


def run(args: argparse.Namespace) -> int:
    """Run ``chute universal``."""
    from chute import api
    from chute.errors import InputError

    try:
        table = api.universal(**common.api_kwargs(args, api.universal))
    except InputError as exc:  # a message naming the other inputs names their options
        raise common.respelled(exc, ("r_p", "z0", "sigma_ratio"), "universal") from None
    if args.json:
        common.print_json(table)
        return 0
    for row in table.to_dict()["rows"]:
        sys.stdout.write(
            f"R_p {row['r_p']:.5g}  Z0 {row['z0']:.5g}  Sigma_f/Sigma0 {row['sigma_ratio']:.5g}: "
            f"a_max/g {row['a_max_g']:.8g}  t_max g/v0 {row['tau_max']:.8g}  t_f g/v0 "
            f"{row['tau_f']:.8g}  ({row['a_max_location']})\n"
        )
        if "direct" in row:
            dd = row["direct"]
            sys.stdout.write(
                f"  direct solve: {dd['a_max_g']:.8g}  {dd['tau_max']:.8g}  "
                f"{dd['tau_f']:.8g}  ({dd['a_max_location']})\n"
            )
    return 0
