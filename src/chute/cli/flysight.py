"""``chute flysight``: find the opening in FlySight logs and fit the IPM to it.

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
from pathlib import Path

from chute.errors import ChuteError, InputError

DEFAULT_CD0 = 20.0 / 150.0  # Sigma0 / S of the paper's Sabre 150 reference set (20 ft^2 / 150 ft^2)


def register(subparsers) -> None:
    """Add the ``flysight`` command."""
    p = subparsers.add_parser(
        "flysight",
        help="find the opening in FlySight logs and fit t_ep, v0 and K",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument("path", metavar="TRACK", help="FlySight 1/2 track CSV, or a folder of them")
    p.add_argument("--sensor", metavar="FILE", help="FlySight 2 SENSOR.CSV (IMU peak)")
    p.add_argument(
        "--reference", metavar="FILE", help="folder mode: jump whose K predicts the rest"
    )
    p.add_argument(
        "--speed",
        choices=("total", "vertical", "air"),
        default="total",
        help="speed fitted: 3-D ground speed (default), velD, or 3-D minus free-fall wind",
    )
    p.add_argument(
        "--half-width",
        metavar="Q",
        default="0.25 s",
        help="half-width of the differentiating window (default '0.25 s')",
    )
    p.add_argument(
        "--leap-seconds",
        metavar="Q",
        default="0 s",
        help="GPS-UTC offset removed from the SENSOR $TIME clock (default '0 s')",
    )
    g = p.add_argument_group(
        "jumper and canopy (quantities with units; defaults: the paper's "
        "Sabre 150 reference deployment, density from the ISA at the "
        "deployment altitude)"
    )
    g.add_argument("--canopy", metavar="NAME", help="catalog canopy (see 'chute canopies')")
    g.add_argument("--weight", metavar="Q", help="total suspended weight, e.g. '205 lbf', '93 kg'")
    g.add_argument("--mass", metavar="Q", help="total mass (default weight / 9.80665 m/s^2)")
    air = g.add_mutually_exclusive_group()
    air.add_argument("--density", metavar="Q", help="air density, e.g. '1.1 kg/m^3'")
    air.add_argument("--altitude", metavar="Q", help="altitude MSL for the ISA (default: hMSL)")
    g.add_argument("--temperature-offset", metavar="Q", help="ISA temperature deviation, '10 K'")
    g.add_argument("--sigma0", metavar="Q", help="drag area before slider descent, e.g. '20 ft^2'")
    g.add_argument("--sigma-f", metavar="Q", help="drag area at the end of slider descent")
    g.add_argument(
        "--area", metavar="Q", help="canopy area S: Sigma0 = cd0 S, Sigma_f = cd_final S"
    )
    g.add_argument("--cd0", metavar="X", help=f"Sigma0 / S with --area (default {DEFAULT_CD0:.4g})")
    g.add_argument("--cd-final", metavar="X", help="C_D(t_f) with --area (default: catalog, 2.5)")
    g.add_argument("--k", metavar="K", help="hold K at this value (fit t_ep only)")
    p.add_argument("--json", action="store_true", help="print the results as JSON on stdout")
    p.add_argument("--plot", metavar="FILE", help="write a plot of model and data (png, pdf, svg)")
    p.set_defaults(func=run_flysight)


def _fixed_inputs(args, altitude_m: float, density: float | None = None):
    """Weight, density, Sigma0, Sigma_f from the options; returns (FixedInputs, sources)."""
    from chute.analysis.flysight_fit import FixedInputs
    from chute.catalog import defaults
    from chute.cli.common import resolve_args
    from chute.units import parse_dimensionless, parse_quantity

    if args.area is not None and (args.sigma0 is not None or args.sigma_f is not None):
        raise InputError("--area", "give --area (with --cd0/--cd-final) or --sigma0/--sigma-f")
    if args.area is None and (args.cd0 is not None or args.cd_final is not None):
        raise InputError("--cd0", "--cd0 and --cd-final need --area")
    over = {}
    src_extra = {}
    if args.area is not None:
        area = parse_quantity(args.area, "--area", "area")
        cd0 = DEFAULT_CD0 if args.cd0 is None else parse_dimensionless(args.cd0, "--cd0")
        cdf = (
            defaults()["cd_final"]
            if args.cd_final is None
            else parse_dimensionless(args.cd_final, "--cd-final")
        )
        over = {"sigma0": f"{cd0 * area!r} m^2", "sigma_f": f"{cdf * area!r} m^2"}
        src_extra = {"sigma0": f"--area x cd0 {cd0:.4g}", "sigma_f": f"--area x cd_final {cdf:g}"}
    if density is not None:
        over["density"] = f"{density!r} kg/m^3"
    elif args.density is None and args.altitude is None:
        over["altitude"] = f"{altitude_m!r} m"
    res = resolve_args(args, **over)
    keep = ("canopy", "weight", "mass", "density", "sigma0", "sigma_f")
    sources = {k: v for k, v in res.sources.items() if k in keep}
    sources.update(src_extra)
    if density is not None:
        sources["density"] = "the reference jump's"
    elif args.density is None and args.altitude is None:
        sources["density"] = f"ISA at the deployment hMSL {altitude_m:.0f} m"
    p = res.params
    return FixedInputs(p.weight, p.density, p.sigma0, p.sigma_f, p.mass), sources, res.canopy


def _jump_dict(j, sources: dict, canopy: str) -> dict:
    from chute.analysis.flysight_fit import match_report
    from chute.io.flysight import utc_iso

    op, f, h = j.opening, j.fit, j.fit.history
    skipped = list(j.track.skipped) + (list(j.imu.skipped) if j.imu is not None else [])
    d = {
        "file": j.track.path,
        "format": j.track.format,
        "firmware": j.track.firmware,
        "deployment_utc": utc_iso(op.t_deploy),
        "line_stretch_utc": utc_iso(f.t_ls),
        "end_of_opening_utc": utc_iso(op.t_end),
        "v_ff_m_s": f.v_ff,
        "t_ep_s": f.t_ep,
        "t_ep_sigma_s": f.sigma_t_ep,
        "v0_m_s": f.v0,
        "v0_sigma_m_s": f.sigma_v0,
        "k": f.k,
        "k_sigma": f.sigma_k,
        "k_fixed": f.k_fixed,
        "corr_t_ep_k": f.corr_t_ep_k,
        "t_ls_sigma_s": f.sigma_t_ls,
        "a_max_g_model": j.a_max_g_model,
        "a_max_g_model_slider_descent": h.slider_descent.a_max_g,
        "a_max_g_model_smoothed": j.a_max_g_model_smoothed,
        "a_max_g_measured": j.a_max_g_measured,
        "a_max_g_measured_source": "IMU |f| - 1 g" if j.imu is not None else "GNSS -d|V|/dt",
        "a_max_g_gnss": j.a_max_g_gnss,
        "a_max_g_imu": j.a_max_g_imu,
        "a_max_g_imu_raw": j.a_max_g_imu_raw,
        "imu_gnss_lag_s": j.imu_lag,
        "opening_duration_s": op.duration,
        "model_opening_duration_s": h.t_end,
        "model_slider_descent_s": h.slider_descent.t_f,
        "speed_fitted": op.speed_kind,
        "fit_rms_m_s": f.rms,
        "fit_points": f.n_points,
        "free_fall_a_rms_g": op.free_fall_a_rms_g,
        "altitude_m": op.altitude_m,
        "smoothing": f"slope of a line over +/- {op.half_width:g} s (GNSS); mean over "
        f"+/- {op.half_width:g} s (IMU)",
        "canopy": canopy,
        "inputs": {
            "weight_n": f.canopy.weight,
            "density_kg_m3": f.canopy.density,
            "sigma0_m2": f.canopy.sigma0,
            "sigma_f_m2": f.canopy.sigma_f,
        },
        "sources": sources,
        "skipped_rows": {
            "track": len(j.track.skipped),
            "sensor": len(j.imu.skipped) if j.imu is not None else 0,
            "examples": [f"line {s.line}: {s.reason}" for s in skipped[:5]],
        },
        "notes": list(op.notes),
    }
    if h.t_end > op.duration + 0.5:
        d["notes"].append(
            f"the model's opening ({h.t_end:.2f} s) outlasts the window fitted "
            f"({op.duration:.2f} s): the data constrain only the first part of slider descent"
        )
    if h.t[int(h.a_g.argmax())] < f.t_ep:
        d["notes"].append(
            "the model's peak is in early pressurization (1/2 rho Sigma0 v_ff^2 at line stretch), "
            "not in slider descent: the IPM does not give this opening shock (check Sigma0)"
        )
    d.update({k: v for k, v in match_report(j).items() if k.startswith(("t_max", "good"))})
    return d


def _say_defaults(sources: dict) -> None:
    used = sorted(k for k, v in sources.items() if v == "reference scenario" or "catalog" in v)
    if used:
        msg = ", ".join(f"{k} ({sources[k]})" for k in used)
        print(f"chute flysight: defaults used: {msg}", file=sys.stderr)


def _tracks_in(folder: Path) -> list[Path]:
    files = sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix.lower() == ".csv")
    return [p for p in files if p.name.upper() not in ("SENSOR.CSV", "EVENT.CSV")]


def _analyse(path: Path, args, sensor: Path | None, k=None, density=None, half_width=0.25):
    from chute.analysis.flysight import detect_opening
    from chute.analysis.flysight_fit import analyse_jump
    from chute.io.flysight import read_sensor, read_track
    from chute.units import parse_dimensionless, parse_quantity

    track = read_track(path, "track" if args.reference is None else str(path))
    imu = None
    if sensor is not None:
        leap = parse_quantity(args.leap_seconds, "--leap-seconds", "time")
        imu = read_sensor(sensor, leap, "--sensor")
    op = detect_opening(track, args.speed, half_width=half_width)
    fixed, sources, canopy = _fixed_inputs(args, op.altitude_m, density)
    if k is None and args.k is not None:
        k = parse_dimensionless(args.k, "--k")
    j = analyse_jump(track, fixed, imu, speed=args.speed, k=k, half_width=half_width, opening=op)
    return j, sources, canopy


def run_flysight(args: argparse.Namespace) -> int:
    """Run ``chute flysight``; returns the exit status."""
    from chute.cli.common import print_json
    from chute.units import parse_quantity

    path = Path(args.path)
    hw = parse_quantity(args.half_width, "--half-width", "time")
    if not 0.05 <= hw <= 2.0:
        raise InputError("--half-width", f"must be between 0.05 s and 2 s, got {hw:g} s")
    if not path.exists():
        raise InputError("track", f"{str(path)!r} does not exist")
    jumps = []
    if path.is_file():
        if args.reference is not None:
            raise InputError("--reference", "needs a folder of jumps as TRACK")
        sensor = Path(args.sensor) if args.sensor else None
        j, sources, canopy = _analyse(path, args, sensor, half_width=hw)
        jumps.append(j)
        _say_defaults(sources)
        out = _jump_dict(j, sources, canopy)
    else:
        if args.sensor is not None:
            raise InputError(
                "--sensor", "in folder mode the SENSOR.CSV beside each TRACK.CSV is used"
            )
        out, jumps = _run_folder(path, args, hw)
    if args.plot:
        _plot(jumps, args.plot)
    if args.json:
        print_json(out)
    else:
        _print_text(out)
    return 0


def _sensor_beside(p: Path) -> Path | None:
    s = p.with_name("SENSOR.CSV")
    return s if p.name.upper() == "TRACK.CSV" and s.exists() else None


def _run_folder(folder: Path, args, hw: float):
    files = _tracks_in(folder)
    if not files:
        raise InputError("track", f"no FlySight CSV files in {str(folder)!r}")
    if args.reference is None:
        results = []
        jumps = []
        for p in files:
            try:
                j, sources, canopy = _analyse(p, args, _sensor_beside(p), half_width=hw)
            except ChuteError as exc:
                results.append({"file": str(p), "error": str(exc)})
                continue
            jumps.append(j)
            results.append(_jump_dict(j, sources, canopy))
        return {"jumps": results}, jumps
    ref_path = Path(args.reference)
    if not ref_path.is_file():
        raise InputError("--reference", f"{str(ref_path)!r} is not a file")
    ref, sources, canopy = _analyse(ref_path, args, _sensor_beside(ref_path), half_width=hw)
    _say_defaults(sources)
    out = {"reference": _jump_dict(ref, sources, canopy), "predictions": []}
    jumps = [ref]
    for p in files:
        if p.resolve() == ref_path.resolve():
            continue
        try:
            j, src, _ = _analyse(
                p,
                args,
                _sensor_beside(p),
                k=ref.fit.k,
                density=ref.fit.canopy.density,
                half_width=hw,
            )
        except ChuteError as exc:
            out["predictions"].append({"file": str(p), "error": str(exc)})
            continue
        jumps.append(j)
        out["predictions"].append(_jump_dict(j, src, canopy))
    return out, jumps


def _plot(jumps, target: str) -> None:
    from chute.io.atomic import atomic_path
    from chute.plotting.flysight import plot_jumps

    fmt = Path(target).suffix.lower().lstrip(".") or "png"
    if fmt not in ("png", "pdf", "svg"):
        raise InputError("--plot", f"unknown image type {fmt!r}; use .png, .pdf or .svg")
    fig = plot_jumps(jumps)
    with atomic_path(target, "--plot") as tmp:
        fig.savefig(tmp, format=fmt, dpi=120)


def _print_text(out: dict) -> None:
    rows = (
        [out]
        if "deployment_utc" in out
        else ([out["reference"]] + out["predictions"] if "reference" in out else out["jumps"])
    )
    for d in rows:
        if "error" in d:
            print(f"{d['file']}: {d['error']}")
            continue
        kf = " (fixed)" if d["k_fixed"] else f" +/- {d['k_sigma']:.2g}"
        print(
            f"{d['file']}\n  deployment {d['deployment_utc']}, opening {d['opening_duration_s']:.2f} s,"
            f" v_ff {d['v_ff_m_s']:.1f} m/s ({d['speed_fitted']} speed)\n"
            f"  t_ep {d['t_ep_s']:.2f} +/- {d['t_ep_sigma_s']:.2f} s, v0 {d['v0_m_s']:.1f} m/s, "
            f"K {d['k']:.3g}{kf}, fit RMS {d['fit_rms_m_s']:.2f} m/s\n"
            f"  a_max model {d['a_max_g_model']:.2f} g (smoothed {d['a_max_g_model_smoothed']:.2f} g),"
            f" measured {d['a_max_g_measured']:.2f} g ({d['a_max_g_measured_source']}), "
            f"good match: {d['good_match']}"
        )
        for n in d["notes"]:
            print(f"  note: {n}")
