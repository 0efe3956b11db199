"""``chute scaling`` and ``chute universal`` (size and K scaling: :mod:`chute.cli.size_scaling`).

Thin argparse front ends of :mod:`chute.studies.scaling.fit` and :mod:`chute.core.universal`.
Heavy imports (numpy, scipy, pandas, matplotlib) happen inside the command functions.
"""

from __future__ import annotations

import argparse
import sys

from chute.errors import InputError


def _add_scaling(sub) -> None:
    p = sub.add_parser(
        "scaling",
        help="fit Eqs. 11-13 (a_max, t_max vs R_p) over a sweep; compare with the paper",
        description="Fit a_max/g = c R_p^e and t_max g/v0 = c' R_p^e' (log-log least squares) over "
        "a sweep of IPM designs, derive v0 = c'' R_p^e'' a_max t_max (Eq. 13), and print the "
        "paper's published fits beside them.",
    )
    p.add_argument(
        "--input", metavar="SWEEP", help="sweep file (.csv or .parquet from chute sweep)"
    )
    p.add_argument("--n", type=int, default=2000, help="designs of the own sweep (default 2000)")
    p.add_argument("--seed", type=int, default=1, help="seed of the own sweep (default 1)")
    p.add_argument(
        "--all-peaks",
        action="store_true",
        help="also use lanes whose peak is at the start or the end of slider descent",
    )
    p.add_argument("--json", action="store_true", help="print JSON to stdout")
    p.add_argument("--plot", metavar="FILE", help="draw Fig. 9 (log-log cloud and fits) to FILE")
    p.set_defaults(func=run_scaling)


#: Largest own sweep of ``chute scaling`` (held in memory).
MAX_OWN_SWEEP = 2 * 10**6


def _own_sweep(n: int, seed: int):
    """The random designs of ``chute sweep --n N --seed S`` (default ranges), batch-solved."""
    import numpy as np

    from chute.studies.sweep import make_spec, solve_chunk

    if n < 3 or n > MAX_OWN_SWEEP:
        raise InputError(
            "--n", f"needs 3 to {MAX_OWN_SWEEP:g} designs, got {n} (for more: chute sweep, --input)"
        )
    d = dict(solve_chunk(make_spec(n=n, seed=seed), 0, n))
    d["ok"] = np.asarray(d["status"]) == 0
    return d, "chute.studies.sweep default ranges, chute.core.batch.solve_batch"


def _read_sweep(path: str):
    import numpy as np

    from chute.errors import InputError as IE

    try:
        import pandas as pd

        df = pd.read_parquet(path) if path.lower().endswith(".parquet") else pd.read_csv(path)
    except FileNotFoundError:
        raise IE("--input", f"no such file {path!r}") from None
    except Exception as exc:  # pandas raises many kinds for unreadable files
        raise IE("--input", f"cannot read {path!r} as CSV or Parquet: {exc}") from None
    need = ["v0_m_s", "r_p", "a_max_g", "t_max_s", "t_f_s"]
    missing = [c for c in need if c not in df.columns]
    if missing:
        raise IE("--input", f"missing columns {', '.join(missing)} (expected a chute sweep file)")
    bad = [c for c in need if df[c].dtype.kind not in "fiu"]
    if bad:
        raise IE("--input", f"columns {', '.join(bad)} of {path!r} are not numeric")
    d = {c: df[c].to_numpy(dtype=float) for c in df.columns if df[c].dtype.kind in "fiu"}
    status = df["status"].to_numpy() if "status" in df.columns else None
    ok = np.all(np.isfinite(np.column_stack([d[c] for c in need])), axis=1)
    ok &= (d["v0_m_s"] > 0.0) & (d["r_p"] > 0.0)  # rows a chute sweep cannot have written
    if status is not None:
        ok &= (status == 0) | (status == "ok") if status.dtype.kind in "iuO" else status == 0
    d["ok"] = ok
    return d


def run_scaling(args: argparse.Namespace) -> int:
    """Run ``chute scaling``."""
    import numpy as np

    from chute.cli.common import check_outputs, print_json
    from chute.studies.scaling.fit import fit_scaling_laws, published_laws, select_lanes

    check_outputs(args, plot="plot")
    if args.input:
        d, source = _read_sweep(args.input), {"input": args.input}
    else:
        d, solver = _own_sweep(args.n, args.seed)
        source = {"n_designs": args.n, "seed": args.seed, "solver": solver}
    use, tau, excluded = select_lanes(
        d["ok"], d["r_p"], d["a_max_g"], d["t_max_s"], d["t_f_s"], d["v0_m_s"], args.all_peaks
    )
    if use.sum() < 3:
        raise InputError(
            "--input" if args.input else "--n",
            f"only {int(use.sum())} usable designs; a fit needs at least 3",
        )
    fits = fit_scaling_laws(d["r_p"][use], d["a_max_g"][use], tau[use])
    pub = published_laws()
    out = fits.to_dict()
    for key in ("a_max", "t_max", "ipm"):
        out[key]["published"] = pub[key]
    out["excluded"] = excluded
    out["source"] = source
    if args.plot:
        from chute.plotting.scaling import plot_fig9, save

        save(plot_fig9(d["r_p"][use], d["a_max_g"][use], tau[use], fits), args.plot)
    if args.json:
        print_json(out)
        return 0
    w = sys.stdout.write
    w(
        f"IPM scaling laws from {fits.n} designs (R_p {fits.r_p_range[0]:.3g} .. "
        f"{fits.r_p_range[1]:.3g}); excluded: "
        + ", ".join(f"{k} {v}" for k, v in excluded.items())
        + "\n"
    )
    w(f"{'law':34s} {'coefficient':>22s} {'exponent':>24s} {'R^2':>7s} {'rms log10':>9s}   paper\n")
    names = {
        "a_max": "a_max/g = c R_p^e (Eq. 11)",
        "t_max": "t_max g/v0 = c' R_p^e' (Eq. 12)",
        "ipm": "v0 = c'' R_p^e'' a t (Eq. 13)",
    }
    for key, f in (("a_max", fits.a_max), ("t_max", fits.t_max), ("ipm", fits.ipm)):
        c_lo, c_hi = f.coefficient_ci95
        e_lo, e_hi = f.exponent_ci95
        w(
            f"{names[key]:34s} {f.coefficient:7.4f} [{c_lo:6.4f},{c_hi:6.4f}] "
            f"{f.exponent:+8.4f} [{e_lo:+.4f},{e_hi:+.4f}] {f.r_squared:7.4f} {f.rms_log10:9.4f}"
            f"   {pub[key]['coefficient']:.3f} R_p^{pub[key]['exponent']:+.3f}\n"
        )
    v = fits.ipm(np.array([1e3, 1e4]))
    w(f"Eq. 13 at R_p = 1e3, 1e4: v0 = {v[0]:.3f}, {v[1]:.3f} x a_max t_max (paper: ~2.2)\n")
    if "solver" in source:
        w(
            f"sweep: {source['n_designs']} random designs, seed {source['seed']}, {source['solver']}\n"
        )
    return 0


def register(subparsers) -> None:
    """Add the scaling and universal commands."""
    _add_scaling(subparsers)
    _add_universal(subparsers)


def _add_universal(sub) -> None:
    p = sub.add_parser(
        "universal",
        help="universal map lookup: A_max, tau_max, tau_f from (R_p, Z0, Sigma_f/Sigma0)",
        description="Interpolate the packaged universal map of the dimensionless IPM "
        "(new relative to the paper): a_max/g, t_max g/v0 and t_f g/v0 as functions of R_p, "
        "Z0 = (v0/v_T)^2 and Sigma_f/Sigma0.",
    )
    p.add_argument("--r-p", required=True, help="R_p (one value or a comma list)")
    p.add_argument("--z0", required=True, help="Z0 (one value or a comma list)")
    p.add_argument("--sigma-ratio", required=True, help="Sigma_f/Sigma0 (value or comma list)")
    p.add_argument("--check", action="store_true", help="also solve directly and report the error")
    p.add_argument("--json", action="store_true", help="print JSON to stdout")
    p.set_defaults(func=run_universal)


def _floats(text: str, field: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(field, f"expected a number or a comma list, got {text!r}") from None


def run_universal(args: argparse.Namespace) -> int:
    """Run ``chute universal``."""
    import numpy as np

    from chute.cli.common import print_json
    from chute.core.universal import universal_lookup

    r_p = np.array(_floats(args.r_p, "--r-p"))
    z0 = np.array(_floats(args.z0, "--z0"))
    sr = np.array(_floats(args.sigma_ratio, "--sigma-ratio"))
    try:
        r_p, z0, sr = np.broadcast_arrays(r_p, z0, sr)
    except ValueError:
        raise InputError(
            "--r-p",
            f"--r-p, --z0 and --sigma-ratio need one value or lists of the same length, got "
            f"{r_p.size}, {z0.size} and {sr.size}",
        ) from None
    res = universal_lookup(r_p, z0, sr)
    rows = []
    for i in range(r_p.size):
        row = {
            "r_p": float(r_p[i]),
            "z0": float(z0[i]),
            "sigma_ratio": float(sr[i]),
            "a_max_g": float(res.a_max_g[i]),
            "tau_max": float(res.tau_max[i]),
            "tau_f": float(res.tau_f[i]),
            "a_max_location": str(res.a_max_location[i]),
        }
        if args.check:
            from chute.core.dimensionless import solve_dimensionless

            s = solve_dimensionless(r_p[i], z0[i], sr[i], rtol=1e-13, n_samples=2)
            row["direct"] = {
                "a_max_g": s.a_max,
                "tau_max": s.tau_max,
                "tau_f": s.tau_f,
                "a_max_location": s.a_max_location,
            }
        rows.append(row)
    if args.json:
        print_json(rows)
        return 0
    for row in rows:
        sys.stdout.write(
            f"R_p {row['r_p']:.5g}  Z0 {row['z0']:.5g}  Sigma_f/Sigma0 {row['sigma_ratio']:.5g}: "
            f"a_max/g {row['a_max_g']:.8g}  t_max g/v0 {row['tau_max']:.8g}  t_f g/v0 "
            f"{row['tau_f']:.8g}  ({row['a_max_location']})\n"
        )
        if "direct" in row:
            dd = row["direct"]
            sys.stdout.write(
                f"  direct solve: {dd['a_max_g']:.8g}  {dd['tau_max']:.8g}  "
                f"{dd['tau_f']:.8g}  ({dd['a_max_location']})\n"
            )
    return 0
