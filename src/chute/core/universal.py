"""The universal map of the reduced IPM: a_max/g, t_max g/v0 and t_f g/v0 by table lookup.

New relative to the paper. The reduced problem (:mod:`chute.core.ipm`) ``dV/dtau = 1 - X V^2``,
``X'' = R_p V^2``, ``V(0) = 1``, ``X(0) = Z0``, ``X'(0) = 0``, ends at ``X_f = Z0 sigma_ratio``
(``sigma_ratio = Sigma_f/Sigma0``). Its peak deceleration ``A = X V^2 - 1`` is the largest of

- the start value ``A0 = Z0 - 1`` (tau = 0; it wins above ``Z0c(R_p)``, about 0.35-0.7 R_p^1/3),
- the first interior local maximum ``A_i(R_p, Z0)`` at ``X_i`` (if ``X_i < X_f``; it disappears
  in a saddle-node at ~1.16 Z0c),
- the end value ``A_f(R_p, Z0, sigma_ratio)`` (it wins when ``X_f < X_i``).

These kinks are handled by tabulating the smooth pieces separately (the interior branch in a
coordinate that clusters nodes toward its saddle-node, and the end values) and taking the max.
Interpolation: tensor 6-point (degree 5) Lagrange on uniform grids in log coordinates, in numba.

Declared domain: ``10 <= R_p <= 1e6``, ``0.02 <= Z0 <= 20``, ``1.5 <= sigma_ratio <= 250``,
``dX/dtau(0) = 0``. Outside it the lookup raises InputError (or, with ``outside="nan"``, returns
NaN and ``a_max_location = "outside"``). Accuracy (measured against ``solve_dimensionless`` at
rtol 1e-13 at random points, see tests and docs/universal_map.md): a_max/g and tau_max to about
1e-6 relative or better (a_max/g near 0 is compared as 1 + a_max/g, the peak drag over weight);
exactly on a kink surface the location (and hence tau_max) can flip between its two sides.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import ClassVar

import numpy as np

from chute.core.results import Result, finish_log_axes, one_axes
from chute.errors import InputError, reject_quantity

LAYOUT_VERSION = 2

#: Declared domain of the map.
R_P_MIN, R_P_MAX = 10.0, 1.0e6
Z0_MIN, Z0_MAX = 0.02, 20.0
SIGMA_RATIO_MIN, SIGMA_RATIO_MAX = 1.5, 250.0

U_MIN, U_MAX = math.log10(R_P_MIN), math.log10(R_P_MAX)
#: Nodes added beyond each edge of the domain so that the 6-point stencils stay centred.
PAD = 2
#: interior branch grid: log10 R_p x p (nodes inside the domain; PAD more on each side)
INT_NU, INT_NP = 41, 65
#: end grid: log10 R_p x ln Z0 x ln(sigma_ratio - 1)
END_NU, END_NZ, END_NV = 45, 55, 45
ZC_DEGREE = 8
#: interior table edge and coordinate singular point, as multiples of the fitted Z0c
EDGE_FACTOR, SINGULAR_FACTOR = 1.05, 1.16
LZ_MIN, LZ_MAX = math.log(Z0_MIN), math.log(Z0_MAX)
LV_MIN, LV_MAX = math.log(SIGMA_RATIO_MIN - 1.0), math.log(SIGMA_RATIO_MAX - 1.0)
_Q_LO = math.log(math.log(SINGULAR_FACTOR / EDGE_FACTOR))


def _nodes(lo: float, hi: float, n: int) -> np.ndarray:
    h = (hi - lo) / (n - 1)
    return lo + h * np.arange(-PAD, n + PAD)


def int_u_nodes() -> np.ndarray:
    """log10 R_p nodes of the interior table (PAD beyond each edge)."""
    return _nodes(U_MIN, U_MAX, INT_NU)


def int_p_nodes() -> np.ndarray:
    """p nodes of the interior table (0 at the edge near Z0c, 1 at Z0_MIN; PAD beyond)."""
    return _nodes(0.0, 1.0, INT_NP)


def end_u_nodes() -> np.ndarray:
    """log10 R_p nodes of the end table (PAD beyond each edge)."""
    return _nodes(U_MIN, U_MAX, END_NU)


def end_z_nodes() -> np.ndarray:
    """ln Z0 nodes of the end table (PAD beyond each edge)."""
    return _nodes(LZ_MIN, LZ_MAX, END_NZ)


def end_v_nodes() -> np.ndarray:
    """ln(sigma_ratio - 1) nodes of the end table (PAD beyond each edge)."""
    return _nodes(LV_MIN, LV_MAX, END_NV)


def _q_hi(s_ln: float) -> float:
    return math.log(s_ln - LZ_MIN)


def interior_z0_from_p(u: float, p: float, c_poly) -> float:
    """Z0 at interior-table coordinate p for log10 R_p = u (inverse of the lookup's mapping)."""
    s_ln = float(np.polyval(c_poly, u)) + math.log(SINGULAR_FACTOR)
    q = _Q_LO + p * (_q_hi(s_ln) - _Q_LO)
    return math.exp(s_ln - math.exp(q))


@dataclass(frozen=True)
class UniversalResult:
    """Lookup result (arrays of the broadcast input shape). All [-].

    Attributes
    ----------
    a_max_g : ndarray  Peak deceleration a_max/g (= A_max).
    tau_max : ndarray  t_max g / v0.
    tau_f : ndarray  t_f g / v0 (end of slider descent).
    a_max_location : ndarray of str  ``"start"``, ``"interior"``, ``"end"`` (``"outside"``).
    inside : ndarray of bool  Whether each point is in the declared domain.
    """

    a_max_g: np.ndarray
    tau_max: np.ndarray
    tau_f: np.ndarray
    a_max_location: np.ndarray
    inside: np.ndarray


@lru_cache(maxsize=1)
def load_table() -> dict:
    """The packaged table ``chute/data/universal_map.npz`` as a dict of arrays."""
    from importlib import resources

    with resources.files("chute.data").joinpath("universal_map.npz").open("rb") as fh:
        with np.load(fh) as z:
            data = {k: z[k] for k in z.files}
    if int(data["layout"]) != LAYOUT_VERSION:
        raise RuntimeError("universal_map.npz layout does not match chute.core.universal")
    return data


_DEN = (-120.0, 24.0, -12.0, 12.0, -24.0, 120.0)
_LN_EDGE, _LN_SING = math.log(EDGE_FACTOR), math.log(SINGULAR_FACTOR)


def _py_weights(t, n, w):
    """6-point Lagrange weights at fractional node index t of a grid of n nodes; returns i0."""
    i0 = int(math.floor(t)) - 2
    i0 = min(max(i0, 0), n - 6)
    s = t - i0
    for j in range(6):
        num = 1.0
        for m in range(6):
            if m != j:
                num *= s - m
        w[j] = num / _DEN[j]
    return i0


def _py_kernel(r_p, z0, sr, c_poly, interior, end):
    n = r_p.size
    a_out = np.empty(n)
    tm_out = np.empty(n)
    tf_out = np.empty(n)
    loc_out = np.empty(n, dtype=np.int64)
    du_i = (INT_NU - 1) / (U_MAX - U_MIN)
    du_e = (END_NU - 1) / (U_MAX - U_MIN)
    dz_e = (END_NZ - 1) / (LZ_MAX - LZ_MIN)
    dv_e = (END_NV - 1) / (LV_MAX - LV_MIN)
    n_chunks = 64
    chunk = (n + n_chunks - 1) // n_chunks
    for ic in _prange(n_chunks):  # weights allocated once per chunk, not per point
        wu = np.empty(6)
        wz = np.empty(6)
        wv = np.empty(6)
        for i in range(ic * chunk, min(n, (ic + 1) * chunk)):
            rp, z, r = r_p[i], z0[i], sr[i]
            if not (
                R_P_MIN <= rp <= R_P_MAX
                and Z0_MIN <= z <= Z0_MAX
                and SIGMA_RATIO_MIN <= r <= SIGMA_RATIO_MAX
            ):
                a_out[i] = np.nan
                tm_out[i] = np.nan
                tf_out[i] = np.nan
                loc_out[i] = 3
                continue
            u = math.log10(rp)
            lz = math.log(z)
            # end of the stage: (ln tau_f, ln(1 + A_f)) on (u, ln Z0, ln(ratio - 1))
            iu = _weights((u - U_MIN) * du_e + PAD, END_NU + 2 * PAD, wu)
            iz = _weights((lz - LZ_MIN) * dz_e + PAD, END_NZ + 2 * PAD, wz)
            iv = _weights((math.log(r - 1.0) - LV_MIN) * dv_e + PAD, END_NV + 2 * PAD, wv)
            ltf = 0.0
            laf = 0.0
            for j in range(6):
                for k in range(6):
                    wjk = wu[j] * wz[k]
                    for m in range(6):
                        w = wjk * wv[m]
                        ltf += w * end[0, iu + j, iz + k, iv + m]
                        laf += w * end[1, iu + j, iz + k, iv + m]
            tau_f = math.exp(ltf)
            a_f = math.exp(laf) - 1.0
            best = z - 1.0
            tmax = 0.0
            loc = 0
            lnzc = 0.0
            for c in c_poly:
                lnzc = lnzc * u + c
            if lz <= lnzc + _LN_EDGE:
                s_ln = lnzc + _LN_SING
                q = math.log(s_ln - lz)
                p = (q - _Q_LO) / (math.log(s_ln - LZ_MIN) - _Q_LO)
                iu2 = _weights((u - U_MIN) * du_i + PAD, INT_NU + 2 * PAD, wu)
                ip = _weights(p * (INT_NP - 1) + PAD, INT_NP + 2 * PAD, wz)
                a_i = 0.0
                lt_i = 0.0
                lr_i = 0.0
                for j in range(6):
                    for k in range(6):
                        w = wu[j] * wz[k]
                        a_i += w * interior[0, iu2 + j, ip + k]
                        lt_i += w * interior[1, iu2 + j, ip + k]
                        lr_i += w * interior[2, iu2 + j, ip + k]
                if math.log(r) > lr_i and a_i > best:
                    best = a_i
                    tmax = math.exp(lt_i)
                    loc = 1
            if a_f > best:
                best = a_f
                tmax = tau_f
                loc = 2
            a_out[i] = best
            tm_out[i] = tmax
            tf_out[i] = tau_f
            loc_out[i] = loc
    return a_out, tm_out, tf_out, loc_out


# Before compilation the kernel runs as plain Python (slow but correct).
_weights = _py_weights
_prange = range


@lru_cache(maxsize=1)
def _kernel():
    """The numba-compiled kernel (compiled on first use, cached on disk)."""
    global _weights, _prange
    try:
        from numba import njit, prange
    except ImportError:  # pragma: no cover - numba is a dependency
        return _py_kernel
    from chute.core.batch import ensure_cache_dir  # a writable numba cache folder

    ensure_cache_dir()
    _weights = njit(cache=True)(_py_weights)
    _prange = prange
    return njit(cache=True, parallel=True)(_py_kernel)


LOCATIONS = np.array(["start", "interior", "end", "outside"])


def universal_lookup(r_p, z0, sigma_ratio, outside: str = "raise") -> UniversalResult:
    """Interpolate the universal map: A_max, tau_max, tau_f at (R_p, Z0, Sigma_f/Sigma0).

    Parameters
    ----------
    r_p : float or array  R_p of Eq. (10) [-], in [1e1, 1e6].
    z0 : float or array  (v0/v_T)^2 [-], in [0.02, 20].
    sigma_ratio : float or array  Sigma_f / Sigma0 [-], in [1.5, 250].
    outside : str  ``"raise"`` (InputError for any point outside the domain) or ``"nan"``.

    Returns
    -------
    UniversalResult  Arrays of the broadcast shape of the inputs.
    """
    for name, a in (("r_p", r_p), ("z0", z0), ("sigma_ratio", sigma_ratio)):
        reject_quantity(name, a)
    try:
        r_p, z0, sr = np.broadcast_arrays(
            *(np.asarray(a, dtype=float) for a in (r_p, z0, sigma_ratio))
        )
    except ValueError as exc:
        raise InputError("universal_lookup", f"r_p, z0, sigma_ratio: {exc}") from None
    shape = r_p.shape
    rp_f, z0_f, sr_f = (np.ascontiguousarray(a.ravel()) for a in (r_p, z0, sr))
    inside = (
        (rp_f >= R_P_MIN)
        & (rp_f <= R_P_MAX)
        & (z0_f >= Z0_MIN)
        & (z0_f <= Z0_MAX)
        & (sr_f >= SIGMA_RATIO_MIN)
        & (sr_f <= SIGMA_RATIO_MAX)
    )
    if outside == "raise" and not inside.all():
        i = int(np.argmin(inside))
        for name, v, lo, hi in (
            ("r_p", rp_f[i], R_P_MIN, R_P_MAX),
            ("z0", z0_f[i], Z0_MIN, Z0_MAX),
            ("sigma_ratio", sr_f[i], SIGMA_RATIO_MIN, SIGMA_RATIO_MAX),
        ):
            if not (lo <= v <= hi):
                raise InputError(name, f"universal map covers {lo:g} to {hi:g}, got {float(v):g}")
    elif outside not in ("raise", "nan"):
        raise InputError("outside", f"must be 'raise' or 'nan', got {outside!r}")
    t = load_table()
    a, tm, tf, loc = _kernel()(rp_f, z0_f, sr_f, t["zc_poly"], t["interior"], t["end"])
    return UniversalResult(
        a.reshape(shape),
        tm.reshape(shape),
        tf.reshape(shape),
        LOCATIONS[loc].reshape(shape),
        inside.reshape(shape),
    )


def _values(value, field: str) -> np.ndarray:
    """One number, a comma list ``"1e3,1e4"`` or a sequence of numbers -> a 1-d array."""
    reject_quantity(field, value)
    items = value.split(",") if isinstance(value, str) else np.atleast_1d(value).tolist()
    try:
        return np.array([float(v) for v in items], dtype=float)
    except (TypeError, ValueError):
        raise InputError(field, f"expected a number or a comma list, got {value!r}") from None


@dataclass(frozen=True)
class UniversalTable(Result):
    """Universal-map lookups at a list of points (``chute universal``).

    Attributes
    ----------
    rows : tuple of dict  One a point: ``r_p``, ``z0``, ``sigma_ratio``, ``a_max_g``,
        ``tau_max``, ``tau_f`` [-], ``a_max_location``, and with ``check`` a ``direct`` dict
        of the same values solved directly (rtol 1e-13).

    ``to_dict()`` is ``{"rows": [...]}``; ``chute universal --json`` prints that list
    (``JSON_LIST``, :func:`chute.core.results.json_document`).
    """

    JSON_LIST: ClassVar[str | None] = "rows"

    rows: tuple[dict, ...]

    def to_dict(self) -> dict[str, list[dict]]:
        """``{"rows": [...]}``, one dict a point."""
        return {"rows": [dict(r) for r in self.rows]}

    def to_frame(self):
        """One row a point (pandas); the direct solve's values as ``direct_*`` columns."""
        import pandas as pd

        flat = []
        for r in self.rows:
            row = {k: v for k, v in r.items() if k != "direct"}
            row.update({f"direct_{k}": v for k, v in r.get("direct", {}).items()})
            flat.append(row)
        return pd.DataFrame(flat)

    def plot(self, ax=None):
        """a_max/g of each point against R_p (log-log) on ``ax`` (one Axes; new if None), one
        marker a (Z0, Sigma_f/Sigma0) pair, the direct solve's value beside it when checked;
        returns the Axes."""
        ax = one_axes(ax, figsize=(6.5, 4.5))
        groups: dict[tuple[float, float], list[dict]] = {}
        for r in self.rows:
            groups.setdefault((r["z0"], r["sigma_ratio"]), []).append(r)
        for i, ((z0, ratio), rows) in enumerate(groups.items()):
            rows = sorted(rows, key=lambda r: r["r_p"])
            color = f"C{i % 10}"
            label = f"map: Z0 {z0:.4g}, Sigma_f/Sigma0 {ratio:.4g}"
            x = [r["r_p"] for r in rows]
            ax.plot(x, [r["a_max_g"] for r in rows], "o-", color=color, label=label, ms=4)
            if all("direct" in r for r in rows):
                direct = [r["direct"]["a_max_g"] for r in rows]
                ax.plot(x, direct, "x", color=color, ms=7, label="direct solve")
        ax.set_xscale("log")
        ax.set_yscale("log")
        title = ("universal map lookups", "medium")
        return finish_log_axes(ax, "$R_p$", "$a_{max}/g$", title, legend_size="x-small")


def universal_table(r_p, z0, sigma_ratio, check: bool = False) -> UniversalTable:
    """Look up the universal map at points given as numbers or comma lists.

    Parameters
    ----------
    r_p, z0, sigma_ratio : float, str or sequence  R_p [-], Z0 [-] and Sigma_f/Sigma0 [-]:
        one value, or lists of the same length (``"1e3,1e4"``).
    check : bool  Also solve each point directly (:func:`solve_dimensionless`, rtol 1e-13).
    """
    rp = _values(r_p, "r_p")
    zz = _values(z0, "z0")
    sr = _values(sigma_ratio, "sigma_ratio")
    try:
        rp, zz, sr = np.broadcast_arrays(rp, zz, sr)
    except ValueError:
        raise InputError(
            "r_p",
            f"r_p, z0 and sigma_ratio need one value or lists of the same length, got "
            f"{rp.size}, {zz.size} and {sr.size}",
        ) from None
    res = universal_lookup(rp, zz, sr)
    rows = []
    for i in range(rp.size):
        row = {
            "r_p": float(rp[i]),
            "z0": float(zz[i]),
            "sigma_ratio": float(sr[i]),
            "a_max_g": float(res.a_max_g[i]),
            "tau_max": float(res.tau_max[i]),
            "tau_f": float(res.tau_f[i]),
            "a_max_location": str(res.a_max_location[i]),
        }
        if check:
            from chute.core.dimensionless import solve_dimensionless

            s = solve_dimensionless(rp[i], zz[i], sr[i], rtol=1e-13, n_samples=2)
            row["direct"] = {
                "a_max_g": s.a_max,
                "tau_max": s.tau_max,
                "tau_f": s.tau_f,
                "a_max_location": s.a_max_location,
            }
        rows.append(row)
    return UniversalTable(tuple(rows))
