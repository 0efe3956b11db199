"""``chute fit --model sequence``: fit the whole-opening model to a riser-load record."""

from __future__ import annotations

import argparse
import math

from chute.cli.common import cli_field, option_name, print_json, scenario_kwargs, sequence_kwargs
from chute.errors import InputError


def run_fit_sequence(args: argparse.Namespace) -> int:
    """Fit K (and t_ep, Sigma0, the line frequency as asked) over the whole opening."""
    from chute.io.riser import read_riser_csv
    from chute.opening_scenario import resolve_opening
    from chute.riser.fit_sequence import fit_sequence
    from chute.units import parse_quantity

    for name in ("predict", "payload_mass", "t_ep"):
        if getattr(args, name, None):
            hint = " (the mass on the risers is the total minus --canopy-mass)"
            raise InputError(
                option_name(name),
                "is not an option of fit --model sequence"
                + (hint if name == "payload_mass" else ""),
            )
    kw = scenario_kwargs(args)
    kw.update(sequence_kwargs(args, skip=("line_frequency",)))
    lf = args.line_frequency.strip().lower()
    if lf == "none":
        kw["rigid_lines"] = True
        line = None
    else:
        line = "auto" if lf == "auto" else parse_quantity(lf, "--line-frequency", "frequency")
    try:
        _, base, _, _ = resolve_opening(**kw)
    except InputError as exc:
        exc = cli_field(exc)
        raise (
            exc if exc.field.startswith("--") else InputError(option_name(exc.field), exc.message)
        ) from None
    fit = fit_sequence(
        read_riser_csv(args.ref, field=f"REF.csv {args.ref}"),
        base,
        fit_t_ep=not args.no_fit_t_ep,
        fit_sigma0=args.fit_sigma0,
        fit_line_frequency=args.fit_line_frequency,
        fit_fill_time=args.fit_fill_time,
        line_frequency=line,
        source=args.stage_source,
    )
    if args.plot:
        from chute.plotting.opening import save_sequence_fit_figure

        save_sequence_fit_figure(fit, args.plot)
    d = fit.to_dict()
    if args.json:
        print_json({"reference": d, "predictions": []})
        return 0
    lines = [
        f"reference {fit.file}: K = {fit.k:.4g} +/- {fit.k_stderr:.2g} (1 sigma, "
        f"autocorrelation-corrected), whole-opening sequence model",
        f"  t_ep {fit.t_ep_s:.3f} s after line stretch (at {fit.t_line_stretch:.3f} s)"
        + (f" +/- {fit.t_ep_stderr_s:.2g} s" if math.isfinite(fit.t_ep_stderr_s) else ""),
        f"  Sigma0 {fit.sigma0_m2:.4g} m^2"
        + (f" +/- {fit.sigma0_stderr_m2:.2g}" if math.isfinite(fit.sigma0_stderr_m2) else ""),
        "  line frequency "
        + (
            "rigid"
            if not math.isfinite(fit.line_frequency_hz)
            else f"{fit.line_frequency_hz:.3g} Hz"
        )
        + (
            f" +/- {fit.line_frequency_stderr_hz:.2g}"
            if math.isfinite(fit.line_frequency_stderr_hz)
            else ""
        ),
        f"  fill time {fit.fill_time_s:.3g} s"
        + (f" +/- {fit.fill_time_stderr_s:.2g}" if math.isfinite(fit.fill_time_stderr_s) else ""),
        f"  peak measured {fit.peak_measured_g:.2f} g at {fit.t_peak_measured_s:.3f} s "
        f"({fit.peak_measured_stage}); model {fit.peak_model_g:.2f} g at "
        f"{fit.t_peak_model_s:.3f} s ({fit.peak_model_stage})",
        f"  rms residual {fit.rms_residual_g:.3f} g over {fit.n_residuals} samples",
    ]
    if fit.at_bound:
        lines.append(f"note: at a bound of the fit (no standard error): {', '.join(fit.at_bound)}")
    print("\n".join(lines))
    return 0
