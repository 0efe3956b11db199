"""``chute size-scaling`` and ``chute k-scaling``: thin front ends of
:mod:`chute.studies.scaling.size` and :mod:`chute.studies.scaling.k`. Heavy imports happen
inside the command functions.
"""

from __future__ import annotations

import argparse
import sys

from chute.errors import InputError, ModelError


def register(subparsers) -> None:
    """Add the size-scaling and k-scaling commands."""
    _add_size_scaling(subparsers)
    _add_k_scaling(subparsers)


def _parse_sigmas(text: str) -> list[float]:
    out = []
    for part in text.split(","):
        try:
            value = float(part)
        except ValueError:
            raise InputError(
                "--sigma", f"expected a number or a comma list like 0.8,0.89,1.2; got {text!r}"
            ) from None
        if not (value > 0 and value < float("inf")):
            raise InputError("--sigma", f"scale factors must be finite and > 0, got {part!r}")
        out.append(value)
    return out


def _add_size_scaling(sub) -> None:
    from chute.cli.common import add_scenario_options

    p = sub.add_parser(
        "size-scaling",
        help="size scaling of a_max, t_max (Eqs. 14-20, Fig. 10): power laws and simulation",
        description="Chute 2 = chute 1 with all lengths x sigma (Sigma0, Sigma_f ~ sigma^2, "
        "t_ep ~ sigma, K ~ sigma^3; v0 from Eq. 8, or v0 = v_ff for instant openings), by the "
        "paper's power laws (Eqs. 15-18) and by full IPM simulation. Chute 1 defaults to the "
        "catalog's Sabre 150 reference deployment.",
    )
    p.add_argument(
        "--sigma",
        default="0.89",
        help="scale factor(s): one value or a comma list (default 0.89, Sabre 120/150)",
    )
    p.add_argument("--opening", choices=("nominal", "instant", "both"), default="both")
    p.add_argument("--json", action="store_true", help="print JSON to stdout")
    p.add_argument("--plot", metavar="FILE", help="draw Fig. 10 (a_max ratio vs sigma) to FILE")
    add_scenario_options(p, include_v0=False)
    p.set_defaults(func=run_size_scaling)


def run_size_scaling(args: argparse.Namespace) -> int:
    """Run ``chute size-scaling``."""
    import numpy as np

    from chute import envelope
    from chute.cli.common import check_outputs, print_json, resolve_args
    from chute.studies.scaling.size import from_resolved, large_sigma_limit, size_scaling

    check_outputs(args, plot="plot")
    sigmas = _parse_sigmas(args.sigma)
    ref = from_resolved(resolve_args(args))
    for sg in sigmas:  # the scaled chute 2 must stay a possible parachute
        try:
            unusual = envelope.check_all(
                {
                    "sigma0": (ref.sigma0 * sg * sg, "--sigma"),
                    "sigma_f": (ref.sigma_f * sg * sg, "--sigma"),
                    "k": (ref.k * sg * sg * sg, "--sigma"),
                    "t_ep": (ref.t_ep * sg, "--sigma"),
                }
            )
        except InputError as exc:
            raise InputError(
                "--sigma", f"scale factor {sg:g} gives a chute 2 with {exc.message}"
            ) from None
        for text in unusual:
            print(f"chute size-scaling: warning: sigma {sg:g}: {text}", file=sys.stderr)
    openings = ("nominal", "instant") if args.opening == "both" else (args.opening,)
    points = size_scaling(sigmas, ref, openings)
    for pt in points:
        if pt.method == "simulation" and not pt.a_max_g > 0.0:
            print(
                f"chute size-scaling: warning: sigma {pt.sigma:g} ({pt.opening}): no opening "
                "shock, the payload accelerates throughout slider descent (a_max <= 0)",
                file=sys.stderr,
            )
    if args.plot:
        from chute.plotting.scaling import plot_fig10, save

        grid = np.geomspace(0.2, 3.0, 41)
        dense = size_scaling(grid, ref, openings)
        save(plot_fig10(dense, large_sigma_limit(np.geomspace(1.5, 3.0, 20), ref)), args.plot)
    if args.json:
        print_json([p.to_dict() for p in points])
        return 0
    w = sys.stdout.write
    w(
        f"chute 1: v0 = {ref.v0():.4g} m/s (Eq. 8; v_ff = {ref.v_ff:.4g} m/s, t_ep = "
        f"{ref.t_ep:.4g} s), K = {ref.k:.4g}, Sigma0 = {ref.sigma0:.4g} m^2\n"
    )
    w(
        f"{'sigma':>6s} {'opening':8s} {'method':11s} {'v0 ratio':>9s} {'a_max ratio':>12s} "
        f"{'t_max ratio':>12s} {'a_max [g]':>10s} {'t_max [s]':>10s}  peak\n"
    )
    for p in points:
        w(
            f"{p.sigma:6.3f} {p.opening:8s} {p.method:11s} {p.v0_ratio:9.4f} {p.a_max_ratio:12.4f} "
            f"{p.t_max_ratio:12.4f} {p.a_max_g:10.4f} {p.t_max:10.4f}  {p.a_max_location}\n"
        )
    return 0


def _add_k_scaling(sub) -> None:
    from chute.cli.common import add_scenario_options

    p = sub.add_parser(
        "k-scaling",
        help="predict a_max, t_max at another rho K (Eqs. 21-22), by power law and simulation",
        description="Given a_max and t_max of design 1 (measured: --a-max-g, --t-max; else "
        "simulated from the scenario options), predict design 2 with another K and/or density at "
        "the same W and v0: by Eqs. 21-22, and exactly by solving both designs.",
    )
    p.add_argument("--a-max-g", metavar="A", help="measured peak deceleration of design 1 [g]")
    p.add_argument(
        "--t-max", metavar="Q", help="measured time of the peak of design 1, e.g. '0.46 s'"
    )
    p.add_argument("--k2", metavar="K", help="K of design 2 (default: design 1's)")
    air = p.add_mutually_exclusive_group()
    air.add_argument("--density2", metavar="Q", help="air density of design 2")
    air.add_argument("--altitude2", metavar="Q", help="altitude of design 2 (ISA)")
    p.add_argument("--no-simulation", action="store_true", help="power law only")
    p.add_argument("--json", action="store_true", help="print JSON to stdout")
    add_scenario_options(p)
    p.set_defaults(func=run_k_scaling)


def run_k_scaling(args: argparse.Namespace) -> int:
    """Run ``chute k-scaling``."""
    from chute.cli.common import print_json, resolve_args
    from chute.core.constants import G0
    from chute.core.solve import solve_ipm
    from chute.studies.scaling.k import k_scaling_power_law, k_scaling_simulation
    from chute.units import parse_dimensionless, parse_quantity

    inputs = resolve_args(args)
    p1 = inputs.params
    k2 = p1.k if args.k2 is None else parse_dimensionless(args.k2, "--k2")
    rho2 = p1.density
    if args.density2 is not None:
        rho2 = parse_quantity(args.density2, "--density2", "density")
    elif args.altitude2 is not None:
        from chute.core.atmosphere import isa_density

        try:
            rho2 = isa_density(parse_quantity(args.altitude2, "--altitude2", "length"))
        except ValueError as exc:
            raise InputError("--altitude2", str(exc)) from None
    from chute import envelope

    field2 = "--density2" if args.altitude2 is None else "--altitude2"
    warnings = list(inputs.warnings)
    for text in envelope.check_all({"k": (k2, "--k2"), "density": (rho2, field2)}):
        print(f"chute k-scaling: warning: {text}", file=sys.stderr)
        warnings.append(text)
    if (args.a_max_g is None) != (args.t_max is None):
        raise InputError("--a-max-g", "give both --a-max-g and --t-max (measured), or neither")
    if args.a_max_g is not None:
        a1 = parse_dimensionless(args.a_max_g, "--a-max-g")
        t1 = parse_quantity(args.t_max, "--t-max", "time")
        source = "measured"
        if not a1 > 0.0:
            raise InputError("--a-max-g", f"a peak deceleration must be > 0 g, got {a1:g}")
        if not 0.0 < t1 <= 100.0:
            raise InputError("--t-max", f"must be > 0 s and <= 100 s, got {t1:g} s")
    else:
        s1 = solve_ipm(p1, n_samples=2)
        a1, t1, source = s1.a_max / G0, s1.t_max, "simulated design 1"
        if s1.accelerating_throughout:
            raise ModelError(
                "design 1 has no opening shock (the payload accelerates throughout slider "
                "descent): nothing to scale"
            )
    results = [k_scaling_power_law(a1, t1, p1.density, p1.k, rho2, k2)]
    if not args.no_simulation:
        results.append(k_scaling_simulation(p1, rho2, k2, a1, t1))
    if args.json:
        print_json(
            {
                "design_1": source,
                "k1": p1.k,
                "k2": k2,
                "density1": p1.density,
                "density2": rho2,
                "results": [r.to_dict() for r in results],
                "warnings": warnings,
            }
        )
        return 0
    w = sys.stdout.write
    w(
        f"design 1 ({source}): a_max = {a1:.4g} g, t_max = {t1:.4g} s; rho K: "
        f"{p1.density * p1.k:.4g} -> {rho2 * k2:.4g} kg/m^3 (x{rho2 * k2 / (p1.density * p1.k):.4g})\n"
    )
    for r in results:
        w(
            f"  {r.method:11s} a_max = {r.a_max_2_g:.4g} g (x{r.a_max_ratio:.4f}), "
            f"t_max = {r.t_max_2:.4g} s (x{r.t_max_ratio:.4f})\n"
        )
    return 0
