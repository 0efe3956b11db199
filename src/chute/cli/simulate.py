"""``chute simulate``, ``chute v0`` and ``chute canopies``."""

from __future__ import annotations

import argparse

from chute.cli.common import (
    add_scenario_options,
    check_outputs,
    cli_field,
    cli_warnings,
    print_json,
    resolve_args,
)
from chute.cli.simulate_sequence import add_sequence_options, run_sequence, sequence_kwargs
from chute.errors import InputError
from chute.units import from_si


def register(sub: argparse._SubParsersAction) -> None:
    """Add the simulate, v0 and canopies subcommands."""
    p = sub.add_parser(
        "simulate",
        help="solve the IPM slider-descent stage for one scenario",
        description="Solve Potvin's IPM (Eqs. 1 and 6) from Sigma0 to Sigma_f. With no options: the "
        "paper's Sabre 150 reference deployment (v_ff 176 ft/s, t_ep 1.18 s, Sigma0 20 ft^2, "
        "W 205 lbf, rho 0.00211 slug/ft^3).",
    )
    add_scenario_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    p.add_argument("--csv", metavar="FILE", help="write the time series to a CSV file")
    p.add_argument("--plot", metavar="FILE", help="write a PNG of a(t) [g], v(t), Sigma(t)")
    add_sequence_options(p)
    p.set_defaults(func=run_simulate)

    q = sub.add_parser(
        "v0",
        help="speed at the start of slider descent from early pressurization (Eq. 8)",
        description="v0 from the free-fall speed v_ff and the early-pressurization time t_ep under a "
        "constant drag area Sigma0 (Eq. 8); prints v0 and the terminal speed v_T under Sigma0.",
    )
    q.add_argument("--v-ff", metavar="Q", required=True, help="free-fall speed, e.g. '176 ft/s'")
    q.add_argument(
        "--t-ep", metavar="Q", required=True, help="early-pressurization time, e.g. '1.18 s'"
    )
    q.add_argument("--sigma0", metavar="Q", required=True, help="drag area, e.g. '20 ft^2'")
    q.add_argument("--weight", metavar="Q", required=True, help="total weight, e.g. '205 lbf'")
    q.add_argument("--mass", metavar="Q", help="total mass (default weight / 9.80665 m/s^2)")
    air = q.add_mutually_exclusive_group(required=True)
    air.add_argument("--density", metavar="Q", help="air density, e.g. '0.00211 slug/ft^3'")
    air.add_argument("--altitude", metavar="Q", help="altitude MSL for the ISA, e.g. '4000 ft'")
    q.add_argument("--temperature-offset", metavar="Q", help="ISA temperature deviation")
    q.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    q.set_defaults(func=run_v0)

    c = sub.add_parser("canopies", help="list the canopy catalog (the paper's Table 1)")
    c.add_argument("--json", action="store_true", help="print the catalog as JSON (SI units)")
    c.set_defaults(func=run_canopies)


def summary_lines(sim) -> list[str]:
    """The readable summary of a :class:`chute.simulation.Simulation`; the first line is the answer."""
    s, p, i = sim.solution, sim.inputs.params, sim.inputs
    where = {
        "start": "at the start of slider descent",
        "end": "at the end of slider descent",
        "interior": "during slider descent",
    }[s.a_max_location]
    head = f"a_max {s.a_max_g:.3f} g at t_max {s.t_max:.4f} s"
    if s.accelerating_throughout:
        head = "no opening shock (the payload accelerates throughout)"
    lines = [
        f"{head}; slider descent ends at t_f {s.t_f:.4f} s ({i.canopy}, v0 {p.v0:.2f} m/s)",
        "",
        "inputs",
        f"  canopy       {i.canopy}",
        f"  weight W     {p.weight:.2f} N ({from_si(p.weight, 'force', 'lbf'):.1f} lbf), mass {p.total_mass:.3f} kg",
        f"  density rho  {p.density:.5f} kg/m^3 ({from_si(p.density, 'density', 'slug/ft^3'):.6f} slug/ft^3)"
        + (f", ISA at {i.altitude:.0f} m" if i.altitude is not None else ""),
    ]
    if i.v_ff is not None:
        lines.append(
            f"  v0           {p.v0:.3f} m/s ({from_si(p.v0, 'speed', 'ft/s'):.1f} ft/s) by Eq. 8 from v_ff {i.v_ff:.3f} m/s "
            f"({from_si(i.v_ff, 'speed', 'ft/s'):.1f} ft/s) and t_ep {i.t_ep:.3f} s"
        )
    else:
        lines.append(f"  v0           {p.v0:.3f} m/s ({from_si(p.v0, 'speed', 'ft/s'):.1f} ft/s)")
    a_line = f"  a_max        {s.a_max_g:.4f} g = {s.a_max:.3f} m/s^2, {where}"
    if s.accelerating_throughout:
        a_line = f"  a_max        none: the deceleration never exceeds {s.a_max_g:.4f} g"
    lines += [
        f"  K            {p.k:.5g} ({i.sources.get('k', '')})",
        f"  Sigma0       {p.sigma0:.4f} m^2 ({from_si(p.sigma0, 'area', 'ft^2'):.2f} ft^2)",
        f"  Sigma_f      {p.sigma_f:.4f} m^2 ({from_si(p.sigma_f, 'area', 'ft^2'):.2f} ft^2)",
        "results (slider descent, Eqs. 1 and 6)",
        a_line,
        f"  t_max        {s.t_max:.4f} s after the start of slider descent",
        f"  t_f          {s.t_f:.4f} s (closed-form estimate of the erratum note: {s.t_f_estimate:.4f} s)",
        f"  v_f          {s.v_f:.3f} m/s ({from_si(s.v_f, 'speed', 'ft/s'):.1f} ft/s)",
        f"  R_p          {s.r_p:.5g} (Eq. 10); Z0 = (v0/v_T)^2 = {s.z0:.4f}, v_T {s.v_t:.3f} m/s",
        f"  Eq. 3 ratio  {s.eq3_ratio:.3g} ({sim.eq3_status})",
    ]
    if sim.early_pressurization_a_g is not None:
        lines.append(
            f"  early press. {sim.early_pressurization_a_g:.3f} g at line stretch (Sigma0, v_ff)"
        )
    lines += [f"note: {w}" for w in sim.warnings]
    return lines


def run_simulate(args: argparse.Namespace) -> int:
    """Run ``chute simulate``."""
    from chute.core.solve import solve_ipm
    from chute.simulation import diagnose

    check_outputs(args, csv="csv", plot="plot")
    if args.model == "sequence":
        return run_sequence(args)
    sequence_kwargs(args)  # refuses the sequence-only options with --model ipm
    inputs = resolve_args(args)
    sim = diagnose(inputs, solve_ipm(inputs.params))
    if args.csv:
        from chute.io.timeseries import write_timeseries_csv

        write_timeseries_csv(sim.solution, args.csv)
    if args.plot:
        from chute.plotting.timeseries import save_solution_figure

        save_solution_figure(sim.solution, args.plot, title=f"IPM slider descent: {inputs.canopy}")
    if args.json:
        print_json(sim.to_dict())
    else:
        print("\n".join(summary_lines(sim)))
    return 0


def run_v0(args: argparse.Namespace) -> int:
    """Run ``chute v0`` (Eq. 8)."""
    from chute.core.ipm import terminal_speed
    from chute.scenario import resolve_inputs

    try:
        i = resolve_inputs(
            weight=args.weight,
            mass=args.mass,
            density=args.density,
            altitude=args.altitude,
            temperature_offset=args.temperature_offset,
            v_ff=args.v_ff,
            t_ep=args.t_ep,
            sigma0=args.sigma0,
        )
    except InputError as exc:
        raise cli_field(exc) from None
    i = cli_warnings(i, "v0")
    p = i.params
    v_t = terminal_speed(p.weight, p.density, p.sigma0)
    if args.json:
        print_json(
            {
                "v0_m_s": p.v0,
                "v_t_m_s": v_t,
                "v_ff_m_s": i.v_ff,
                "t_ep_s": i.t_ep,
                "sigma0_m2": p.sigma0,
                "weight_n": p.weight,
                "mass_kg": p.total_mass,
                "density_kg_m3": p.density,
                "warnings": list(i.warnings),
            }
        )
    else:
        print(
            f"v0 {p.v0:.3f} m/s ({from_si(p.v0, 'speed', 'ft/s'):.1f} ft/s); v_T under Sigma0 {v_t:.3f} m/s "
            f"({from_si(v_t, 'speed', 'ft/s'):.1f} ft/s)"
        )
    return 0


def run_canopies(args: argparse.Namespace) -> int:
    """Run ``chute canopies``."""
    from chute.catalog import canopies

    cat = canopies()
    if args.json:
        print_json([c.to_dict() for c in cat])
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
