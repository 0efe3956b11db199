"""``chute simulate --model sequence``: the whole opening (line stretch to glide) as one model."""

from __future__ import annotations

import argparse

from chute.cli.common import cli_field, option_name, print_json, scenario_kwargs
from chute.errors import InputError

#: option dest -> keyword of chute.opening_scenario.resolve_opening
_OPTIONS = (
    ("canopy_mass", "Q", "canopy mass with lines and slider (default '3 kg')"),
    ("line_frequency", "Q", "line/riser axial natural frequency (default '6 Hz')"),
    ("line_ea", "Q", "axial stiffness EA of all lines in parallel (instead of --line-frequency)"),
    ("line_damping", "X", "damping ratio of the line mode (default 0.15)"),
    ("path_angle", "Q", "path angle below the horizontal at line stretch (default '90 deg')"),
    ("glide_ratio", "X", "glide ratio of the flying canopy (default 2.5; 0 = no lift)"),
    ("snatch_speed", "Q", "canopy speed below the jumper's at line stretch (default '10 m/s')"),
    ("line_length", "Q", "payload-to-canopy rest length (default '3 m')"),
    ("apparent_mass_coeff", "X", "c_a in m_a = c_a rho Sigma^1.5 (default 0.02)"),
    ("payload_drag_area", "Q", "jumper's drag area (default '0.5 m^2')"),
    ("glide_sink", "Q", "steady vertical speed in glide (default '5 m/s')"),
    ("glide_tau", "Q", "time constant of the surge to flying coefficients (default '1 s')"),
    ("glide_duration", "Q", "time simulated after full inflation (default '4 s')"),
    ("fill_time", "Q", "drag area grows linearly to Sigma0 over this time (default '0 s')"),
)


def add_sequence_options(parser: argparse.ArgumentParser, skip: tuple[str, ...] = ()) -> None:
    """Add the ``--model`` choice and the sequence-only options (but those in ``skip``)."""
    parser.add_argument(
        "--model",
        choices=("ipm", "sequence"),
        default="ipm",
        help="ipm (default): early pressurization + IPM slider descent; sequence: line stretch, "
        "snatch, early pressurization, slider descent and glide, two bodies on elastic lines",
    )
    g = parser.add_argument_group("--model sequence (see docs/sequence.md)")
    for dest, metavar, text in _OPTIONS:
        if dest in skip:
            continue
        g.add_argument(option_name(dest), dest=dest, metavar=metavar, help=text)
    g.add_argument("--rigid-lines", action="store_true", help="rigid lines (one body)")


def sequence_kwargs(args: argparse.Namespace, skip: tuple[str, ...] = ()) -> dict:
    """The sequence options given, as keywords; refused with ``--model ipm``."""
    given = {d: getattr(args, d) for d, _, _ in _OPTIONS if getattr(args, d, None) is not None}
    if skip:
        given = {d: v for d, v in given.items() if d not in skip}
    if args.rigid_lines:
        given["rigid_lines"] = True
    if args.model != "sequence" and given:
        name = option_name(next(iter(given)))
        raise InputError(name, "applies to --model sequence only")
    return given


def run_sequence(args: argparse.Namespace) -> int:
    """Run ``chute simulate --model sequence``."""
    from chute.opening_scenario import simulate_opening

    kw = scenario_kwargs(args)
    kw.update(sequence_kwargs(args))
    try:
        sim = simulate_opening(**kw)
    except InputError as exc:
        exc = cli_field(exc)
        if not exc.field.startswith("--"):
            exc = InputError(option_name(exc.field), exc.message)
        raise exc from None
    if args.csv:
        from chute.io.opening import write_opening_csv

        write_opening_csv(sim.solution, args.csv)
    if args.plot:
        from chute.plotting.opening import save_opening_figure

        save_opening_figure(sim.solution, args.plot, title=f"whole opening: {sim.inputs.canopy}")
    d = sim.to_dict()
    if args.json:
        print_json(d)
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
    for w in d["warnings"]:
        print(f"note: {w}")
    return 0
