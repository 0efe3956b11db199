"""Speed at the start of slider descent from early pressurization (Eq. 8).

v0 from the free-fall speed v_ff and the early-pressurization time t_ep under a constant drag
area Sigma0 (Eq. 8); prints v0 and the terminal speed v_T under Sigma0.

``chute v0``: argparse -> :func:`chute.api.v0` -> print.
"""

from __future__ import annotations

import argparse

from chute.cli.common import api_kwargs, print_json, print_warnings
from chute.units import from_si


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute v0``."""
    p.add_argument("--v-ff", metavar="Q", required=True, help="free-fall speed, e.g. '176 ft/s'")
    p.add_argument(
        "--t-ep", metavar="Q", required=True, help="early-pressurization time, e.g. '1.18 s'"
    )
    p.add_argument("--sigma0", metavar="Q", required=True, help="drag area, e.g. '20 ft^2'")
    p.add_argument("--weight", metavar="Q", required=True, help="total weight, e.g. '205 lbf'")
    p.add_argument("--mass", metavar="Q", help="total mass (default weight / 9.80665 m/s^2)")
    air = p.add_mutually_exclusive_group(required=True)
    air.add_argument("--density", metavar="Q", help="air density, e.g. '0.00211 slug/ft^3'")
    air.add_argument("--altitude", metavar="Q", help="altitude MSL for the ISA, e.g. '4000 ft'")
    p.add_argument("--temperature-offset", metavar="Q", help="ISA temperature deviation")
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")


def run(args: argparse.Namespace) -> int:
    """Run ``chute v0`` (Eq. 8)."""
    from chute import api

    r = api.v0(**api_kwargs(args, api.v0))
    print_warnings(r.inputs.warnings, "v0")
    if args.json:
        print_json(r.to_dict())
        return 0
    print(
        f"v0 {r.v0_m_s:.3f} m/s ({from_si(r.v0_m_s, 'speed', 'ft/s'):.1f} ft/s); v_T under Sigma0 "
        f"{r.v_t_m_s:.3f} m/s ({from_si(r.v_t_m_s, 'speed', 'ft/s'):.1f} ft/s)"
    )
    return 0
