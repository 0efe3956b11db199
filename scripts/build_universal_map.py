"""Build ``src/chute/data/universal_map.npz``: the tabulated universal map of the reduced IPM.

Deterministic (no randomness; fixed grids and tolerances). Run from the repository root::

    /work/venv/bin/python scripts/build_universal_map.py [--workers 2]

It takes about 3-4 minutes on 2 cores (the time is printed and stored in the file).

What is tabulated (see :mod:`chute.core.universal` for the lookup and the reasoning):

1. ``ln Z0c(R_p)``: where the interior peak equals the start value Z0 - 1 (a kink of a_max),
   found by root-finding at 17 R_p nodes and stored as a polynomial in log10 R_p.
2. The interior-peak branch (A_i, ln tau_i, ln(X_i/Z0)) on (log10 R_p, p), with p a coordinate
   that clusters nodes toward the saddle-node where the interior peak disappears (just above
   Z0c, ~1.16 Z0c): q = ln(S - ln Z0), S = ln(1.16 Z0c), p linear in q.
3. The end of slider descent (ln tau_f, ln(1 + A_f)) on (log10 R_p, ln Z0, ln(sigma_ratio - 1)),
   from dense output of one long integration per (R_p, Z0) node, with Newton on X(tau) = X_f.
"""

from __future__ import annotations

import argparse
import math
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from chute.core import universal as U

RTOL = 1e-12
ATOL = 1e-15


def _rhs_factory(r_p):
    def f(t, y):
        v, x, dx = y
        return [1.0 - x * v * v, dx, r_p * v * v]

    return f


def interior_peak(r_p: float, z0: float):
    """First local maximum of A = X V^2 - 1 at tau > 0, or None: (A_i, tau_i, X_i/Z0)."""

    def pk(t, y):
        v, x, dx = y
        return dx * v + 2.0 * x * (1.0 - x * v * v)

    pk.direction = -1.0
    pk.terminal = True

    x_stop = 20.0 * max(z0, r_p ** (1.0 / 3.0))  # the first peak is at X < ~R_p^1/3 + Z0

    def xend(t, y):
        return y[1] - x_stop

    xend.terminal = True
    s = solve_ivp(
        _rhs_factory(r_p),
        (0.0, 1e6),
        [1.0, z0, 0.0],
        method="DOP853",
        rtol=RTOL,
        atol=ATOL,
        events=(xend, pk),
    )
    if s.t_events[1].size == 0 or s.t_events[1][0] <= 0.0:
        return None
    y = s.y_events[1][0]
    return y[1] * y[0] ** 2 - 1.0, float(s.t_events[1][0]), y[1] / z0


def z0_crossing(r_p: float) -> float:
    """Z0c: interior peak = start value Z0 - 1."""

    def g(lz):
        z = math.exp(lz)
        m = interior_peak(r_p, z)
        return (m[0] if m is not None else -1.0) - (z - 1.0)

    guess = 0.45 * r_p ** (1.0 / 3.0) + 1.0
    lo, hi = math.log(max(1.0, 0.5 * guess)), math.log(1.5 * guess)
    while g(lo) <= 0:
        lo -= 0.2
    while g(hi) > 0:
        hi += 0.1
    return math.exp(brentq(g, lo, hi, xtol=1e-13))


def _interior_row(args):
    iu, u, c_poly = args
    r_p = 10.0**u
    out = np.empty((3, U.int_p_nodes().size))
    for ip, p in enumerate(U.int_p_nodes()):
        z0 = U.interior_z0_from_p(u, p, c_poly)
        m = interior_peak(r_p, z0)
        if m is None:
            raise RuntimeError(f"no interior peak at R_p={r_p:.6g}, Z0={z0:.6g}")
        out[:, ip] = m[0], math.log(m[1]), math.log(m[2])
    return iu, out


def _end_cell(args):
    iu, iz, u, lz = args
    r_p, z0 = 10.0**u, math.exp(lz)
    ratios = 1.0 + np.exp(U.end_v_nodes())
    x_f = z0 * ratios
    x_last = x_f[-1] * (1.0 + 1e-9)

    def xend(t, y):
        return y[1] - x_last

    xend.terminal = True
    s = solve_ivp(
        _rhs_factory(r_p),
        (0.0, 1e7),
        [1.0, z0, 0.0],
        method="DOP853",
        rtol=RTOL,
        atol=ATOL,
        events=(xend,),
        dense_output=True,
    )
    if s.t_events[0].size == 0:
        raise RuntimeError(f"X_f not reached at R_p={r_p:.6g}, Z0={z0:.6g}")
    tau = np.interp(x_f, s.y[1], s.t)
    for _ in range(30):  # Newton on X(tau) = X_f using the dense output (dX/dtau = y[2])
        y = s.sol(tau)
        step = (y[1] - x_f) / y[2]
        tau = tau - step
        if np.all(np.abs(step) <= 1e-15 * tau):
            break
    y = s.sol(tau)
    return iu, iz, np.log(tau), np.log(x_f * y[0] ** 2)


def build(workers: int = 2) -> dict:
    t0 = time.time()
    u_fit = np.linspace(U.U_MIN - 0.3, U.U_MAX + 0.3, 19)
    with Pool(workers) as pool:
        zc = np.array(pool.map(z0_crossing, 10.0**u_fit))
    c_poly = np.polyfit(u_fit, np.log(zc), U.ZC_DEGREE)
    fit_err = float(np.max(np.abs(np.polyval(c_poly, u_fit) - np.log(zc))))
    u_int = U.int_u_nodes()
    interior = np.empty((3, u_int.size, U.int_p_nodes().size))
    with Pool(workers) as pool:
        for iu, row in pool.imap_unordered(
            _interior_row, [(i, u, c_poly) for i, u in enumerate(u_int)]
        ):
            interior[:, iu, :] = row
    end = np.empty((2, U.end_u_nodes().size, U.end_z_nodes().size, U.end_v_nodes().size))
    cells = [
        (iu, iz, u, lz)
        for iu, u in enumerate(U.end_u_nodes())
        for iz, lz in enumerate(U.end_z_nodes())
    ]
    with Pool(workers) as pool:
        for iu, iz, ltf, laf in pool.imap_unordered(_end_cell, cells, chunksize=4):
            end[0, iu, iz, :] = ltf
            end[1, iu, iz, :] = laf
    elapsed = time.time() - t0
    return {
        "zc_poly": c_poly,
        "zc_nodes_u": u_fit,
        "zc_nodes_ln": np.log(zc),
        "zc_fit_max_error_ln": np.array(fit_err),
        "interior": interior,
        "end": end,
        "build_seconds": np.array(elapsed),
        "rtol": np.array(RTOL),
        "layout": np.array(U.LAYOUT_VERSION),
    }


def power_law_errors(sigma_ratio: float = 18.75, n_rp: int = 61, n_z0: int = 61) -> dict:
    """Relative error of the R_p-only laws (Eqs. 11-12, paper and refit) over (R_p, Z0).

    The exact values come from the packaged map at a fixed Sigma_f/Sigma0 (default 18.75, the
    Sabre 150 reference set). The refit is a log-log least-squares fit of the map's own values
    over the grid points whose peak is interior.
    """
    from chute.core.scaling import EQ11_A_MAX, EQ12_T_MAX
    from chute.core.universal import universal_lookup
    from chute.studies.scaling.fit import fit_power_law

    r_p = np.geomspace(U.R_P_MIN, U.R_P_MAX, n_rp)
    z0 = np.geomspace(U.Z0_MIN, U.Z0_MAX, n_z0)
    rr, zz = np.meshgrid(r_p, z0)
    res = universal_lookup(rr, zz, sigma_ratio)
    interior = res.a_max_location == "interior"
    fa = fit_power_law(rr[interior], res.a_max_g[interior])
    ft = fit_power_law(rr[interior], res.tau_max[interior])
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = np.where(res.tau_max > 0, res.tau_max, np.nan)
        out = {
            "r_p": r_p,
            "z0": z0,
            "location": res.a_max_location,
            "sigma_ratio": sigma_ratio,
            "eq11_paper": EQ11_A_MAX(rr) / res.a_max_g - 1.0,
            "eq12_paper": EQ12_T_MAX(rr) / tau - 1.0,
            "eq11_refit": fa(rr) / res.a_max_g - 1.0,
            "eq12_refit": ft(rr) / tau - 1.0,
            "fit_a": fa,
            "fit_t": ft,
        }
    return out


def _table(e, key, r_rows, z_cols) -> list[str]:
    ir = [int(np.argmin(np.abs(np.log(e["r_p"] / r)))) for r in r_rows]
    iz = [int(np.argmin(np.abs(np.log(e["z0"] / z)))) for z in z_cols]
    lines = [
        "| R_p \\ Z0 | " + " | ".join(f"{e['z0'][j]:.3g}" for j in iz) + " |",
        "|---" * (len(iz) + 1) + "|",
    ]
    for i in ir:
        cells = []
        for j in iz:
            loc, v = str(e["location"][j, i]), e[key][j, i]
            if loc == "start":
                cells.append("S")
            elif not np.isfinite(v):
                cells.append("-")
            else:
                cells.append(f"{100 * v:+.1f}" + (" E" if loc == "end" else ""))
        lines.append(f"| {e['r_p'][i]:.3g} | " + " | ".join(cells) + " |")
    return lines


def write_docs(folder: str) -> None:
    """Figure and markdown tables of the R_p-only law errors (for docs/universal_map.md)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from chute.plotting.scaling import plot_universal_error

    cases = {250.0: power_law_errors(250.0), 18.75: power_law_errors(18.75)}
    fig, axs = plt.subplots(2, 2, figsize=(11, 8.5), constrained_layout=True)
    for row, (ratio, e) in enumerate(cases.items()):
        for col, (key, name) in enumerate(
            (
                ("eq11_paper", "Eq. 11: 0.360 $R_p^{0.332}$ vs exact $a_{max}/g$"),
                ("eq12_paper", "Eq. 12: 1.532 $R_p^{-0.354}$ vs exact $t_{max} g/v_0$"),
            )
        ):
            err = np.where(e["location"] == "start", np.nan, e[key])
            plot_universal_error(
                e["r_p"],
                e["z0"],
                err,
                ax=axs[row, col],
                limit=50.0,
                title=f"{name}, $\\Sigma_f/\\Sigma_0$ = {ratio:g}",
            )
    fig.suptitle(
        "The paper's R_p-only power laws vs the exact IPM over (R_p, Z0). Blank: peak at "
        "the start of slider descent (a_max = Z0 - 1, t_max = 0)",
        fontsize=10,
    )
    png = Path(folder) / "universal_map_error.png"
    fig.savefig(png, dpi=110)
    r_rows = [10.0, 100.0, 1e3, 1e4, 1e5, 1e6]
    z_cols = [0.02, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0]
    for ratio, e in cases.items():
        fa, ft = e["fit_a"], e["fit_t"]
        print(
            f"\n## Sigma_f/Sigma0 = {ratio:g}; refit over the interior-peak grid points: "
            f"a_max/g = {fa.coefficient:.4f} R_p^{fa.exponent:.4f}, "
            f"t_max g/v0 = {ft.coefficient:.4f} R_p^{ft.exponent:.4f}"
        )
        for key in ("eq11_paper", "eq12_paper", "eq11_refit", "eq12_refit"):
            inner = e["location"] == "interior"
            v = np.abs(e[key][inner])
            print(
                f"\n{key}: law/exact - 1 in % (S: peak at start, E: peak at end of the stage); "
                f"over interior-peak grid points max |err| {100 * np.nanmax(v):.1f} %, "
                f"rms {100 * np.sqrt(np.nanmean(v**2)):.1f} %\n"
            )
            print("\n".join(_table(e, key, r_rows, z_cols)))
    print(f"\nwrote {png}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--docs", metavar="FOLDER", help="only write the docs figure and tables")
    ap.add_argument(
        "--output", default=str(Path(U.__file__).parent.parent / "data" / "universal_map.npz")
    )
    args = ap.parse_args()
    if args.docs:
        write_docs(args.docs)
        return
    data = build(args.workers)
    np.savez_compressed(args.output, **data)
    size = Path(args.output).stat().st_size
    print(
        f"wrote {args.output}: {size / 1e6:.2f} MB in {float(data['build_seconds']):.0f} s; "
        f"ln Z0c polynomial fit error {float(data['zc_fit_max_error_ln']):.2e}"
    )


if __name__ == "__main__":
    main()
