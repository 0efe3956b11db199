"""Fit K on a reference riser-load jump, predict other jumps by their v0 alone.

Detect the snatch and slider-descent peaks, take v0 from Eq. 8 with the measured t_ep and the
given v_ff, fit K (and t_ep, optionally Sigma0) to the slider-descent part of REF.csv, then
predict each --predict jump with the same K, Sigma0, Sigma_f, W, rho and its own v0. --t-ep and
--v0 are not options: t_ep is measured.

``chute fit``: argparse -> :func:`chute.api.fit` -> print, plot.

K fitted on a reference riser-load jump, the other jumps predicted by their v0 alone; with
``--model sequence`` the whole-opening model fitted to the reference.
"""

from __future__ import annotations

import argparse
import math
import sys

from chute.cli import common
from chute.errors import InputError


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute fit``."""
    from chute import api

    p.add_argument("reference", metavar="REF.csv", help="reference jump (riser-load CSV)")
    p.add_argument(
        "--predict",
        nargs="+",
        metavar="JUMP.csv",
        help="other jumps of the same configuration",
    )
    common.add_scenario_options(p, include_v0=False, without=("dsigma0",))
    p.add_argument(
        "--payload-mass",
        metavar="Q",
        help="mass on the risers m_p for a = F/m_p - g (default: total mass)",
    )
    common.add_flag(p, "--fit-sigma0", "fit Sigma0 as well")
    p.add_argument(
        "--no-fit-t-ep",
        dest="fit_t_ep",
        action="store_false",
        default=None,
        help="keep the detected t_ep on the reference (default: fit it)",
    )
    p.add_argument(
        "--stage-source",
        choices=("auto", "peak", "switch"),
        help="start of slider descent from the hand switch when present (auto, the default), "
        "the peak rule, or the switch",
    )
    p.add_argument(
        "--line-frequency",
        metavar="Q",
        help="line natural frequency in the fit: auto, none or e.g. '6 Hz' (default "
        f"{common.api_default(api.fit, 'line_frequency')})",
    )
    common.add_flag(
        p,
        "--fit-line-frequency",
        "--model sequence: fit the line frequency as well (start: --line-frequency)",
    )
    common.add_flag(
        p,
        "--fit-fill-time",
        "--model sequence: fit the drag area's growth time to Sigma0 (start: --fill-time)",
    )
    common.add_sequence_options(p, skip=("line_frequency",))
    p.add_argument("--plot", metavar="FILE", help="write model-vs-data plots (PNG)")
    p.add_argument(
        "--json",
        action="store_true",
        help='print {"reference": {...}, "predictions": [...]} (SI units)',
    )


def run(args: argparse.Namespace) -> int:
    """Run ``chute fit``: argparse -> :func:`chute.api.fit` -> print and plot."""
    from chute import api

    common.check_outputs(args, plot="plot")
    if args.t_ep is not None:
        suffix = " --model sequence" if args.model == "sequence" else ""
        raise InputError("t_ep", f"is not an option of fit{suffix}")
    kw = common.api_kwargs(args, api.fit)
    if args.k is not None:  # --k: the start value of the fitted K
        kw["k_start"] = args.k
    result = api.fit(**kw)
    if args.model == "sequence":
        return _print_sequence(args, result)
    common.print_warnings(result.warnings, "fit")

    for note in [] if common.QUIET else result.notes:
        print(f"chute fit: warning: {common.cli_text(note, 'fit')}", file=sys.stderr)
    if args.plot:
        common.save_plot(result, args.plot)
    if args.json:
        common.print_json(result.to_dict())
        return 0
    _print_fit(result.reference, result.predictions)
    return 0


def _print_fit(ref, preds) -> None:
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
    for c in [ref.comparison, *preds]:
        m = c.metrics
        print(
            f"{c.file[:24]:<24} {c.t_ep_s:7.3f} {c.v0_m_s:7.2f} {m.a_max_g_measured:9.2f}/"
            f"{m.a_max_g_model:<9.2f} {m.t_max_s_measured:9.3f}/{m.t_max_s_model:<9.3f} "
            f"{m.nrmse:6.3f}  {'good' if m.good_match else 'no: ' + '; '.join(m.notes)}"
        )
    if preds:
        ok = sum(c.metrics.good_match for c in preds)
        print(f"good match on {ok} of {len(preds)} predicted jumps")


def _print_sequence(args: argparse.Namespace, result) -> int:
    """Plot and print a ``--model sequence`` fit."""
    fit = result.fit
    if args.plot:
        common.save_plot(result, args.plot)
    if args.json:
        common.print_json(result.to_dict())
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
