"""Log-log least-squares fits of the IPM scaling laws (Eqs. 11-13) to a sweep of designs.

``log10 y = log10 c + e log10 x`` by ordinary least squares. Standard errors from the residual
variance ``s^2 = sum r^2 / (n - 2)`` and ``(X^T X)^-1``; 95 % confidence intervals with Student's
t at n - 2 degrees of freedom (on log10 c, mapped to c); R^2 of the log-log regression; the rms
scatter is ``s`` (residual rms in log10, with n - 2 degrees of freedom).

The combined law (Eq. 13) ``v0 = c'' R_p^e'' a_max t_max`` with ``c'' = 1/(c c')`` and
``e'' = -(e + e')`` is derived from the two fits. Both fits share the same abscissae, so the
estimates of (log c, e) and (log c', e') are correlated through the residuals of each design; the
covariance is propagated exactly: ``cov(beta_a + beta_t) = (X^T X)^-1 var(r_a + r_t)``, which equals
the covariance of the direct fit of ``log10(a t / v0)`` (the combined estimate is that fit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from chute.core.records import json_fields
from chute.core.results import Result
from chute.core.scaling import EQ11_A_MAX, EQ12_T_MAX, EQ13_IPM, PowerLaw
from chute.errors import InputError


@dataclass(frozen=True)
class PowerLawFit:
    """Least-squares power law ``y = coefficient * x^exponent`` fitted in log10-log10.

    Attributes
    ----------
    coefficient : float  Fitted prefactor c [units of y].
    exponent : float  Fitted exponent e [-].
    coefficient_se : float  Standard error of c (delta method, ``c ln10 se(log10 c)``) [units of y].
    exponent_se : float  Standard error of e [-].
    log10_coefficient_se : float  Standard error of log10 c [-].
    coefficient_ci95 : tuple of float  95 % confidence interval of c (t distribution) [units of y].
    exponent_ci95 : tuple of float  95 % confidence interval of e [-].
    r_squared : float  Coefficient of determination of the log-log fit [-].
    rms_log10 : float  Residual standard deviation in log10 (n - 2 dof) [-].
    max_abs_log10 : float  Largest absolute residual in log10 [-].
    n : int  Number of points.
    covariance : ndarray  2x2 covariance of (log10 c, e) [-].
    equation : str  Which law this is a fit of.
    """

    coefficient: float
    exponent: float
    coefficient_se: float
    exponent_se: float
    log10_coefficient_se: float
    coefficient_ci95: tuple[float, float]
    exponent_ci95: tuple[float, float]
    r_squared: float
    rms_log10: float
    max_abs_log10: float
    n: int
    covariance: np.ndarray = field(repr=False)
    equation: str = ""

    @property
    def law(self) -> PowerLaw:
        """The fitted law as a :class:`chute.core.scaling.PowerLaw`."""
        return PowerLaw(self.coefficient, self.exponent, self.equation, "fit")

    def __call__(self, x):
        """Evaluate the fitted law at x."""
        return self.coefficient * np.power(x, self.exponent)

    def to_dict(self) -> dict:
        """Plain-float dictionary (for JSON)."""
        return json_fields(
            self, "coefficient", "exponent", "coefficient_se", "exponent_se",
            "coefficient_ci95", "exponent_ci95", "r_squared", "rms_log10", "max_abs_log10", "n",
            "equation",
        )  # fmt: skip


def _t95(dof: int) -> float:
    from scipy.stats import t

    return float(t.ppf(0.975, dof))


def _validate(x, y, name_x: str, name_y: str) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.shape != y.shape:
        raise InputError(name_y, f"needs as many values as {name_x} ({x.size}), got {y.size}")
    if x.size < 3:
        raise InputError(name_x, f"a power-law fit needs at least 3 points, got {x.size}")
    for name, arr in ((name_x, x), (name_y, y)):
        if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
            raise InputError(name, "all values must be finite and > 0 for a log-log fit")
    if np.ptp(np.log10(x)) == 0.0:
        raise InputError(name_x, "all values are equal: the exponent cannot be fitted")
    return x, y


def _build(b0, b1, cov, resid, ly, n, equation) -> PowerLawFit:
    dof = n - 2
    t = _t95(dof)
    se0, se1 = math.sqrt(cov[0, 0]), math.sqrt(cov[1, 1])
    ss_res = float(resid @ resid)
    ss_tot = float(((ly - ly.mean()) ** 2).sum()) if ly is not None else math.nan
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else (1.0 if ss_res == 0 else math.nan)
    c = 10.0**b0
    return PowerLawFit(
        coefficient=float(c),
        exponent=float(b1),
        coefficient_se=float(c * math.log(10.0) * se0),
        exponent_se=float(se1),
        log10_coefficient_se=float(se0),
        coefficient_ci95=(float(10.0 ** (b0 - t * se0)), float(10.0 ** (b0 + t * se0))),
        exponent_ci95=(float(b1 - t * se1), float(b1 + t * se1)),
        r_squared=float(r2),
        rms_log10=float(math.sqrt(ss_res / dof)) if dof > 0 else math.nan,
        max_abs_log10=float(np.max(np.abs(resid))),
        n=int(n),
        covariance=cov,
        equation=equation,
    )


def _ols(lx: np.ndarray, ly: np.ndarray):
    """OLS of ly on (1, lx): returns (beta, (X^T X)^-1, residuals)."""
    design = np.column_stack([np.ones_like(lx), lx])
    xtx_inv = np.linalg.inv(design.T @ design)
    beta = xtx_inv @ (design.T @ ly)
    return beta, xtx_inv, ly - design @ beta


def fit_power_law(x, y, equation: str = "") -> PowerLawFit:
    """Fit ``y = c x^e`` by least squares on log10 y vs log10 x.

    Parameters
    ----------
    x, y : array-like  Positive abscissae and ordinates (>= 3 points) [any units].
    equation : str  Label stored in the result.

    Raises
    ------
    InputError  Fewer than 3 points, non-positive or non-finite values, or constant x.
    """
    x, y = _validate(x, y, "x", "y")
    lx, ly = np.log10(x), np.log10(y)
    beta, xtx_inv, resid = _ols(lx, ly)
    n = x.size
    s2 = float(resid @ resid) / (n - 2) if n > 2 else math.nan
    return _build(beta[0], beta[1], xtx_inv * s2, resid, ly, n, equation)


@dataclass(frozen=True)
class ScalingFits:
    """The fits of Eqs. 11-13 to one sweep.

    Attributes
    ----------
    a_max : PowerLawFit  a_max/g vs R_p (Eq. 11).
    t_max : PowerLawFit  t_max g/v0 vs R_p (Eq. 12).
    ipm : PowerLawFit  v0/(a_max t_max) vs R_p (Eq. 13), derived from the two fits with the
        covariance propagated (R^2 and scatter are those of log10(v0/(a t)) about it).
    n : int  Number of designs used.
    r_p_range : tuple of float  Smallest and largest R_p used [-].
    """

    a_max: PowerLawFit
    t_max: PowerLawFit
    ipm: PowerLawFit
    n: int
    r_p_range: tuple[float, float]

    def to_dict(self) -> dict:
        """Plain dictionary for JSON: ``{"a_max": {...}, "t_max": {...}, "ipm": {...}, "n": n}``."""
        return json_fields(self)


def combine_ipm(a_fit: PowerLawFit, t_fit: PowerLawFit, cross_covariance=None) -> tuple:
    """Eq. (13) from fits of Eqs. (11)-(12): ``c'' = 1/(c c')``, ``e'' = -(e + e')``.

    Parameters
    ----------
    a_fit, t_fit : PowerLawFit  The two fits.
    cross_covariance : 2x2 array, optional
        cov((log10 c, e), (log10 c', e')); zero when omitted (independent fits).

    Returns
    -------
    (log10 c'', e'', covariance 2x2)
    """
    cross = np.zeros((2, 2)) if cross_covariance is None else np.asarray(cross_covariance)
    cov = a_fit.covariance + t_fit.covariance + cross + cross.T
    b0 = -(math.log10(a_fit.coefficient) + math.log10(t_fit.coefficient))
    b1 = -(a_fit.exponent + t_fit.exponent)
    return b0, b1, cov


def fit_scaling_laws(r_p, a_max_g, tau_max) -> ScalingFits:
    """Fit Eqs. 11 and 12 over a sweep and derive Eq. 13 with propagated uncertainty.

    Parameters
    ----------
    r_p : array  R_p of each design [-].
    a_max_g : array  Peak deceleration a_max/g [-].
    tau_max : array  Dimensionless time of the peak t_max g / v0 [-].
    """
    x, ya = _validate(r_p, a_max_g, "r_p", "a_max_g")
    _, yt = _validate(r_p, tau_max, "r_p", "tau_max")
    lx, la, lt = np.log10(x), np.log10(ya), np.log10(yt)
    n = x.size
    beta_a, xtx_inv, ra = _ols(lx, la)
    beta_t, _, rt = _ols(lx, lt)
    dof = n - 2
    a_fit = _build(beta_a[0], beta_a[1], xtx_inv * (ra @ ra) / dof, ra, la, n, "Eq. 11")
    t_fit = _build(beta_t[0], beta_t[1], xtx_inv * (rt @ rt) / dof, rt, lt, n, "Eq. 12")
    cross = xtx_inv * float(ra @ rt) / dof
    b0, b1, cov = combine_ipm(a_fit, t_fit, cross)
    # residuals of log10(v0/(a t)) = -(la + lt) about the derived law are -(ra + rt)
    ipm_fit = _build(b0, b1, cov, -(ra + rt), -(la + lt), n, "Eq. 13")
    return ScalingFits(a_fit, t_fit, ipm_fit, n, (float(x.min()), float(x.max())))


def published_laws() -> dict:
    """The paper's Eqs. 11-13 as plain dictionaries (for printing beside a fit)."""
    return {
        "a_max": {
            "coefficient": EQ11_A_MAX.coefficient,
            "exponent": EQ11_A_MAX.exponent,
            "equation": "Eq. 11",
        },
        "t_max": {
            "coefficient": EQ12_T_MAX.coefficient,
            "exponent": EQ12_T_MAX.exponent,
            "equation": "Eq. 12",
        },
        "ipm": {
            "coefficient": EQ13_IPM.coefficient,
            "exponent": EQ13_IPM.exponent,
            "equation": "Eq. 13",
        },
    }


def select_lanes(ok, r_p, a_max_g, t_max_s, t_f_s, v0_m_s, all_peaks: bool = False):
    """Designs of a sweep used by the fits, their t_max g/v0, and the exclusions by reason.

    By default only interior peaks are used (0 < t_max < t_f): a peak at the start (t_max = 0,
    a_max = Z0 - 1) or at the end of slider descent does not follow an R_p power law.

    Parameters
    ----------
    ok : bool array  Lanes solved to Sigma_f.
    r_p, a_max_g : arrays  R_p [-] and a_max/g [-].
    t_max_s, t_f_s : arrays  Time of the peak and end of slider descent [s].
    v0_m_s : array  Speed at the start of slider descent [m/s].
    all_peaks : bool  Also use peaks at the end (peaks at t = 0 have no log t_max).

    Returns
    -------
    (use : bool array, tau_max : array [-], excluded : dict reason -> count)
        ``tau_max = t_max G0 / v0`` (nan on lanes that are not ok or hold a non-finite t_max,
        or a v0 that is not finite and > 0; those count as ``non_positive`` when ok): sweep files
        carry weight, not mass, so g = G0.
    """
    from chute.core.constants import G0

    ok = np.asarray(ok, dtype=bool)
    t_max, t_f = np.asarray(t_max_s, dtype=float), np.asarray(t_f_s, dtype=float)
    v0 = np.asarray(v0_m_s, dtype=float)
    with np.errstate(invalid="ignore"):
        good = ok & (np.asarray(r_p) > 0) & (np.asarray(a_max_g) > 0) & (t_max >= 0)
        good &= np.isfinite(t_max) & np.isfinite(v0) & (v0 > 0)
        at_start = good & (t_max <= 1e-12 * t_f)
        at_end = good & ~at_start & (t_max >= t_f * (1.0 - 1e-9))
    excluded = {"not_ok": int((~ok).sum()), "non_positive": int((ok & ~good).sum())}
    if all_peaks:
        use = good & ~at_start
        excluded["peak_at_start_t0"] = int(at_start.sum())
    else:
        use = good & ~at_start & ~at_end
        excluded["peak_at_start"] = int(at_start.sum())
        excluded["peak_at_end"] = int(at_end.sum())
    # only where t_max and v0 are finite and v0 > 0 (an unusable lane may hold inf or 0)
    tau = np.full(t_max.shape, np.nan)
    tau[good] = t_max[good] * G0 / v0[good]
    return use, tau, excluded


#: Largest own sweep of the scaling study (held in memory).
MAX_OWN_SWEEP = 2 * 10**6
#: Columns a sweep file needs for the scaling fits.
SWEEP_COLUMNS = ("v0_m_s", "r_p", "a_max_g", "t_max_s", "t_f_s")


def own_sweep(n: int, seed: int) -> tuple[dict, str]:
    """The random designs of ``chute sweep --n N --seed S`` (default ranges), batch-solved in
    memory; returns the columns (with ``ok``) and a note on where they come from."""
    from chute.studies.sweep import make_spec, solve_chunk

    if n < 3 or n > MAX_OWN_SWEEP:
        raise InputError(
            "n", f"needs 3 to {MAX_OWN_SWEEP:g} designs, got {n} (for more: chute sweep, input)"
        )
    d = dict(solve_chunk(make_spec(n=n, seed=seed), 0, n))
    d["ok"] = np.asarray(d["status"]) == 0
    return d, "chute.studies.sweep default ranges, chute.core.batch.solve_batch"


def read_sweep_columns(path: str, field: str = "input") -> dict:
    """The numeric columns of a sweep file (.csv or .parquet from ``chute sweep``) with ``ok``
    marking the rows usable for a fit; InputError ``field`` for a file that is not one."""
    try:
        import pandas as pd

        df = pd.read_parquet(path) if path.lower().endswith(".parquet") else pd.read_csv(path)
    except FileNotFoundError:
        raise InputError(field, f"no such file {path!r}") from None
    except Exception as exc:  # pandas raises many kinds for unreadable files
        raise InputError(field, f"cannot read {path!r} as CSV or Parquet: {exc}") from None
    need = list(SWEEP_COLUMNS)
    missing = [c for c in need if c not in df.columns]
    if missing:
        raise InputError(
            field, f"missing columns {', '.join(missing)} (expected a chute sweep file)"
        )
    bad = [c for c in need if df[c].dtype.kind not in "fiu"]
    if bad:
        raise InputError(field, f"columns {', '.join(bad)} of {path!r} are not numeric")
    d = {c: df[c].to_numpy(dtype=float) for c in df.columns if df[c].dtype.kind in "fiu"}
    status = df["status"].to_numpy() if "status" in df.columns else None
    ok = np.all(np.isfinite(np.column_stack([d[c] for c in need])), axis=1)
    ok &= (d["v0_m_s"] > 0.0) & (d["r_p"] > 0.0)  # rows a chute sweep cannot have written
    if status is not None:
        ok &= (status == 0) | (status == "ok") if status.dtype.kind in "iuO" else status == 0
    d["ok"] = ok
    return d


@dataclass(frozen=True, eq=False)
class ScalingResult(Result):
    """The scaling study: Eqs. 11-13 fitted over a sweep, beside the paper's fits.

    Attributes
    ----------
    fits : ScalingFits  The fitted laws.
    published : dict  The paper's laws (:func:`published_laws`).
    excluded : dict  Designs left out, by reason.
    source : dict  The sweep: ``{"input": path}`` or ``{"n_designs", "seed", "solver"}``.
    r_p, a_max_g, tau_max : ndarray  The designs fitted: R_p [-], a_max/g [-], t_max g/v0 [-].
    """

    fits: ScalingFits
    published: dict
    excluded: dict
    source: dict
    r_p: np.ndarray = field(repr=False)
    a_max_g: np.ndarray = field(repr=False)
    tau_max: np.ndarray = field(repr=False)

    def to_dict(self) -> dict:
        """The JSON of ``chute scaling --json``."""
        out = self.fits.to_dict()
        for key in ("a_max", "t_max", "ipm"):
            out[key]["published"] = self.published[key]
        out["excluded"] = self.excluded
        out["source"] = self.source
        return out

    def to_frame(self):
        """One row a design fitted: ``r_p``, ``a_max_g``, ``tau_max`` (pandas)."""
        import pandas as pd

        return pd.DataFrame({"r_p": self.r_p, "a_max_g": self.a_max_g, "tau_max": self.tau_max})

    #: the panels of :meth:`plot`, main first
    PANELS: ClassVar[tuple[str, ...]] = ("a_max", "t_max")
    SAVE_DPI: ClassVar[int] = 130

    def plot(self, ax=None):
        """Fig. 9 (log-log cloud and fits): ``ax`` None (a new figure of both panels), one Axes
        (the a_max panel) or two Axes (:attr:`PANELS`); returns what was drawn on."""
        from chute.plotting.scaling import plot_fig9

        return plot_fig9(self.r_p, self.a_max_g, self.tau_max, self.fits, axes=ax)


def scaling_study(
    input: str | None = None, n: int = 2000, seed: int = 1, all_peaks: bool = False
) -> ScalingResult:
    """Fit Eqs. 11-13 over a sweep file (``input``) or an own random sweep of ``n`` designs.

    Parameters
    ----------
    input : str, optional  A sweep file (.csv or .parquet from ``chute sweep``).
    n, seed : int  Size and seed of the own sweep (without ``input``).
    all_peaks : bool  Also use designs whose peak is at the start or end of slider descent.
    """
    if input:
        d, source = read_sweep_columns(input), {"input": input}
    else:
        d, solver = own_sweep(n, seed)
        source = {"n_designs": n, "seed": seed, "solver": solver}
    use, tau, excluded = select_lanes(
        d["ok"], d["r_p"], d["a_max_g"], d["t_max_s"], d["t_f_s"], d["v0_m_s"], all_peaks
    )
    if use.sum() < 3:
        raise InputError(
            "input" if input else "n",
            f"only {int(use.sum())} usable designs; a fit needs at least 3",
        )
    fits = fit_scaling_laws(d["r_p"][use], d["a_max_g"][use], tau[use])
    return ScalingResult(
        fits, published_laws(), excluded, source, d["r_p"][use], d["a_max_g"][use], tau[use]
    )
