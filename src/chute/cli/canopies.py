"""List the canopy catalog (the paper's Table 1).

List the canopy catalog: the paper's Table 1 with Sigma0, Sigma_f, K and t_ep, and beside each
canopy the a_max of its reference deployment (the paper's: W 205 lbf, rho 0.00211 slug/ft^3,
v_ff 176 ft/s) and the a_max the size laws predict by resizing the Sabre 150 to its area (Sigma0
x sigma^2, K x sigma^3, t_ep x sigma), with the reason for any difference. Resize any of them
with --canopy NAME --area Q.

``chute canopies``: argparse -> :func:`chute.api.canopies` -> print.
"""

from __future__ import annotations

import argparse

from chute.cli.common import print_json
from chute.units import from_si


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute canopies``."""
    p.add_argument("--json", action="store_true", help="print the catalog as JSON (SI units)")


def run(args: argparse.Namespace) -> int:
    """Run ``chute canopies``."""
    from chute import api

    result = api.canopies()
    cat = result.canopies
    if args.json:
        print_json(result)
        return 0
    checks = {c.name: c for c in result.checks}
    print(
        f"{'canopy':<14}{'cells':>6}{'S [ft^2]':>10}{'Sigma0 [ft^2]':>15}{'Sigma_f [ft^2]':>16}"
        f"{'K':>8}{'t_ep [s]':>10}{'a_max [g]':>11}{'size laws [g]':>15}  manufacturer; "
        "modifications"
    )
    for c in cat:
        ck = checks[c.name]
        t_ep = c.t_ep_s if c.t_ep_s is not None else result_t_ep()
        print(
            f"{c.name:<14}{c.cells:>6}{from_si(c.area_m2, 'area', 'ft^2'):>10.0f}"
            f"{from_si(c.sigma0_m2, 'area', 'ft^2'):>15.1f}"
            f"{from_si(c.sigma_f_m2, 'area', 'ft^2'):>16.1f}{c.k:>8.4f}{t_ep:>10.3f}"
            f"{ck.a_max_reference_g:>11.3f}{ck.a_max_size_laws_g:>15.3f}  {c.manufacturer}; "
            f"{c.modifications}"
        )
    print(
        "a_max: the canopy's reference deployment (W 205 lbf, rho 0.00211 slug/ft^3, v_ff "
        "176 ft/s); size laws: the Sabre 150 resized to its area (Sigma0 x sigma^2, K x "
        "sigma^3, t_ep x sigma)."
    )
    for ck in result.checks:
        if not ck.note.startswith(("follows", "the reference")):
            print(f"  {ck.name}: {ck.note}")
    print(
        "Values from the paper's Table 1 and text; Sigma0, K and t_ep partly assumed: "
        "'chute canopies --json' gives each value's provenance."
    )
    return 0


def result_t_ep() -> float:
    """The reference scenario's t_ep [s] (a canopy without its own)."""
    from chute.catalog import reference_scenario

    return reference_scenario().t_ep
