"""``chute dispersion`` (Monte Carlo of a scenario) and ``chute design`` (inverse design).

Any scenario option may hold a distribution instead of a quantity, e.g.
``--weight "normal(205 lbf, 15 lbf)"``, ``--v-ff "uniform(150 ft/s, 190 ft/s)"``,
``--k "lognormal(0.08, 0.3)"`` (see :mod:`chute.studies.dispersion.distributions`).
"""

from __future__ import annotations

import argparse
import sys

from chute.cli.common import add_scenario_options, print_json, scenario_kwargs


def _common(p: argparse.ArgumentParser) -> None:
    add_scenario_options(p)
    p.add_argument(
        "--n",
        type=int,
        metavar="N",
        help="samples (dispersion: default 10000; design: per evaluation, default 100000)",
    )
    p.add_argument("--seed", type=int, metavar="S", help="seed (default 0)")
    p.add_argument(
        "--rank-correlation",
        action="append",
        metavar="A,B=RHO",
        help="Spearman rank correlation of two dispersed inputs, e.g. 'weight,v_ff=0.5' (repeat)",
    )
    p.add_argument("--config", metavar="FILE.toml", help="scenario/n/seed/limits from a TOML file")
    p.add_argument("--chunk-size", type=int, metavar="N", help="samples per chunk (2^20)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def register(sub) -> None:
    """Add the ``dispersion`` and ``design`` subcommands."""
    p = sub.add_parser(
        "dispersion",
        help="Monte Carlo of a scenario whose options hold distributions",
        description="Percentiles of a_max, t_max, t_f, opening time and altitude loss, "
        "P(a_max > limit) with 95% Wilson intervals, the share of early-pressurization peaks and "
        "Sobol' indices of a_max, over N samples of a scenario whose options may hold "
        "distributions: normal(mean, sd), uniform(lo, hi), lognormal(median, log_sd), "
        "triangular(lo, mode, hi), empirical(FILE, COLUMN[, UNIT]), flysight(FILE.json); "
        "truncate with lo=Q, hi=Q.",
    )
    _common(p)
    p.add_argument("--limit", action="append", metavar="A", help="exceedance limit, e.g. '5 g'")
    p.add_argument("--plot", metavar="FILE", help="PNG: histogram, exceedance, sensitivity")
    p.add_argument(
        "--sensitivity-n",
        type=int,
        metavar="N",
        help="base sample of the Sobol' indices (2^14; N (d+2) solves; 0 skips)",
    )
    p.add_argument(
        "--human-n",
        type=int,
        metavar="N",
        help="human-factors metrics over the first min(N, this) samples (500; ~10 ms each; 0 skips)",
    )
    p.add_argument(
        "--no-altitude-loss",
        action="store_true",
        help="skip the altitude loss (the distance series of the solve, ~10 %% of its time)",
    )
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler, e.g. tcp://h:8786")
    p.add_argument("--scheduler-timeout", metavar="Q", default="30 s", help="time to connect")
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bar on stderr (default: only on a terminal)",
    )
    p.set_defaults(func=run_dispersion_cmd)

    d = sub.add_parser(
        "design",
        help="the value of one design variable at which a target on a_max is just met",
        description="Vary one variable over a range and find, by a monotonicity-checked scan and "
        "brentq, where a_max (single scenario) or a percentile of it (under distributions) meets "
        "the target.",
    )
    _common(d)
    d.add_argument(
        "--vary",
        required=True,
        choices=["sigma0", "slider_area", "slider_mass", "v_ff", "weight", "altitude"],
    )
    d.add_argument("--range", required=True, metavar="LO,HI", help="e.g. '150 ft/s,220 ft/s'")
    d.add_argument(
        "--target", required=True, metavar="T", help="'a_max <= 4 g' or 'p99(a_max) <= 4 g'"
    )
    d.add_argument(
        "--slider-mass-ref",
        metavar="Q",
        help="slider mass at which the scenario's K holds (with --vary slider_mass)",
    )
    d.set_defaults(func=run_design_cmd)


def _spec(args, n_default: int):
    from chute.studies.dispersion import inputs as di

    cfg = di.load_config(args.config) if args.config else {}
    scenario = {k: str(v) for k, v in dict(cfg.get("scenario", {})).items()}
    scenario.update(scenario_kwargs(args))
    n = args.n if args.n is not None else int(cfg.get("n", n_default))
    seed = args.seed if args.seed is not None else int(cfg.get("seed", 0))
    limits = list(getattr(args, "limit", None) or cfg.get("limits", []))
    rc = args.rank_correlation or cfg.get("rank_correlation")
    spec = di.spec_from_scenario(
        scenario,
        n=n,
        seed=seed,
        limits=limits,
        rank_correlation=rc,
        altitude_loss=not getattr(args, "no_altitude_loss", False),
    )
    chunk = args.chunk_size if args.chunk_size is not None else cfg.get("chunk_size")
    return spec, chunk, cfg, scenario


def run_dispersion_cmd(args: argparse.Namespace) -> int:
    """Run ``chute dispersion``."""
    spec, _, _, _ = _spec(args, 10_000)
    if args.plot:
        from chute.io.atomic import atomic_path

        with atomic_path(args.plot, "--plot"):  # refuse an unwritable folder before the run
            pass
    show = sys.stderr.isatty() if args.progress is None else args.progress
    bar = None
    if show:
        from tqdm import tqdm

        bar = tqdm(total=spec.n, unit="sample", unit_scale=True, file=sys.stderr)
    try:
        res = dispersion_result(args, progress=bar.update if bar else None)
    finally:
        if bar is not None:
            bar.close()
    if args.plot:
        from chute.plotting.dispersion import save_dispersion_figure

        save_dispersion_figure(res, args.plot)
    if args.json:
        print_json(res.to_dict())
    else:
        print("\n".join(summary_lines(res)))
    return 0


def dispersion_result(args: argparse.Namespace, progress=None, keep_values: bool | None = None):
    """The :class:`chute.studies.dispersion.run` result of the parsed ``chute dispersion`` options."""
    from chute.errors import InputError
    from chute.studies.dispersion.run import run_dispersion
    from chute.studies.dispersion.spec import DEFAULT_CHUNK, DEFAULT_SENSITIVITY_N
    from chute.units import parse_quantity

    spec, chunk, cfg, _ = _spec(args, 10_000)
    chunk = int(chunk or DEFAULT_CHUNK)
    if chunk < 1:
        raise InputError("--chunk-size", f"must be >= 1, got {chunk}")
    sens = (
        args.sensitivity_n
        if args.sensitivity_n is not None
        else int(cfg.get("sensitivity_n", DEFAULT_SENSITIVITY_N))
    )
    if sens < 0:
        raise InputError("--sensitivity-n", f"must be >= 0, got {sens}")
    human_n = args.human_n if args.human_n is not None else cfg.get("human_n")
    timeout = parse_quantity(args.scheduler_timeout, "--scheduler-timeout", "time")
    return run_dispersion(
        spec,
        chunk_size=chunk,
        scheduler=args.scheduler,
        progress=progress,
        sensitivity_n=sens,
        timeout=timeout,
        keep_values=bool(args.plot) if keep_values is None else keep_values,
        human_n=None if human_n is None else int(human_n),
    )


def summary_lines(res) -> list[str]:
    """Readable summary of a :class:`~chute.studies.dispersion.run.DispersionResult`."""
    c, p = res.counts, res.percentiles
    a = p["a_max_g"]
    lines = [
        "a_max percentiles (g): "
        + ", ".join(f"p{k} {v:.3f}" for k, v in a.items())
        + f"   [{c['ok']} of {c['samples']} samples solved, seed {res.spec.seed}]"
    ]
    for name, unit in (
        ("t_max_s", "s"),
        ("t_f_s", "s"),
        ("opening_time_s", "s"),
        ("altitude_loss_m", "m"),
    ):
        lines.append(
            f"  {name:<16}" + ", ".join(f"p{k} {v:.4g}" for k, v in p[name].items()) + f" {unit}"
        )
    for e in res.exceedance:
        lines.append(
            f"P(a_max > {e['limit_g']:g} g) = {e['p']:.4g} (95% {e['ci_low']:.4g}-"
            f"{e['ci_high']:.4g}; {e['count']} of {e['n']})"
        )
    if res.peak_at_line_stretch_fraction is not None:
        lines.append(
            f"peak at line stretch (early pressurization) in "
            f"{100 * res.peak_at_line_stretch_fraction:.3g}% of samples"
        )
    for name, s in res.sensitivity.items():
        lines.append(
            f"  Sobol {name:<14} first order {s['first_order']:.3f} +- "
            f"{s['first_order_se']:.3f}, total {s['total']:.3f} +- {s['total_se']:.3f}"
        )
    h = res.human
    if h is not None:
        lines.append(f"human factors (first {h['n'] + h['failed']} samples, {h['n']} solved):")
        for name in ("peak_g", "time_above_3g_s", "time_above_5g_s", "onset_rate_g_s", "dri"):
            lines.append(
                f"  {name:<16}"
                + ", ".join(f"p{k} {v:.4g}" for k, v in h[name].items() if v is not None)
            )
    return lines


def _unit_formatter(text: str, dim: str):
    """SI -> string in the unit the user wrote on the range's upper bound."""
    from chute.core.constants import G0
    from chute.units import DIMENSIONS, ureg

    reg = ureg()
    q = reg.Quantity(text.strip())
    unit_text = text.strip()[len(text.strip().split()[0]) :].strip() or str(q.units)
    si = DIMENSIONS[dim][0]

    def fmt(v: float) -> str:
        x = (
            reg.Quantity(v / G0, "kg")
            if dim == "force" and q.check("[mass]")
            else reg.Quantity(v, si)
        )
        return f"{x.to(q.units).magnitude:.6g} {unit_text}"

    return fmt


def run_design_cmd(args: argparse.Namespace) -> int:
    """Run ``chute design``."""
    from chute.errors import InputError
    from chute.studies.dispersion import design as ds
    from chute.studies.dispersion.inputs import value_parser

    spec, chunk, _, scenario = _spec(args, 100_000)
    fixed_by = {"altitude": "density", "sigma0": "slider_area", "slider_area": "sigma0"}
    other = fixed_by.get(args.vary)
    if other and scenario.get(other) is not None:
        raise InputError("--vary", f"{args.vary} varies; do not give --{other.replace('_', '-')}")
    dim = ds.VARIABLES[args.vary]
    parts = [s.strip() for s in args.range.split(",")]
    if len(parts) != 2:
        raise InputError("--range", f"expected 'LO,HI' with units, got {args.range!r}")
    parse = value_parser(
        {
            "force": "weight",
            "mass": "mass",
            "area": "sigma0",
            "speed": "v_ff",
            "length": "altitude",
        }[dim]
    )
    lo, hi = (parse(s, "--range") for s in parts)
    target = ds.parse_target(args.target)
    ref = None
    if args.slider_mass_ref is not None:
        ref = value_parser("mass")(args.slider_mass_ref, "--slider-mass-ref")
    factor = 6.5
    if scenario.get("sigma0_factor") is not None:
        from chute.units import parse_dimensionless

        factor = parse_dimensionless(scenario["sigma0_factor"], "--sigma0-factor")
    else:
        from chute.catalog import defaults

        factor = defaults()["sigma0_over_slider_area"]
    res = ds.design(
        spec,
        args.vary,
        lo,
        hi,
        target,
        slider_mass_ref=ref,
        sigma0_factor=factor,
        unit=_unit_formatter(parts[1], dim),
        chunk_size=chunk,
    )
    if args.json:
        print_json(res.to_dict())
    else:
        side = {"below": "at most", "above": "at least"}[res.feasible_side]
        note = " (the whole range meets the target)" if res.limited_by_range else ""
        print(
            f"{args.vary} {side} {res.value} meets {target.text!r}: {target.key} "
            f"{res.metric_g:.4f} g (residual {res.residual:.2g} g, {res.evaluations} "
            f"evaluations){note}"
        )
    return 0
