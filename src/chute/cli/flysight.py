"""Find the opening in FlySight logs and fit t_ep, v0 and K.

Find the opening in FlySight logs and fit the IPM to it: one jump (TRACK a track CSV, with its
SENSOR.CSV for the IMU peak), or a folder of jumps whose reference jump's fitted K predicts the
others. --area is the canopy's planform area S, as in every chute command: the canopy is resized
by the size laws (Sigma0 x sigma^2, Sigma_f = cd_final S; --cd0 sets Sigma0 = cd0 S instead).

``chute flysight``: find the opening in FlySight logs and fit the IPM to it.

One jump::

    chute flysight TRACK.CSV [--sensor SENSOR.CSV] [--weight '90 kg' --canopy 'Sabre 150'] --json

A folder of jumps, one of them the reference whose fitted K predicts the others (each with its
own v_ff and t_ep, the same K, Sigma0, Sigma_f, W and rho)::

    chute flysight DIR --reference DIR/jump1.CSV --json

A FlySight 2 ``TRACK.CSV`` found in the folder uses the ``SENSOR.CSV`` beside it.
"""

from __future__ import annotations

import argparse
import sys
from functools import partial

from chute.cli import common
from chute.errors import InputError


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute flysight``."""
    from chute import api
    from chute.flysight.report import DEFAULT_CD0

    default = partial(common.api_default, api.flysight)  # the library's default of a keyword

    p.add_argument("track", metavar="TRACK", help="FlySight 1/2 track CSV, or a folder of them")
    p.add_argument("--sensor", metavar="FILE", help="FlySight 2 SENSOR.CSV (IMU peak)")
    p.add_argument(
        "--reference", metavar="FILE", help="folder mode: jump whose K predicts the rest"
    )
    p.add_argument(
        "--speed",
        choices=("total", "vertical", "air"),
        help="speed fitted: 3-D ground speed (total, the default), velD (vertical), or 3-D "
        "minus free-fall wind (air)",
    )
    p.add_argument(
        "--half-width",
        metavar="Q",
        help=f"half-width of the differentiating window (default '{default('half_width')}')",
    )
    p.add_argument(
        "--leap-seconds",
        metavar="Q",
        help="GPS-UTC offset removed from the SENSOR $TIME clock (default "
        f"'{default('leap_seconds')}')",
    )
    g = common.add_scenario_options(
        p,
        only=(
            "canopy", "weight", "mass", "density", "altitude", "temperature_offset", "k",
            "sigma0", "sigma_f", "area", "cd_final",
        ),
        title="jumper and canopy (quantities with units; defaults: the paper's Sabre 150 "
        "reference deployment, density from the ISA at the deployment altitude)",
        help_for={
            "altitude": "altitude MSL for the ISA (default: hMSL)",
            "k": "hold K at this value (fit t_ep only)",
            "cd_final": "C_D(t_f) with --area (default: catalog, 2.5)",
        },
    )  # fmt: skip
    g.add_argument(
        "--cd0",
        metavar="X",
        help=f"Sigma0 = cd0 S with --area (default: the size law, {DEFAULT_CD0:.4g} for the Sabre 150)",
    )
    m = p.add_argument_group("model")
    m.add_argument(
        "--model",
        choices=("ipm", "sequence"),
        help="two-stage IPM (ipm, the default) or the whole-opening model (snatch, elastic lines, glide)",
    )
    m.add_argument("--canopy-mass", metavar="Q", help="--model sequence: canopy mass (3 kg)")
    m.add_argument("--line-frequency", metavar="Q", help="--model sequence: line mode (6 Hz)")
    m.add_argument("--line-damping", metavar="X", help="--model sequence: damping ratio (0.15)")
    m.add_argument("--glide-ratio", metavar="X", help="--model sequence: glide ratio (2.5)")
    m.add_argument(
        "--compare-models",
        choices=("default", "all", "none"),
        default=default("compare_models"),
        help="models compared on each jump (model_selection): default = IPM and power law; "
        "all = also the whole-opening sequence model (slow); none",
    )
    f = p.add_argument_group("folder mode")
    f.add_argument("--workers", type=int, metavar="N", help="processes (default: all cores)")
    common.add_scheduler_options(
        f,
        api.flysight,
        scheduler="run the jumps as Dask tasks on this cluster, e.g. tcp://h:8786 (its workers "
        "read the files at the same paths)",
    )
    f.add_argument(
        "--output",
        metavar="FILE",
        help="per-jump table, .csv or .parquet (one row a jump; renamed into place at the end)",
    )
    common.add_flag(
        f, "--resume", "with --output: skip the jumps it (or an interrupted run's journal) holds"
    )
    p.add_argument("--json", action="store_true", help="print the results as JSON on stdout")
    p.add_argument("--plot", metavar="FILE", help="write a plot of model and data (png, pdf, svg)")


def _say_defaults(d: dict) -> None:
    used = d.get("defaults_used") or []
    if used:
        msg = ", ".join(f"{k} ({d['sources'][k]})" for k in used)
        print(f"chute flysight: defaults used: {msg}", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    """Run ``chute flysight``: argparse -> :func:`chute.api.flysight` -> print and plot."""
    from chute import api

    common.check_outputs(args, plot="plot")
    result = api.flysight(**common.api_kwargs(args, api.flysight))
    out = result.to_dict()
    if "jumps" in out:
        reports = result.reports
        first = next((j for j in out["jumps"] if "error" not in j), None)
        if first is not None:
            _say_defaults(first)
    else:
        reports = [result]
        _say_defaults(out)
    if args.plot:
        if not reports:
            raise InputError("plot", "no jump was analysed: nothing to plot")
        common.save_plot(result, args.plot)
    if args.json:
        common.print_json(out)
    else:
        _print_text(out)
    return 0


def _row(d: dict) -> str:
    if "error" in d:
        return f"{d['file']}: {d['error']}"
    kf = (
        " (fixed)"
        if d["k_fixed"]
        else (
            f" +/- {d['k_sigma']:.2g}"
            if d["k_sigma"] is not None and d["k_sigma"] == d["k_sigma"]
            else " (uncertainty not determined)"
        )
    )
    imu = (
        f"IMU peak {d['imu_peak_g']:.2f} g, main {d['imu_main_peak_g_smoothed']:.2f} g "
        f"(model {d['model_main_peak_g_smoothed']:.2f} g)"
        if d["imu_peak_g"] == d["imu_peak_g"]
        else f"GNSS peak {d['a_max_g_gnss']:.2f} g (model {d['a_max_g_model_smoothed']:.2f} g)"
    )
    og = d.get("opening_g")
    if og is not None:
        what = {
            "imu_lowpass_0.25s": "IMU |f| 0.25 s mean peak",
            "imu_raw_main_peak": "raw IMU main peak",
        }.get(d["opening_g_basis"], "GNSS |f|")
        sd = "" if d.get("opening_g_sd") is None else f" +/- {d['opening_g_sd']:.2f}"
        if d.get("opening_g_raw") is not None:
            what += f", raw max {d['opening_g_raw']:.2f} g"
        imu = (
            f"opening g {og:.2f}{sd} g ({what}; model {d['model_opening_g']:.2f} g); other peaks: "
            + imu.replace("IMU peak", "raw IMU max incl. spike")
            .replace("main", "smoothed main")
            .replace("GNSS peak", "GNSS -d|V|/dt peak")
        )
        if d.get("plausible") is False:
            imu += f"; NOT PLAUSIBLE ({', '.join(d['plausibility']['failed'])})"
    head = (
        f"{d['file']} [{d['kind']}]\n  deployment {d['deployment_utc']}, opening "
        f"{d['opening_duration_s']:.2f} s, v_ff {d['v_ff_m_s']:.1f} m/s\n"
    )
    if d.get("described") is False:
        # issue 30: a fit that does not describe the main peak is no result: no K, no model peak
        what = (
            "raw IMU main peak" if d.get("opening_g_basis") == "imu_raw_main_peak" else "GNSS |f|"
        )
        og = d.get("opening_g")
        measured = f"opening g {og:.2f} g ({what}); " if og is not None else ""
        return (
            head + f"  {measured}NOT DESCRIBED by the model: {d.get('not_described')}\n"
            "  (no K or model peak reported for this jump; left out of predictions)"
        )
    return (
        head + f"  t_ep {d['t_ep_s']:.2f} s, v0 {d['v0_m_s']:.1f} m/s, K {d['k']:.3g}{kf}, R_p "
        f"{d['r_p']:.3g}, fit to {d['fitted_to']}\n  {imu}; model peak at {d['model_peak_at']}"
        + _attribution_line(d.get("attribution"))
        + _selection_line(d.get("model_selection"))
    )


def _attribution_line(att: dict | None) -> str:
    """The text line of a jump's attribution (why its opening g; empty without one)."""
    return f"\n  why this opening g: {att['text']}" if att else ""


def _selection_line(ms: dict | None) -> str:
    """One text line of a jump's model_selection (empty without one)."""
    if not ms:
        return ""
    parts = []
    for name, m in ms["models"].items():
        if "error" in m:
            parts.append(f"{name} failed ({m['error']})")
            continue
        peak = "reproduces" if m["reproduces_main_peak"] else "misses"
        bad = f", outside {'/'.join(m['outside_physical_ranges'])}" if not m["physical"] else ""
        parts.append(
            f"{name} BIC {m['bic']:.1f} ({peak} the main peak: {100 * m['peak_height_error']:+.0f}"
            f" %, {m['peak_time_error_s']:+.2f} s{bad})"
        )
    return f"\n  model selection: winner {ms['winner'] or 'none'}; " + "; ".join(parts)


def _print_prediction(p: dict) -> None:
    """The leave-one-out prediction's lines (scores against the jumper's own climatology)."""
    if not p.get("scores"):
        return
    m, c = p["scores"]["model"], p["scores"]["climatology"]
    sh, v0 = p["shrinkage"], p["v0_model"]
    print(
        f"prediction (leave-one-out, {p['n']} jumps): CRPS {m['crps_g']:.3f} g against "
        f"{c['crps_g']:.3f} g for the average of the other jumps (skill "
        f"{100 * p['crps_skill_vs_climatology']:+.1f} %); coverage of the 50 % and 90 % "
        f"intervals {m['coverage_50']:.2f} and {m['coverage_90']:.2f}; carried with exponent "
        f"{sh['beta_median']:.1f} (0: the average, 1: all of the carry) by "
        + ", ".join(f"{name} {n}" for name, n in sh.get("carries_used", {}).items() if n)
    )
    print(f"  v0 model: {v0['chosen']}: {v0['supported']}")


def _print_text(out: dict) -> None:
    if "deployment_utc" in out:
        rows = [out]
    else:
        # a folder's own population, when it has one, says why each opening g
        own = {a["file"]: a for a in (out.get("attribution") or {}).get("jumps", [])}
        rows = [{**d, "attribution": own[d["file"]]} if d["file"] in own else d
                for d in out["jumps"]]  # fmt: skip
    for d in rows:
        print(_row(d))
        for n in d.get("notes", []):
            print(f"  note: {n}")
    if "summary" in out:
        s = out["summary"]
        k = s["k"]
        print(
            f"summary: {s['n_analysed']} of {s['n_files']} analysed ({s['kinds']['free_fall']} "
            f"free fall, {s['kinds']['hop_and_pop']} hop-and-pop, {s['n_errors']} errors)"
        )
        if "n_described" in s:
            print(
                f"  described by the model {s['n_described']}, plausible {s['n_plausible']}, "
                f"usable for prediction {s['n_usable_for_prediction']} of {s['n_analysed']}"
            )
        if k.get("n"):
            print(
                f"  K median {k['median']:.3g} (IQR {k['p25']:.3g}-{k['p75']:.3g}, geometric sd "
                f"x{k['geometric_sd'] or float('nan'):.2f}, {k['n_at_bound']} at a bound)"
            )
        a = s["imu_peak_g"]
        if a.get("n"):
            print(f"  IMU peak median {a['median']:.2f} g ({a['min']:.2f}-{a['max']:.2f} g)")
        ms = s.get("model_selection") or {}
        if ms.get("n_compared"):
            dbic = ms["median_delta_bic_power_law_minus_ipm"]
            print(
                f"  model selection over {ms['n_compared']} jumps: wins "
                + ", ".join(f"{n} {c}" for n, c in ms["wins"].items())
                + f" (overall {ms['overall_winner'] or 'none'}); median BIC power law - IPM "
                + (f"{dbic:+.1f}" if dbic is not None else "n/a")
                + "; main peak reproduced: "
                + ", ".join(f"{n} {c}" for n, c in ms["reproduces_main_peak"].items())
            )
        for n in s.get("notes", []):
            print(f"  note: {n}")
    att = (out.get("attribution") or {}).get("reference")
    if att:
        who = (
            f"your {att['n']} usable jumps"
            if att["compared_with"] == "own"
            else "the " + att["description"].format(n=att["n"])
        )
        print(f"  why each opening g: against {who} (their medians; Shapley values of the IPM)")
    _print_prediction(out.get("prediction") or {})
    rc = out.get("reference_check")
    if rc:
        how = f" (chosen: {rc['why']})" if rc["mode"] == "auto" else ""
        print(f"reference: {rc['file']}{how}, opening g at the {rc['percentile']:.0f}th percentile")
        for w in rc["warnings"]:
            print(f"  warning: {w}; the intervals are widened to the population's")
    if "skill" in out:
        sk = out["skill"]
        print("  skill on the smoothed main peak (|f| - 1 g, mean over +/- half-width):")
        for name in ("model", "baseline_mean_of_others", "baseline_v_ff_squared"):
            e = sk[name]
            if e.get("n"):
                print(
                    f"  {name}: median |error| {e['median_abs_error_g']:.2f} g, mean "
                    f"{e['mean_abs_error_g']:.2f} g, correlation {e['correlation']}"
                )
        print(f"  model beats both baselines: {sk['beats_both_baselines']}")
        og = sk.get("opening_g") or {}
        if og.get("n"):
            print(
                f"  on the opening-g basis ({og['opening_g_basis']}, {og['n']} jumps): model "
                f"{og['model']['median_abs_error_g']:.2f} g, mean of others "
                f"{og['baseline_mean_of_others']['median_abs_error_g']:.2f} g, v_ff^2 "
                f"{og['baseline_v_ff_squared']['median_abs_error_g']:.2f} g (median |error|); "
                f"the model on the reference itself {og['reference_model_over_measured']:.2f}x "
                "its measured opening g"
            )
