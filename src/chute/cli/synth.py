"""Write a synthetic riser-load CSV of one opening, and its truth JSON.

Generate a riser-load record from known parameters: snatch pulse, early pressurization at
Sigma0, the IPM slider descent, a line/riser spring-damper (natural frequency f_n, damping zeta)
driven by the model drag with a stochastic fluctuation, and Gaussian sensor noise. Writes
OUT.csv and OUT.truth.json.

``chute synth``: argparse -> :func:`chute.api.synth` -> write and print.

A synthetic riser-load jump (``OUT.csv`` and ``OUT.truth.json``), or with ``--flysight DIR``
synthetic FlySight 2 jumps.
"""

from __future__ import annotations

import argparse
from functools import partial

from chute.cli import common


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute synth``."""
    from chute import api

    default = partial(common.api_default, api.synth)  # the library's default of a keyword

    p.add_argument("out", metavar="OUT.csv", nargs="?", help="output CSV (riser loads)")
    p.add_argument(
        "--flysight",
        metavar="DIR",
        help="write synthetic FlySight 2 jumps instead (TRACK.CSV + SENSOR.CSV + truth.json in "
        "DIR, or in DIR/jump_NNN with --n; seeded, with real-log artefacts)",
    )
    p.add_argument(
        "--n", type=int, metavar="N", help=f"with --flysight: jumps (default {default('n')})"
    )
    p.add_argument(
        "--same-canopy",
        action="store_true",
        help="with --flysight: one jumper and canopy (W, Sigma0, Sigma_f, K) for all the jumps",
    )
    p.add_argument(
        "--kind",
        choices=("free_fall", "hop_and_pop"),
        help="with --flysight: the kind of jump (default: 60/40 at random)",
    )
    p.add_argument(
        "--population",
        choices=("default", "real"),
        help="with --flysight: which population of jumps; 'real' is built to issue 21's "
        f"statistics of real openings (default {default('population')})",
    )
    p.add_argument(
        "--imu-rate",
        metavar="Q",
        help="with --flysight: the IMU's sample rate, e.g. '416 Hz' (newer FlySight 2 firmware; "
        "default ~13 Hz, older firmware); the same seed is the same jump at every rate",
    )
    common.add_scenario_options(p, include_v0=False, without=("dsigma0",))
    p.add_argument("--rate", metavar="Q", help=f"sample rate (default {default('rate')})")
    p.add_argument("--noise", metavar="Q", help=f"sensor noise sigma (default {default('noise')})")
    p.add_argument("--f-n", metavar="Q", help=f"line natural frequency (default {default('f_n')})")
    p.add_argument("--zeta", metavar="Z", help=f"line damping ratio (default {default('zeta')})")
    p.add_argument(
        "--fluctuation",
        metavar="X",
        help=f"relative rms of the drag fluctuation (default {default('fluctuation')})",
    )
    p.add_argument("--snatch", metavar="Q", help="snatch pulse height (default: the weight)")
    p.add_argument("--payload-mass", metavar="Q", help="mass on the risers (default total mass)")
    p.add_argument("--seed", type=int, help=f"random seed (default {default('seed')})")
    p.add_argument(
        "--units",
        choices=("lbf", "N"),
        help=f"force unit of the CSV (default {default('units')})",
    )
    p.add_argument(
        "--hand-switch", action="store_true", default=None, help="record a hand-switch channel"
    )
    p.add_argument(
        "--switch-delay",
        metavar="Q",
        help=f"jumper's hand-switch reaction delay (default {default('switch_delay')})",
    )
    p.add_argument("--json", action="store_true", help="print the truth as JSON")


def run(args: argparse.Namespace) -> int:
    """Run ``chute synth``: argparse -> :func:`chute.api.synth` -> print."""
    from chute import api

    kw = common.api_kwargs(args, api.synth)
    if args.flysight is not None:
        if args.out is not None:
            from chute.errors import InputError

            raise InputError("flysight", "writes a folder: give --flysight without OUT.csv")
        kw.update(output=args.flysight, format="flysight")
    elif args.out is not None:
        kw["output"] = args.out
    r = api.synth(**kw)
    if args.flysight is not None:
        if args.json:
            common.print_json(r.to_dict())
        else:
            for t in r.jumps:
                print(
                    f"wrote {t['folder']}: {t['kind']}, v_ff {t['v_ff']:.1f} m/s, IMU peak "
                    f"{t['imu_peak_g']:.2f} g (seed {t['seed']})"
                )
        return 0
    common.print_warnings(r.warnings, "synth")
    if args.json:
        common.print_json(r.to_dict())
    else:
        t = r.jump.truth
        print(
            f"wrote {r.file} and {r.truth_file}: K {t['k']:.4g}, v0 {t['v0_m_s']:.2f} m/s, t_ep "
            f"{t['t_ep_s']:.3f} s, a_max {t['a_max_g']:.2f} g at t_max {t['t_max_s']:.3f} s"
        )
    return 0
