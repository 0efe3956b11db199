"""Solve the IPM slider-descent stage for one scenario.

Solve Potvin's IPM (Eqs. 1 and 6) from Sigma0 to Sigma_f. With no options: the paper's Sabre 150
reference deployment (v_ff 176 ft/s, t_ep 1.18 s, Sigma0 20 ft^2, W 205 lbf, rho 0.00211
slug/ft^3).

``chute simulate``, ``chute v0`` and ``chute canopies``.
"""

from __future__ import annotations

import argparse

from chute.cli import common
from chute.units import from_si


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute simulate``."""
    common.add_scenario_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    p.add_argument("--csv", metavar="FILE", help="write the time series to a CSV file")
    p.add_argument("--plot", metavar="FILE", help="write a PNG of a(t) [g], v(t), Sigma(t)")
    common.add_sequence_options(p)


def summary_lines(sim) -> list[str]:
    """The readable summary of a :class:`chute.simulation.Simulation`; the first line is the answer."""
    s, p, i = sim.solution, sim.inputs.params, sim.inputs
    where = {
        "start": "at the start of slider descent",
        "end": "at the end of slider descent",
        "interior": "during slider descent",
    }[s.a_max_location]
    head = f"a_max {s.a_max_g:.3f} g at t_max {s.t_max_s:.4f} s"
    if s.accelerating_throughout:
        head = "no opening shock (the payload accelerates throughout)"
    lines = [
        f"{head}; slider descent ends at t_f {s.t_f_s:.4f} s ({i.label}, v0 {p.v0:.2f} m/s)",
        "",
        "inputs",
        f"  canopy       {i.label}",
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
        f"  t_max        {s.t_max_s:.4f} s after the start of slider descent",
        f"  t_f          {s.t_f_s:.4f} s (closed-form estimate of the erratum note: {s.t_f_estimate:.4f} s)",
        f"  v_f          {s.v_f:.3f} m/s ({from_si(s.v_f, 'speed', 'ft/s'):.1f} ft/s)",
        f"  R_p          {s.r_p:.5g} (Eq. 10); Z0 = (v0/v_T)^2 = {s.z0:.4f}, v_T {s.v_t:.3f} m/s",
        f"  Eq. 3 ratio  {s.eq3_ratio:.3g} ({sim.eq3_status})",
    ]
    if sim.early_pressurization_a_g is not None:
        lines.append(
            f"  early press. {sim.early_pressurization_a_g:.3f} g at line stretch (Sigma0, v_ff)"
        )
    lines += [f"note: {w}" for w in notes(sim)]
    return lines


def notes(sim) -> list[str]:
    """The warnings of a result that are not the inputs' (those are printed on stderr once)."""
    given = set(sim.inputs.warnings)
    return [w for w in sim.warnings if w not in given]


def run(args: argparse.Namespace) -> int:
    """Run ``chute simulate``: argparse -> :func:`chute.api.simulate` -> print/write."""
    from chute import api

    common.check_outputs(args, csv="csv", plot="plot")
    sim = api.simulate(**common.api_kwargs(args, api.simulate))
    common.print_warnings(sim.inputs.warnings, "simulate")
    if args.model == "sequence":
        return print_sequence(args, sim)
    if args.csv:
        from chute.io.timeseries import write_timeseries_csv

        write_timeseries_csv(sim.solution, args.csv)
    if args.plot:
        common.save_plot(sim, args.plot)
    if args.json:
        common.print_json(sim.to_dict())
    else:
        lines = summary_lines(sim)
        body = [ln for ln in lines if not ln.startswith("note: ")]
        print("\n".join(body))
        common.print_notes(notes(sim), "simulate")
    return 0


def print_sequence(args: argparse.Namespace, sim) -> int:
    """Write and print a ``--model sequence`` result (:class:`OpeningSimulation`)."""
    if args.csv:
        from chute.io.opening import write_opening_csv

        write_opening_csv(sim.solution, args.csv)
    if args.plot:
        common.save_plot(sim, args.plot)
    d = sim.to_dict()
    if args.json:
        common.print_json(d)
        return 0
    print(
        f"a_max {d['a_max_g']:.3f} g at {d['t_max_s']:.3f} s ({d['a_max_location']}); IMU peak "
        f"{d['imu_peak_g']:.3f} g; full inflation at {d['t_full_inflation_s']:.3f} s after line "
        f"stretch ({d['canopy']}, sequence model)"
    )
    print("")
    print(f"{'stage':<22}{'start [s]':>10}{'end [s]':>10}{'peak [g]':>10}{'IMU [g]':>10}")
    for st in d["stages"]:
        peak = "-" if st["peak_g"] != st["peak_g"] else f"{st['peak_g']:.3f}"
        imu = "-" if st["imu_peak_g"] != st["imu_peak_g"] else f"{st['imu_peak_g']:.3f}"
        print(f"{st['name']:<22}{st['t_start_s']:>10.3f}{st['t_end_s']:>10.3f}{peak:>10}{imu:>10}")
    print(
        f"v0 {d['v0_m_s']:.2f} m/s at the start of slider descent (Eq. 8 would give "
        f"{d['v0_eq8_m_s']:.2f} m/s); end of run: speed {d['v_end_m_s']:.2f} m/s, vertical "
        f"{d['vertical_speed_end_m_s']:.2f} m/s"
    )
    common.print_notes([w for w in d["warnings"] if w not in set(sim.inputs.warnings)], "simulate")
    return 0
