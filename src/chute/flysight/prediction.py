"""Calibrated prediction of a jump's opening g from a population of jumps (issue 21, item 5).

Each jump's JSON (:class:`chute.flysight.report.FlysightReport`) gives its measured
``opening_g`` and the model's inputs and parameters: v_ff, air density, t_ep (the measured one
when the stages were measured), the fitted K, the model's Sigma0 and the weight.

**Predictive distribution** of jump *i*'s opening g, from the other jumps *j* (an ensemble of
n - 1 members): each other jump's measured opening g, carried to jump *i*'s conditions by the
IPM's peak law (Eq. 11, ``a_max / g = 0.360 R_p^0.332``, Eq. 10's R_p with Eq. 8's v0)::

    g_ij = g_j x (1 + a(v0(v_ff_i, t_ep_i, Sigma0_j, rho_i), K_j rho_i / rho_j))
               / (1 + a(v0(v_ff_j, t_ep_j, Sigma0_j, rho_j), K_j))

with t_ep_i jump *i*'s measured t_ep when it has one, else t_ep_j. When both jumps have a
measured start of slider descent (a plateau), their measured v0 (the GNSS speed there) stand in
for Eq. 8's: ``g_ij = g_j x (1 + a(v0_i, K_j rho_i / rho_j)) / (1 + a(v0_j, K_j))``; on real
openings v0 varies much less than v_ff (the issue's speed before the main peak: 29-35 m/s for
v_ff 36-52), so Eq. 8's v0 from v_ff would carry a dependence the jumps do not show. At i = j
the member is the jump's own measurement: when the model carries the conditions right, the members are
exchangeable draws of jump *i*'s opening g, and the ensemble's quantiles are calibrated
intervals. K is proportional to rho (Eq. 7).

**Baselines** (ensembles of the same size): climatology, the other jumps' opening g as measured;
the v_ff^2 scaling, ``1 + (g_j - 1) (v_ff_i / v_ff_j)^2``.

**One basis**: the jumps are compared on their opening-g basis when they all share one; a
population that mixes jumps with and without an IMU is compared on the GNSS basis, which every
jump has (``opening_g_gnss``): an IMU's raw peak is a different quantity from a GNSS peak
smoothed over +/- half-width, and predicting one from the other would widen the ensemble by
the difference between the bases (``opening_g_basis_used``).

**Scores, leave-one-out**: coverage of the central 50 % and 90 % intervals (order statistics
of the ensemble, :func:`interval`),
CRPS (ensemble form ``E|X - y| - E|X - X'| / 2``, [g]) of each, and the point skill of each
ensemble's median (median and mean |error|, correlation). ``signal`` gives the correlation of
the opening g with v_ff, t_ep, density, Sigma0 and the path angle.
"""

from __future__ import annotations

import math

import numpy as np

from chute.core.constants import G0
from chute.core.inputs import v0_from_early_pressurization
from chute.core.ipm import r_p

#: the opening-g basis every jump has (docs/flysight.md, "Opening g")
GNSS_BASIS = "gnss_specific_force"


def common_basis(jumps: list[dict]) -> str | None:
    """The opening-g basis the jumps are compared on: theirs when they all share one, else the
    GNSS basis, which every jump has (an IMU peak is not predicted from GNSS peaks)."""
    bases = {d.get("opening_g_basis") for d in jumps if "error" not in d}
    return bases.pop() if len(bases) == 1 else GNSS_BASIS


def _opening_g(d: dict, basis: str | None) -> float | None:
    if d.get("opening_g_basis") == basis:
        return d.get("opening_g")
    return d.get("opening_g_gnss") if basis == GNSS_BASIS else None


def _inputs(d: dict, basis: str | None) -> dict | None:
    """The prediction inputs of one jump's JSON on ``basis``, or None when it cannot take part."""
    g = None if "error" in d else _opening_g(d, basis)
    if g is None or not math.isfinite(g):
        return None
    st = d.get("stages") or {}
    t_ep_meas = st.get("t_ep_s") if d.get("stages_used") and st.get("plateau_found") else None
    return {
        "file": d["file"],
        "g": float(g),
        "basis": basis,
        "v_ff": float(d["v_ff_m_s"]),
        "rho": float(d["inputs"]["density_kg_m3"]),
        "weight": float(d["inputs"]["weight_n"]),
        "t_ep": float(d["t_ep_s"]),
        "t_ep_measured": t_ep_meas,
        "v0_measured": (st.get("v0_m_s") if t_ep_meas is not None else None),
        "k": float(d["k"]),
        "sigma0": float(d.get("sigma0_model_m2") or d["inputs"]["sigma0_m2"]),
        "sigma0_canopy": (st.get("sigma0_m2") if t_ep_meas is not None else None),
        "path_angle": d.get("path_angle_deg"),
    }


def _peak_law(v0, weight, rho, k) -> float:
    """1 + Eq. 11's a_max/g at the start-of-slider-descent speed ``v0`` [m/s] [g]."""
    return 1.0 + 0.360 * r_p(rho, k, v0, weight, G0) ** 0.332


def _peak_g(v_ff, t_ep, sigma0, weight, rho, k) -> float:
    """:func:`_peak_law` with Eq. 8's v0 for these inputs [g]."""
    v0 = v0_from_early_pressurization(v_ff, max(t_ep, 0.0), sigma0, weight, rho, None)
    return _peak_law(v0, weight, rho, k)


def ensembles(jumps: list[dict]) -> tuple[list[dict], dict[str, np.ndarray]]:
    """(inputs of the jumps used, {"model", "climatology", "v_ff_squared"}: n x (n-1) arrays)."""
    basis = common_basis(jumps)
    xs = [x for x in (_inputs(d, basis) for d in jumps) if x is not None]
    n = len(xs)
    own = np.array(
        [_peak_g(x["v_ff"], x["t_ep"], x["sigma0"], x["weight"], x["rho"], x["k"]) for x in xs]
    )
    out = {k: np.full((n, max(n - 1, 0)), np.nan) for k in ("model", "climatology", "v_ff_squared")}
    for i, xi in enumerate(xs):
        col = 0
        for j, xj in enumerate(xs):
            if i == j:
                continue
            k_i = xj["k"] * xi["rho"] / xj["rho"]
            if xi["v0_measured"] is not None and xj["v0_measured"] is not None:
                # both jumps' v0 measured at the start of slider descent: Eq. 11 between them
                g_ij = _peak_law(xi["v0_measured"], xj["weight"], xi["rho"], k_i)
                g_jj = _peak_law(xj["v0_measured"], xj["weight"], xj["rho"], xj["k"])
            else:
                t_ep = xi["t_ep_measured"] if xi["t_ep_measured"] is not None else xj["t_ep"]
                g_ij = _peak_g(xi["v_ff"], t_ep, xj["sigma0"], xj["weight"], xi["rho"], k_i)
                g_jj = own[j]
            out["model"][i, col] = xj["g"] * g_ij / g_jj
            out["climatology"][i, col] = xj["g"]
            out["v_ff_squared"][i, col] = 1.0 + (xj["g"] - 1.0) * (xi["v_ff"] / xj["v_ff"]) ** 2
            col += 1
    return xs, out


def crps_ensemble(members: np.ndarray, y: float) -> float:
    """CRPS of an ensemble forecast for the outcome ``y`` [same unit as y]."""
    m = np.sort(np.asarray(members, float))
    m = m[np.isfinite(m)]
    if m.size == 0:
        return math.nan
    n = m.size
    # E|X - X'| via the sorted members: 2 / n^2 sum (2i - n - 1) x_i
    e_xx = 2.0 * np.sum((2 * np.arange(1, n + 1) - n - 1) * m) / (n * n)
    return float(np.mean(np.abs(m - y)) - 0.5 * e_xx)


def interval(members: np.ndarray, level: float) -> tuple[float, float]:
    """Central ``level`` interval of an exchangeable ensemble: quantiles at plotting positions
    i / (m + 1) (numpy's ``weibull``), between which a new exchangeable draw falls with
    probability ``level``."""
    m = np.asarray(members, float)
    m = m[np.isfinite(m)]
    if m.size == 0:
        return math.nan, math.nan
    q = (1.0 - level) / 2.0
    lo, hi = np.quantile(m, [q, 1.0 - q], method="weibull")
    return float(lo), float(hi)


def _corr(a, b) -> float | None:
    a, b = np.asarray(a, float), np.asarray(b, float)
    ok = np.isfinite(a) & np.isfinite(b)
    if ok.sum() < 3 or np.std(a[ok]) == 0 or np.std(b[ok]) == 0:
        return None
    return float(np.corrcoef(a[ok], b[ok])[0, 1])


def prediction(jumps: list[dict]) -> dict:
    """The population JSON's ``prediction`` object (method: module docstring)."""
    xs, ens = ensembles(jumps)
    n = len(xs)
    if n < 5:
        return {"n": n, "note": "fewer than 5 jumps with an opening g: no prediction"}
    y = np.array([x["g"] for x in xs])
    scores = {}
    for name, e in ens.items():
        lo50, hi50 = np.array([interval(r, 0.5) for r in e]).T
        lo90, hi90 = np.array([interval(r, 0.9) for r in e]).T
        med = np.nanmedian(e, axis=1)
        crps = np.array([crps_ensemble(e[i], y[i]) for i in range(n)])
        err = med - y
        scores[name] = {
            "coverage_50": float(np.mean((y >= lo50) & (y <= hi50))),
            "coverage_90": float(np.mean((y >= lo90) & (y <= hi90))),
            "crps_g": float(np.mean(crps)),
            "median_abs_error_g": float(np.median(np.abs(err))),
            "mean_abs_error_g": float(np.mean(np.abs(err))),
            "correlation": _corr(med, y) if name != "climatology" else None,
            "mean_interval_90_width_g": float(np.mean(hi90 - lo90)),
        }
    c_m, c_c = scores["model"]["crps_g"], scores["climatology"]["crps_g"]
    bases = sorted({d["opening_g_basis"] for d in jumps if d.get("opening_g_basis")})
    return {
        "n": n,
        "opening_g_basis_used": xs[0]["basis"],
        "method": "leave-one-out; each other jump's opening g carried to this jump's v_ff, "
        "density (and measured t_ep) by Eq. 11 with its own K, Sigma0, W (K scaled with rho)",
        "opening_g_bases": bases,
        "scores": scores,
        "crps_skill_vs_climatology": float(1.0 - c_m / c_c) if c_c > 0 else None,
        "beats_climatology": bool(c_m < c_c),
        "signal": {
            "correlation_with_v_ff": _corr([x["v_ff"] for x in xs], y),
            "correlation_with_t_ep": _corr([x["t_ep"] for x in xs], y),
            "correlation_with_density": _corr([x["rho"] for x in xs], y),
            "correlation_with_sigma0": _corr(
                [np.nan if x["sigma0_canopy"] is None else x["sigma0_canopy"] for x in xs], y
            ),
            "correlation_with_path_angle": _corr(
                [np.nan if x["path_angle"] is None else x["path_angle"] for x in xs], y
            ),
        },
        "jumps": [
            {
                "file": x["file"],
                "opening_g": float(y[i]),
                "predicted_median_g": float(np.nanmedian(ens["model"][i])),
                "interval_50_g": list(interval(ens["model"][i], 0.5)),
                "interval_90_g": list(interval(ens["model"][i], 0.9)),
            }
            for i, x in enumerate(xs)
        ],
    }
