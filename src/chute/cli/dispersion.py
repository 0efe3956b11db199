"""Monte Carlo of a scenario whose options hold distributions.

Percentiles of a_max, t_max, t_f, opening time and altitude loss, P(a_max > limit) with 95%
Wilson intervals, the share of early-pressurization peaks and Sobol' indices of a_max, over N
samples of a scenario whose options may hold distributions: normal(mean, sd), uniform(lo, hi),
lognormal(median, log_sd), triangular(lo, mode, hi), empirical(FILE, COLUMN[, UNIT]),
flysight(FILE.json); truncate with lo=Q, hi=Q.

``chute dispersion``: a Monte Carlo of a scenario (:func:`chute.api.dispersion`).

Any scenario option may hold a distribution instead of a quantity, e.g.
``--weight "normal(205 lbf, 15 lbf)"``, ``--v-ff "uniform(150 ft/s, 190 ft/s)"``,
``--k "lognormal(0.08, 0.3)"`` (see :mod:`chute.studies.dispersion.distributions`).
"""

from __future__ import annotations

import argparse

from chute import api
from chute.cli import common


def add_study_options(p: argparse.ArgumentParser, func) -> None:
    """The options ``chute dispersion`` and ``chute design`` share (defaults from ``func``)."""
    common.add_scenario_options(p)
    p.add_argument(
        "--n", type=int, metavar="N", help=f"samples (default {common.api_default(func, 'n')})"
    )
    p.add_argument(
        "--seed", type=int, metavar="S", help=f"seed (default {common.api_default(func, 'seed')})"
    )
    p.add_argument(
        "--rank-correlation",
        action="append",
        metavar="A,B=RHO",
        help="Spearman rank correlation of two dispersed inputs, e.g. 'weight,v_ff=0.5' (repeat)",
    )
    p.add_argument("--config", metavar="FILE.toml", help="scenario/n/seed/limits from a TOML file")
    p.add_argument(
        "--chunk-size",
        type=int,
        metavar="N",
        help=f"samples per chunk (default {common.api_default(func, 'chunk_size')})",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute dispersion``."""
    func = api.dispersion
    add_study_options(p, func)
    p.add_argument("--limit", action="append", metavar="A", help="exceedance limit, e.g. '5 g'")
    p.add_argument("--plot", metavar="FILE", help="PNG: histogram, exceedance, sensitivity")
    p.add_argument(
        "--sensitivity-n",
        type=int,
        metavar="N",
        help=f"base sample of the Sobol' indices (default {common.api_default(func, 'sensitivity_n')}; "
        "N (d+2) solves; 0 skips)",
    )
    p.add_argument(
        "--human-n",
        type=int,
        metavar="N",
        help="human-factors metrics over the first min(N, this) samples (default "
        f"{common.api_default(func, 'human_n')}; ~10 ms each; 0 skips)",
    )
    p.add_argument(
        "--no-altitude-loss",
        dest="altitude_loss",
        action="store_false",
        default=None,
        help="skip the altitude loss (the distance series of the solve, ~10 %% of its time)",
    )
    common.add_scheduler_options(p, func)


def run(args: argparse.Namespace) -> int:
    """Run ``chute dispersion``."""
    common.check_outputs(args, plot="plot")  # refuse an unwritable folder before the run
    res = api.dispersion(**common.api_kwargs(args, api.dispersion))
    if args.plot:
        common.save_plot(res, args.plot)
    if args.json:
        common.print_json(res)
    else:
        print("\n".join(summary_lines(res)))
    return 0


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
