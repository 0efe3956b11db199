"""``chute synth`` (synthetic riser-load jumps) and ``chute fit`` (K fit and predictions)."""

from __future__ import annotations

import argparse
import functools
import math
import sys

from chute.cli.common import (
    add_scenario_options,
    add_sequence_options,
    check_outputs,
    option_name,
    print_json,
    resolve_args,
    sequence_kwargs,
)
from chute.errors import InputError


def register(sub: argparse._SubParsersAction) -> None:
    """Add the synth and fit subcommands."""
    s = sub.add_parser(
        "synth",
        help="write a synthetic riser-load CSV of one opening, and its truth JSON",
        description="Generate a riser-load record from known parameters: snatch pulse, early "
        "pressurization at Sigma0, the IPM slider descent, a line/riser spring-damper "
        "(natural frequency f_n, damping zeta) driven by the model drag with a stochastic "
        "fluctuation, and Gaussian sensor noise. Writes OUT.csv and OUT.truth.json.",
    )
    s.add_argument("out", metavar="OUT.csv", nargs="?", help="output CSV (riser loads)")
    s.add_argument(
        "--flysight",
        metavar="DIR",
        help="write synthetic FlySight 2 jumps instead (TRACK.CSV + SENSOR.CSV + truth.json in "
        "DIR, or in DIR/jump_NNN with --n; seeded, with real-log artefacts)",
    )
    s.add_argument("--n", type=int, default=1, metavar="N", help="with --flysight: jumps (1)")
    s.add_argument(
        "--same-canopy",
        action="store_true",
        help="with --flysight: one jumper and canopy (W, Sigma0, Sigma_f, K) for all the jumps",
    )
    s.add_argument(
        "--kind",
        choices=("free_fall", "hop_and_pop"),
        help="with --flysight: the kind of jump (default: 60/40 at random)",
    )
    add_scenario_options(s, include_v0=False)
    s.add_argument("--rate", default="1000 Hz", metavar="Q", help="sample rate (default 1000 Hz)")
    s.add_argument("--noise", default="20 N", metavar="Q", help="sensor noise sigma (default 20 N)")
    s.add_argument(
        "--f-n", default="6 Hz", metavar="Q", help="line natural frequency (default 6 Hz)"
    )
    s.add_argument("--zeta", default="0.15", metavar="Z", help="line damping ratio (default 0.15)")
    s.add_argument(
        "--fluctuation",
        default="0.02",
        metavar="X",
        help="relative rms of the drag fluctuation (default 0.02)",
    )
    s.add_argument("--snatch", metavar="Q", help="snatch pulse height (default: the weight)")
    s.add_argument("--payload-mass", metavar="Q", help="mass on the risers (default total mass)")
    s.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    s.add_argument("--units", choices=("lbf", "N"), default="lbf", help="force unit of the CSV")
    s.add_argument("--hand-switch", action="store_true", help="record a hand-switch channel")
    s.add_argument(
        "--switch-delay",
        default="0.15 s",
        metavar="Q",
        help="jumper's hand-switch reaction delay (default 0.15 s)",
    )
    s.add_argument("--json", action="store_true", help="print the truth as JSON")
    s.set_defaults(func=run_synth)

    f = sub.add_parser(
        "fit",
        help="fit K on a reference riser-load jump, predict other jumps by their v0 alone",
        description="Detect the snatch and slider-descent peaks, take v0 from Eq. 8 with the "
        "measured t_ep and the given v_ff, fit K (and t_ep, optionally Sigma0) to the slider-"
        "descent part of REF.csv, then predict each --predict jump with the same K, Sigma0, "
        "Sigma_f, W, rho and its own v0. --t-ep and --v0 are not options: t_ep is measured.",
    )
    f.add_argument("ref", metavar="REF.csv", help="reference jump (riser-load CSV)")
    f.add_argument(
        "--predict",
        nargs="+",
        default=[],
        metavar="JUMP.csv",
        help="other jumps of the same configuration",
    )
    add_scenario_options(f, include_v0=False)
    f.add_argument(
        "--payload-mass",
        metavar="Q",
        help="mass on the risers m_p for a = F/m_p - g (default: total mass)",
    )
    f.add_argument("--fit-sigma0", action="store_true", help="fit Sigma0 as well")
    f.add_argument(
        "--no-fit-t-ep",
        action="store_true",
        help="keep the detected t_ep on the reference (default: fit it)",
    )
    f.add_argument(
        "--stage-source",
        choices=("auto", "peak", "switch"),
        default="auto",
        help="start of slider descent from the hand switch when present (auto), the "
        "peak rule, or the switch",
    )
    f.add_argument(
        "--line-frequency",
        default="auto",
        metavar="Q",
        help="line natural frequency in the fit: auto, none or e.g. '6 Hz'",
    )
    f.add_argument(
        "--fit-line-frequency",
        action="store_true",
        help="--model sequence: fit the line frequency as well (start: --line-frequency)",
    )
    f.add_argument(
        "--fit-fill-time",
        action="store_true",
        help="--model sequence: fit the drag area's growth time to Sigma0 (start: --fill-time)",
    )
    add_sequence_options(f, skip=("line_frequency",))
    f.add_argument("--plot", metavar="FILE", help="write model-vs-data plots (PNG)")
    f.add_argument(
        "--json",
        action="store_true",
        help='print {"reference": {...}, "predictions": [...]} (SI units)',
    )
    f.set_defaults(func=run_fit)


def _scenario(args, skip: tuple[str, ...]):
    for name in skip:
        if getattr(args, name, None) is not None:
            raise InputError("--" + name.replace("_", "-"), f"is not an option of {args.command}")
    return resolve_args(args)


def _configuration_kwargs(args: argparse.Namespace, inp) -> dict:
    """The inputs shared by the synthetic jump and the fit, from the resolved scenario [SI]."""
    from chute.units import parse_mass

    p = inp.params
    payload = parse_mass(args.payload_mass, "--payload-mass") if args.payload_mass else None
    return dict(
        weight=p.weight,
        density=p.density,
        v_ff=inp.v_ff,
        sigma0=p.sigma0,
        sigma_f=p.sigma_f,
        mass=p.mass,
        payload_mass=payload,
    )


def _respell(exc: InputError) -> InputError:
    """An InputError of a synth/fit configuration field re-spelled as its option."""
    field = {"drag_fluctuation": "fluctuation", "snatch_amplitude": "snatch"}.get(
        exc.field, exc.field
    )
    return InputError(option_name(field) if field.isidentifier() else field, exc.message)


def _option_errors(run):
    """Wrap a command so that configuration-field errors name the option (see _respell)."""

    @functools.wraps(run)
    def wrapped(args: argparse.Namespace) -> int:
        try:
            return run(args)
        except InputError as exc:
            raise _respell(exc) from None

    return wrapped


@_option_errors
def run_synth(args: argparse.Namespace) -> int:
    """Write the synthetic record and its truth."""
    from chute.riser.synth import SynthConfig, synthesize, write_synthetic
    from chute.units import parse_dimensionless, parse_quantity, parse_weight

    if args.flysight is not None:
        return _run_synth_flysight(args)
    if args.out is None:
        raise InputError("OUT.csv", "give the output CSV (or --flysight DIR)")
    check_outputs(args, out="csv")
    inp = resolve_args(args)
    p = inp.params
    if inp.v_ff is None or inp.t_ep is None:
        raise InputError("--v-ff", "synth needs v_ff and t_ep (it computes v0 by Eq. 8)")
    cfg = SynthConfig(
        **_configuration_kwargs(args, inp),
        t_ep=inp.t_ep,
        k=p.k,
        rate=parse_quantity(args.rate, "--rate", "frequency"),
        noise=parse_weight(args.noise, "--noise"),
        f_n=parse_quantity(args.f_n, "--f-n", "frequency"),
        zeta=parse_dimensionless(args.zeta, "--zeta"),
        drag_fluctuation=parse_dimensionless(args.fluctuation, "--fluctuation"),
        snatch_amplitude=parse_weight(args.snatch, "--snatch") if args.snatch else None,
        hand_switch=args.hand_switch,
        switch_delay=parse_quantity(args.switch_delay, "--switch-delay", "time"),
        seed=args.seed,
    )
    jump = synthesize(cfg)
    csv_path, truth = write_synthetic(jump, args.out, units=args.units, field="OUT.csv")
    if args.json:
        truth_json = dict(jump.truth, file=str(csv_path), truth_file=str(truth))
        print_json(dict(truth_json, warnings=list(inp.warnings)))
    else:
        t = jump.truth
        print(
            f"wrote {csv_path} and {truth}: K {t['k']:.4g}, v0 {t['v0_m_s']:.2f} m/s, t_ep "
            f"{t['t_ep_s']:.3f} s, a_max {t['a_max_g']:.2f} g at t_max {t['t_max_s']:.3f} s"
        )
    return 0


def _run_synth_flysight(args: argparse.Namespace) -> int:
    """``chute synth --flysight DIR``: seeded synthetic FlySight 2 jumps."""
    from chute.flysight.synth.write import write_synthetic_flysight

    if args.out is not None:
        raise InputError("--flysight", "writes a folder: give --flysight DIR without OUT.csv")
    if not 1 <= args.n <= 10000:
        raise InputError("--n", f"must be between 1 and 10000, got {args.n}")
    if not 0 <= args.seed < 2**32:
        raise InputError("--seed", f"must be between 0 and 2^32 - 1, got {args.seed}")
    truths = write_synthetic_flysight(
        args.flysight, args.seed, n=args.n, kind=args.kind, same_canopy=args.same_canopy
    )
    if args.json:
        print_json({"folder": args.flysight, "jumps": truths})
    else:
        for t in truths:
            print(
                f"wrote {t['folder']}: {t['kind']}, v_ff {t['v_ff']:.1f} m/s, IMU peak "
                f"{t['imu_peak_g']:.2f} g (seed {t['seed']})"
            )
    return 0


@_option_errors
def run_fit(args: argparse.Namespace) -> int:
    """Fit the reference, predict the others, print and plot."""
    check_outputs(args, plot="plot")
    if args.model == "sequence":
        from chute.cli.fit_sequence import run_fit_sequence

        return run_fit_sequence(args)
    ref, preds, warnings = fit_jumps(args)
    for c in [ref.comparison] + preds:
        if c.interpolated_text:
            print(f"chute fit: warning: {c.interpolated_text}", file=sys.stderr)
    if args.plot:
        from chute.plotting.jump import save_jump_plots

        save_jump_plots([ref.comparison] + preds, args.plot)
    if args.json:
        print_json(fit_json(ref, preds, warnings))
        return 0
    return _print_fit(ref, preds)


def fit_json(ref, preds, warnings=()) -> dict:
    """The object ``chute fit --json`` prints (IPM model); ``warnings``: the scenario's."""
    notes = [c.interpolated_text for c in [ref.comparison] + preds if c.interpolated_text]
    return {
        "reference": ref.to_dict(),
        "predictions": [c.to_dict() for c in preds],
        "warnings": list(warnings) + notes,
    }


def fit_jumps(args: argparse.Namespace):
    """IPM model: fit K on the reference jump, predict the others.

    Returns ``(ReferenceFit, [JumpComparison], scenario warnings)``.
    """
    from chute.io.riser import read_riser_csv
    from chute.riser.fit import fit_reference, predict_jump
    from chute.riser.fit_model import Configuration
    from chute.units import parse_dimensionless, parse_quantity

    sequence_kwargs(args, skip=("line_frequency",))  # refuses sequence options with --model ipm
    for flag in ("fit_line_frequency", "fit_fill_time"):
        if getattr(args, flag):
            raise InputError(option_name(flag), "applies to --model sequence only")
    inp = _scenario(args, ("t_ep",))
    if inp.v_ff is None:
        raise InputError("--v-ff", "fit needs the free-fall speed v_ff for Eq. 8")
    cfg = Configuration(**_configuration_kwargs(args, inp))
    lf = args.line_frequency.strip().lower()
    line = (
        "auto"
        if lf == "auto"
        else None
        if lf == "none"
        else parse_quantity(args.line_frequency, "--line-frequency", "frequency")
    )
    k0 = parse_dimensionless(args.k, "--k") if args.k is not None else 0.08
    ref = fit_reference(
        read_riser_csv(args.ref, field=f"REF.csv {args.ref}"),
        cfg,
        k0=k0,
        fit_t_ep=not args.no_fit_t_ep,
        fit_sigma0=args.fit_sigma0,
        source=args.stage_source,
        line_frequency=line,
    )
    preds = [
        predict_jump(
            read_riser_csv(path, field=f"--predict {path}"), cfg, ref, source=args.stage_source
        )
        for path in args.predict
    ]
    return ref, preds, tuple(inp.warnings)


def _print_fit(ref, preds) -> int:
    se = ref.k_stderr
    print(
        f"reference {ref.comparison.file}: K = {ref.k:.4g} +/- {se:.2g} (1 sigma, "
        f"autocorrelation-corrected; naive {ref.k_stderr_naive:.2g}), t_ep "
        f"{ref.t_ep_s:.3f} s (detected {ref.comparison.t_ep_detected_s:.3f} s), v0 "
        f"{ref.comparison.v0_m_s:.2f} m/s"
    )
    if math.isfinite(ref.sigma0_stderr_m2):
        print(f"  Sigma0 = {ref.sigma0_m2:.4g} +/- {ref.sigma0_stderr_m2:.2g} m^2")
    print(
        f"{'file':<24} {'t_ep s':>7} {'v0 m/s':>7} {'a_max g meas/model':>19} "
        f"{'t_max s meas/model':>19} {'nrmse':>6}  match"
    )
    good = 0
    for c in [ref.comparison] + preds:
        m = c.metrics
        good += m.good_match
        print(
            f"{c.file[:24]:<24} {c.t_ep_s:7.3f} {c.v0_m_s:7.2f} {m.a_max_g_measured:9.2f}/"
            f"{m.a_max_g_model:<9.2f} {m.t_max_s_measured:9.3f}/{m.t_max_s_model:<9.3f} "
            f"{m.nrmse:6.3f}  {'good' if m.good_match else 'no: ' + '; '.join(m.notes)}"
        )
    if preds:
        ok = sum(c.metrics.good_match for c in preds)
        print(f"good match on {ok} of {len(preds)} predicted jumps")
    return 0
