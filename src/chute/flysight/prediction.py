"""Calibrated prediction of a jump's opening g from a population of jumps (issues 21 and 30).

Each jump's JSON (:class:`chute.flysight.report.FlysightReport`) gives its measured
``opening_g`` (and its sampling uncertainty ``opening_g_sd``, where known) and the model's
inputs and parameters: v_ff, air density, weight, t_ep and v0 at the start of slider descent
(measured when the stages were measured), the fitted K and the model's Sigma0.

**The prediction (``scores.model``): the physics carry, shrunk by what the other jumps say it
carries** (issue 30, item 2). Jump *i* is predicted from its conditions (v_ff, air density,
weight and, where measured, its speed at the start of slider descent, all measured before the
main peak) and what the *other* jumps measured:

1. **v0 model, chosen by the data** (:func:`fit_v0_model`). The speed at the start of slider
   descent is predicted from v_ff by one of three models, each fitted to the other jumps whose
   v0 was measured (a plateau): ``"canopy_release"``, the slider starts down at a speed of the
   canopy's own (the median measured v0; v_ff does not matter), ``"eq8"``, the paper's Eq. 8
   from v_ff over the median measured t_ep under the median model Sigma0, and
   ``"linear_v_ff"``, a least-squares line v0 = a + b v_ff (between the two). The one with the
   smallest leave-one-out error on the measured v0 is used and reported (``v0_model``).
2. **Two carries.** The **physics carry** ``D_ij = log P(i; j) - log P(j; j)``, with ``P(i; j) = 1 + 0.360
   R_p^0.332`` (Eq. 11 with Eq. 10's R_p) at jump *i*'s v0, density and weight and jump *j*'s
   K / rho (Eq. 7: K is proportional to rho). Jump *i*'s v0 is its own measured one when it
   has one (the GNSS speed at the start of its slider descent, measured before its main peak,
   as the paper's workflow takes each jump's own t_ep), else the v0 model's from its v_ff. A
   jump that is not usable (below) carries with K pooled over the usable ones (the geometric
   mean of K / rho). Jump *i*'s own fitted K is never used for its own prediction: it is
   fitted to the peak being predicted.
   The **plateau carry** (:func:`plateau_carry`) is the other candidate: ``D_ij = log(Z_i /
   Z_j)`` with ``Z`` the measured early-pressurization plateau's |f| level, the canopy's drag
   over the weight as slider descent starts (the IPM's Z0, measured before the main peak): a
   canopy that pulls harder through early pressurization pulls harder at the main peak (on
   issue 30's real-like populations r(log opening g, plateau level) = 0.45, against 0.33 for
   v_ff and 0.25 for v0). A jump without a plateau carries nothing by it.
3. **Members**: every other jump's measured opening g carried to jump *i* with a shrunk
   exponent, ``g_ij = g_j exp(beta D_ij)``. ``beta = 1`` is the full carry, ``beta = 0`` the
   jumper's own climatology (the other jumps' opening g as measured).
4. **beta and the carry are learned from the other jumps** by nested leave-one-out: on the
   n - 1 jumps other than *i*, each is predicted from the rest for every beta of
   :data:`BETA_GRID` and both carries; for each carry the beta of the smallest mean CRPS is
   kept, unless a beta nearer 0 scores within one standard error of it (the one-standard-error
   rule: a weak signal is not taken), and the carry whose kept beta scores better is used. Jump
   *i*'s own opening g never enters its own prediction (``beta`` and ``carry`` per jump in
   ``jumps``).

When the members are exchangeable (the model carries the conditions right, or beta = 0), their
quantiles are calibrated intervals (:func:`interval`).

**Left out of what is fitted**: a jump that is not plausible, not described, or whose K is at
a bound of its search (``usable_for_prediction`` false) gives no K and no v0 to the pooled
models; its opening g is a measurement and stays a member.

**Baselines** (ensembles of the same size): ``climatology``, the other jumps' opening g as
measured; ``v_ff_squared``, ``1 + (g_j - 1) (v_ff_i / v_ff_j)^2``; ``physics_carry``, the
unshrunk carry of issue 21 (each other jump's own K, Sigma0 and W, :func:`ensembles`).

**One basis**: the jumps are compared on their opening-g basis when they all share one; a
population that mixes jumps with and without an IMU is compared on the GNSS basis, which every
jump has (``opening_g_gnss``) (``opening_g_basis_used``).

**Scores, leave-one-out**: coverage of the central 50 % and 90 % intervals (order statistics
of the ensemble, :func:`interval`), CRPS (ensemble form ``E|X - y| - E|X - X'| / 2``, [g]) of
each, the same with each observation's sampling uncertainty (``crps_g_with_observation_sd``:
``E|X - Y| - E|X - X'| / 2 - E|Y - Y'| / 2`` with ``Y ~ N(y, opening_g_sd^2)``, the integrated
squared distance between the forecast's and the observation's distributions), and the point
skill of each ensemble's median (median and mean |error|, correlation). ``signal`` gives the
correlation of the opening g with v_ff, t_ep, density, Sigma0 and the path angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from chute.core.constants import G0
from chute.core.inputs import v0_from_early_pressurization
from chute.core.ipm import r_p

#: the opening-g basis every jump has (docs/flysight.md, "Opening g")
GNSS_BASIS = "gnss_specific_force"
#: The shrinkage exponents tried (0: climatology; 1: the full physics carry) [-].
BETA_GRID = tuple(round(0.1 * i, 1) for i in range(16))
#: A beta nearer 0 is kept when its mean CRPS is within this many standard errors (of the
#: paired differences) of the best one's: the one-standard-error rule (chosen with the round-2
#: real-like generator and the physics carry alone, on ten populations of 30-60 jumps: pooled
#: CRPS skill +6.0 %, the worst population +0.7 % worse than its climatology; with 0.5: +8.3 %
#: and +2.3 %; with 0: noise chose beta up to 1 where it hurt; not re-tuned since).
SE_RULE = 1.0
#: The v0 models compared (module docstring, step 1).
V0_MODELS = ("canopy_release", "eq8", "linear_v_ff")
#: Fewest measured v0 to choose a v0 model from (fewer: Eq. 8, the paper's).
MIN_V0_MEASURED = 5


@dataclass(frozen=True)
class JumpInputs:
    """What the prediction reads from one jump's JSON [SI].

    Attributes
    ----------
    file : str  The jump's file.
    g : float  Opening g on the basis compared [g].
    g_sd : float  Its sampling uncertainty (0 when not given) [g].
    basis : str or None  The basis.
    v_ff : float  Free-fall speed at deployment [m/s].
    rho : float  Air density [kg/m^3].
    weight : float  Weight [N].
    t_ep : float  The fit's t_ep [s].
    t_ep_measured, v0_measured : float or None  Measured at the start of slider descent (a
        plateau) [s], [m/s].
    k : float  Fitted K [-].
    sigma0 : float  The model's Sigma0 (jumper included) [m^2].
    sigma0_canopy : float or None  The canopy's measured Sigma0 [m^2].
    path_angle : float or None  Path angle at deployment [deg].
    usable : bool  Its fitted K and measured stages may enter the pooled models (plausible,
        described, K not at a bound).
    plateau_level : float or None  The measured early-pressurization plateau's |f| level (IMU)
        [g].
    """

    file: str
    g: float
    g_sd: float
    basis: str | None
    v_ff: float
    rho: float
    weight: float
    t_ep: float
    t_ep_measured: float | None
    v0_measured: float | None
    k: float
    sigma0: float
    sigma0_canopy: float | None
    path_angle: float | None
    usable: bool
    plateau_level: float | None = None

    def to_dict(self) -> dict:
        """JSON object (SI, unit-suffixed keys)."""
        return {
            "file": self.file, "opening_g": self.g, "opening_g_sd": self.g_sd,
            "basis": self.basis, "v_ff_m_s": self.v_ff, "density_kg_m3": self.rho,
            "weight_n": self.weight, "t_ep_s": self.t_ep,
            "t_ep_measured_s": self.t_ep_measured, "v0_measured_m_s": self.v0_measured,
            "k": self.k, "sigma0_m2": self.sigma0, "usable_for_prediction": self.usable,
            "plateau_level_g": self.plateau_level,
        }  # fmt: skip


def common_basis(jumps: list[dict]) -> str | None:
    """The opening-g basis the jumps are compared on: theirs when they all share one, else the
    GNSS basis, which every jump has (an IMU peak is not predicted from GNSS peaks)."""
    bases = {d.get("opening_g_basis") for d in jumps if "error" not in d}
    return bases.pop() if len(bases) == 1 else GNSS_BASIS


def _opening_g(d: dict, basis: str | None) -> tuple[float | None, float]:
    """(opening g, its sd) of a jump's JSON on ``basis`` [g] (None: not on it)."""
    if d.get("opening_g_basis") == basis:
        return d.get("opening_g"), float(d.get("opening_g_sd") or 0.0)
    if basis == GNSS_BASIS:
        return d.get("opening_g_gnss"), float(d.get("opening_g_gnss_sd") or 0.0)
    return None, 0.0


def usable_for_prediction(d: dict) -> bool:
    """Whether a jump's fitted K and measured stages may enter the pooled models: plausible,
    described (``described``, when the JSON has it), K not at a bound."""
    if "usable_for_prediction" in d:
        return bool(d["usable_for_prediction"])
    return (
        bool(d.get("plausible", True))
        and bool(d.get("described", True))
        and "k" not in (d.get("at_bound") or [])
    )


def _inputs(d: dict, basis: str | None) -> JumpInputs | None:
    """The prediction inputs of one jump's JSON on ``basis``, or None when it cannot take part."""
    if "error" in d:
        return None
    g, g_sd = _opening_g(d, basis)
    if g is None or not math.isfinite(g):
        return None
    st = d.get("stages") or {}
    t_ep_meas = st.get("t_ep_s") if d.get("stages_used") and st.get("plateau_found") else None
    return JumpInputs(
        file=d["file"],
        g=float(g),
        g_sd=g_sd if math.isfinite(g_sd) else 0.0,
        basis=basis,
        v_ff=float(d["v_ff_m_s"]),
        rho=float(d["inputs"]["density_kg_m3"]),
        weight=float(d["inputs"]["weight_n"]),
        t_ep=float(d["t_ep_s"]),
        t_ep_measured=t_ep_meas,
        v0_measured=(st.get("v0_m_s") if t_ep_meas is not None else None),
        k=float(d["k"]) if d.get("k") is not None else math.nan,
        sigma0=float(d.get("sigma0_model_m2") or d["inputs"]["sigma0_m2"]),
        sigma0_canopy=(st.get("sigma0_m2") if t_ep_meas is not None else None),
        path_angle=d.get("path_angle_deg"),
        usable=usable_for_prediction(d),
        plateau_level=st.get("plateau_level_g") if st.get("plateau_found") else None,
    )


def _peak_law(v0, weight, rho, k):
    """1 + Eq. 11's a_max/g at the start-of-slider-descent speed ``v0`` [m/s] [g] (floats or
    arrays)."""
    return 1.0 + 0.360 * r_p(rho, k, v0, weight, G0) ** 0.332


def _v0_eq8(v_ff, t_ep, sigma0, weight, rho) -> np.ndarray:
    """Eq. 8 on arrays (:func:`chute.core.inputs.v0_from_early_pressurization`, mass W / g0)
    [m/s]."""
    v_t = np.sqrt(2.0 * weight / (rho * sigma0))
    d = weight / G0 / (rho * sigma0)
    a = (v_ff - v_t) / (v_ff + v_t)
    e = np.exp(-v_t * np.maximum(t_ep, 0.0) / d)
    return v_t * (1.0 + a * e) / (1.0 - a * e)


def ensembles(jumps: list[dict]) -> tuple[list[JumpInputs], dict[str, np.ndarray]]:
    """Issue 21's unshrunk physics carry and the baselines: (inputs of the jumps used,
    {"model", "climatology", "v_ff_squared"}: n x (n-1) arrays), ``model`` being the carry of each other jump's opening g by
    Eq. 11 with its own K, Sigma0 and W (``physics_carry`` in the scores): with both jumps'
    v0 measured, Eq. 11 between them; else Eq. 8's v0 from jump *i*'s v_ff over its measured
    t_ep (else jump *j*'s t_ep) under jump *j*'s Sigma0."""
    basis = common_basis(jumps)
    xs = [x for x in (_inputs(d, basis) for d in jumps) if x is not None]
    n = len(xs)

    def col(name):
        return np.array([getattr(x, name) for x in xs], float)

    g, v_ff, rho, w, k, t_ep, s0 = (
        col(c) for c in ("g", "v_ff", "rho", "weight", "k", "t_ep", "sigma0")
    )
    v0m = np.array([np.nan if x.v0_measured is None else x.v0_measured for x in xs], float)
    t_m = np.array([np.nan if x.t_ep_measured is None else x.t_ep_measured for x in xs], float)
    ok_k = np.isfinite(k) & (k > 0)  # a jump the model does not describe has no K
    k = np.where(ok_k, k, math.exp(np.mean(np.log(k[ok_k]))) if ok_k.any() else 0.0786)
    own = _peak_law(_v0_eq8(v_ff, t_ep, s0, w, rho), w, rho, k)
    # [i, j]: jump i's conditions, jump j's parameters
    k_i = k[None, :] * rho[:, None] / rho[None, :]
    rho_i = np.broadcast_to(rho[:, None], (n, n))
    t_ij = np.where(np.isfinite(t_m)[:, None], t_m[:, None], t_ep[None, :])
    g_eq8 = _peak_law(_v0_eq8(v_ff[:, None], t_ij, s0[None, :], w[None, :], rho_i),
                            w[None, :], rho_i, k_i) / own[None, :]  # fmt: skip
    both = np.isfinite(v0m)[:, None] & np.isfinite(v0m)[None, :]
    with np.errstate(invalid="ignore"):
        g_meas = _peak_law(v0m[:, None], w[None, :], rho_i, k_i) / _peak_law(
            v0m[None, :], w[None, :], rho[None, :], k[None, :]
        )
    ratio = np.where(both, g_meas, g_eq8)
    off = ~np.eye(n, dtype=bool)
    out = {
        "model": (g[None, :] * ratio)[off].reshape(n, max(n - 1, 0)),
        "climatology": np.broadcast_to(g[None, :], (n, n))[off].reshape(n, max(n - 1, 0)),
        "v_ff_squared": (1.0 + (g[None, :] - 1.0) * (v_ff[:, None] / v_ff[None, :]) ** 2)[
            off
        ].reshape(n, max(n - 1, 0)),
    }
    return xs, out


@dataclass(frozen=True)
class V0Model:
    """A fitted v0 model (module docstring, step 1).

    Attributes
    ----------
    name : str  One of :data:`V0_MODELS`.
    v0_release : float  ``canopy_release``'s speed: the median measured v0 [m/s].
    t_ep : float  ``eq8``'s median measured t_ep [s].
    sigma0 : float  ``eq8``'s median model Sigma0 [m^2].
    intercept, slope : float  ``linear_v_ff``'s line [m/s], [-].
    loo_rmse : dict  Leave-one-out RMS error of each model on the measured v0 [m/s].
    n_measured : int  Jumps with a measured v0 it was fitted to.
    """

    name: str
    v0_release: float
    t_ep: float
    sigma0: float
    intercept: float
    slope: float
    loo_rmse: tuple[tuple[str, float], ...] = ()
    n_measured: int = 0

    def v0(self, x: JumpInputs, name: str | None = None) -> float:
        """Predicted v0 of jump ``x`` [m/s] (by model ``name``, default the chosen one)."""
        name = name or self.name
        # a slider released at a speed of its own is released at once below it: the canopy
        # never speeds the jumper up during early pressurization (v0 <= v_ff)
        if name == "canopy_release":
            return min(self.v0_release, x.v_ff)
        if name == "linear_v_ff":
            return min(self.intercept + self.slope * x.v_ff, x.v_ff)
        return v0_from_early_pressurization(x.v_ff, self.t_ep, self.sigma0, x.weight, x.rho, None)

    def to_dict(self) -> dict:
        """JSON object: the chosen model, the candidates' errors, their parameters."""
        rmse = dict(self.loo_rmse)
        return {
            "chosen": self.name,
            "n_measured": self.n_measured,
            "loo_rmse_m_s": rmse,
            "canopy_release_v0_m_s": self.v0_release,
            "eq8_t_ep_s": self.t_ep,
            "eq8_sigma0_m2": self.sigma0,
            "linear_v_ff_intercept_m_s": self.intercept,
            "linear_v_ff_slope": self.slope,
            "supported": _v0_sentence(self.name, rmse, self.n_measured),
        }


def _v0_sentence(name: str, rmse: dict, n: int) -> str:
    if n < MIN_V0_MEASURED:
        return (
            f"{n} jumps with a measured v0 (fewer than {MIN_V0_MEASURED}): Eq. 8 from v_ff, "
            "the paper's, is used untested"
        )
    words = {
        "canopy_release": "the slider's release speed is a property of the canopy (v0 does "
        "not follow v_ff)",
        "eq8": "Eq. 8: v0 follows from v_ff over t_ep",
        "linear_v_ff": "v0 follows v_ff partly (a line between a fixed release speed and Eq. 8)",
    }
    errs = ", ".join(f"{k} {v:.2f}" for k, v in rmse.items())
    return f"the data support {words[name]}: leave-one-out RMS error [m/s] {errs} on {n} jumps"


def _line(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    if x.size < 2 or np.ptp(x) == 0:
        return float(np.mean(y)), 0.0
    b, a = np.polyfit(x, y, 1)
    return float(a), float(b)


def _fit_v0(train: list[JumpInputs]) -> V0Model:
    """The three v0 models' parameters fitted to ``train`` (name left to choose)."""
    meas = [x for x in train if x.v0_measured is not None]
    sig = [x.sigma0 for x in train if x.usable] or [x.sigma0 for x in train]
    t_eps = [x.t_ep_measured for x in meas if x.t_ep_measured is not None]
    t_ep = float(np.median(t_eps)) if t_eps else float(np.median([x.t_ep for x in train]))
    if meas:
        v = np.array([x.v0_measured for x in meas], float)
        a, b = _line(np.array([x.v_ff for x in meas], float), v)
        release = float(np.median(v))
    else:
        a, b, release = math.nan, math.nan, math.nan
    return V0Model(
        name="eq8", v0_release=release, t_ep=t_ep, sigma0=float(np.median(sig)),
        intercept=a, slope=b, n_measured=len(meas),
    )  # fmt: skip


def _loo_medians(x: np.ndarray) -> np.ndarray:
    """The median of ``x`` without each of its elements, in turn."""
    n = x.size
    order = np.sort(x)
    rank = np.argsort(np.argsort(x, kind="stable"), kind="stable")
    out = np.empty(n)
    for i in range(n):
        rest = np.delete(order, rank[i])
        out[i] = np.median(rest)
    return out


def fit_v0_model(train: list[JumpInputs]) -> V0Model:
    """The v0 model the data support (module docstring, step 1): each candidate's
    leave-one-out RMS error over ``train``'s usable jumps with a measured v0, the smallest
    chosen (Eq. 8 with fewer than :data:`MIN_V0_MEASURED` of them). In each leave-one-out
    step every parameter (median v0; median t_ep and Sigma0; the line) is refitted without
    the jump (the median Sigma0 over the usable jumps is kept: one jump moves it by at most
    one rank)."""
    use = [x for x in train if x.usable]
    base = _fit_v0(use or train)
    meas = [x for x in use if x.v0_measured is not None]
    n = len(meas)
    if n < MIN_V0_MEASURED:
        return base
    v = np.array([x.v0_measured for x in meas], float)
    v_ff = np.array([x.v_ff for x in meas], float)
    w = np.array([x.weight for x in meas], float)
    rho = np.array([x.rho for x in meas], float)
    t_m = np.array([x.t_ep_measured for x in meas], float)
    release = np.minimum(_loo_medians(v), v_ff)
    eq8 = _v0_eq8(v_ff, _loo_medians(t_m), base.sigma0, w, rho)
    # the line's leave-one-out residuals: r_i / (1 - h_ii)
    x_c = v_ff - v_ff.mean()
    sxx = float(np.sum(x_c**2))
    if sxx > 0:
        slope = float(np.sum(x_c * (v - v.mean())) / sxx)
        fit = v.mean() + slope * x_c
        h = 1.0 / n + x_c**2 / sxx
        line = v - (v - fit) / (1.0 - h)
    else:
        line = release
    line = np.minimum(line, v_ff)
    rmse = {
        name: float(np.sqrt(np.mean((pred - v) ** 2)))
        for name, pred in (("canopy_release", release), ("eq8", eq8), ("linear_v_ff", line))
    }
    best = min(V0_MODELS, key=lambda m: rmse[m] if math.isfinite(rmse[m]) else math.inf)
    return replace(base, name=best, loo_rmse=tuple(rmse.items()), n_measured=n)


def _k_per_rho(train: list[JumpInputs]) -> float:
    """Pooled K / rho: the geometric mean over the usable jumps (all when none is) [m^3/kg]."""
    ks = [x.k / x.rho for x in train if x.usable and x.k > 0] or [
        x.k / x.rho for x in train if x.k > 0
    ]
    return float(np.exp(np.mean(np.log(ks)))) if ks else 0.0786 / 1.06


def carries(xs: list[JumpInputs], train: list[JumpInputs]) -> tuple[np.ndarray, V0Model]:
    """The log physics carries ``D[i, j] = log P(i; j) - log P(j; j)`` (module docstring,
    step 2): ``P(i; j)`` is 1 + Eq. 11's a_max/g at jump *i*'s v0, density and weight with jump
    *j*'s K / rho (the pooled one when *j* is not usable), the v0 model and pooled K fitted to
    ``train``."""
    v0m = fit_v0_model(train)
    kr = _k_per_rho(train)
    v0 = np.array([max(_v0_of(x, v0m), 1.0) for x in xs])
    rho = np.array([x.rho for x in xs])
    w = np.array([x.weight for x in xs])
    k_rho = np.array([x.k / x.rho if x.usable and x.k > 0 else kr for x in xs])
    # P[i, j]: jump i's conditions, jump j's K / rho
    logp = np.log(_peak_law(v0[:, None], w[:, None], rho[:, None], k_rho[None, :] * rho[:, None]))
    return logp - np.diag(logp)[None, :], v0m


def _v0_of(x: JumpInputs, v0m: V0Model) -> float:
    """The v0 of a jump's carry [m/s]: its own measured v0 (the GNSS speed at the start of its
    slider descent, measured before its main peak) when it has one, else the v0 model's."""
    return float(x.v0_measured) if x.v0_measured is not None else v0m.v0(x)


def _crps_rows(members: np.ndarray, y: np.ndarray) -> np.ndarray:
    """CRPS of each row's ensemble (last axis) for the outcomes ``y``."""
    m = np.sort(members, axis=-1)
    n = m.shape[-1]
    w = (2 * np.arange(1, n + 1) - n - 1) / (n * n)
    e_xx = 2.0 * np.sum(w * m, axis=-1)
    return np.mean(np.abs(m - y[..., None]), axis=-1) - 0.5 * e_xx


def choose_beta(logg: np.ndarray, carry: np.ndarray) -> tuple[float, np.ndarray]:
    """The shrinkage exponent learned from these jumps (module docstring, step 4): each jump
    predicted from the others, ``g_j exp(beta carry[i, j])``, for every beta of
    :data:`BETA_GRID`; returns (beta, mean CRPS of each beta [g])."""
    n = logg.size
    off = ~np.eye(n, dtype=bool)
    d = carry[off].reshape(n, n - 1)
    lg = np.broadcast_to(logg[None, :], (n, n))[off].reshape(n, n - 1)
    g = np.exp(logg)
    betas = np.array(BETA_GRID)
    members = np.exp(lg[None, :, :] + betas[:, None, None] * d[None, :, :])  # beta x n x n-1
    crps = _crps_rows(members, np.broadcast_to(g, (betas.size, n)))
    mean = crps.mean(axis=1)
    best = int(np.argmin(mean))
    # one-standard-error rule, on the paired differences to the best beta
    diff = crps - crps[best]
    se = diff.std(axis=1, ddof=1) / math.sqrt(n) if n > 1 else np.zeros(betas.size)
    ok = [b for b in range(best + 1) if mean[b] - mean[best] <= SE_RULE * se[b]]
    return float(betas[ok[0] if ok else best]), mean


#: Up to this many jumps beta is learned for each jump on all the others (exact nested
#: leave-one-out, O(n^3)); above, on folds (:data:`FOLDS`) with the inner leave-one-out on at
#: most this many of the other folds' jumps (a seeded draw).
NESTED_MAX = 120
FOLDS = 10


def plateau_carry(xs: list[JumpInputs], train: list[JumpInputs]) -> np.ndarray:
    """The log carries by the measured early-pressurization plateau, ``D[i, j] = log(Z_i /
    Z_j)`` (module docstring, step 2): ``Z`` the plateau's |f| level [g], the canopy's drag over
    the weight as slider descent starts (the IPM's Z0); a jump without a measured plateau takes
    the median of ``train``'s (it carries nothing of its own)."""
    lv = [x.plateau_level for x in train if x.plateau_level is not None and x.plateau_level > 0]
    fill = float(np.median(lv)) if lv else 1.0
    z = np.log(
        [x.plateau_level if x.plateau_level is not None and x.plateau_level > 0 else fill
         for x in xs]
    )  # fmt: skip
    return z[:, None] - z[None, :]


#: The carries the nested leave-one-out chooses from (module docstring, steps 2 and 4).
CARRIES = ("physics", "plateau")


def shrunk_ensembles(
    xs: list[JumpInputs],
) -> tuple[np.ndarray, np.ndarray, list[str], V0Model]:
    """The prediction's ensembles (module docstring): (n x (n-1) members [g], beta of each
    jump, the carry used for each (``"climatology"`` where beta is 0), the v0 model fitted to
    all the jumps). Above :data:`NESTED_MAX` jumps, beta, the carry and the pooled models are
    learned per fold of :data:`FOLDS` on the other folds."""
    n = len(xs)
    logg = np.log(np.array([x.g for x in xs]))
    out = np.full((n, max(n - 1, 0)), np.nan)
    beta = np.zeros(n)
    used = ["climatology"] * n
    if n <= NESTED_MAX:
        groups = [np.array([i]) for i in range(n)]
    else:
        order = np.random.default_rng(0).permutation(n)
        groups = [np.sort(g) for g in np.array_split(order, FOLDS)]
    rng = np.random.default_rng(1)
    for group in groups:
        train_idx = np.setdiff1d(np.arange(n), group)
        train = [xs[j] for j in train_idx]
        cands = {"physics": carries(xs, train)[0], "plateau": plateau_carry(xs, train)}
        inner = train_idx
        if inner.size > NESTED_MAX:
            inner = np.sort(rng.choice(train_idx, NESTED_MAX, replace=False))
        best = None
        for name in CARRIES:
            b, crps = choose_beta(logg[inner], cands[name][np.ix_(inner, inner)])
            score = float(crps[BETA_GRID.index(b)])
            if best is None or score < best[0]:
                best = (score, name, b)
        _, name, b = best  # type: ignore[misc]
        for i in group:
            keep = np.arange(n) != i
            beta[i] = b
            used[i] = name if b > 0 else "climatology"
            out[i] = np.exp(logg[keep] + b * cands[name][i, keep])
    return out, beta, used, fit_v0_model(xs)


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


def crps_with_observation_sd(members: np.ndarray, y: float, sd: float) -> float:
    """``E|X - Y| - E|X - X'| / 2 - E|Y - Y'| / 2`` for the ensemble ``members`` and an
    observation ``Y ~ N(y, sd^2)`` [same unit as y]: :func:`crps_ensemble` when ``sd`` is 0."""
    if not sd > 0:
        return crps_ensemble(members, y)
    from scipy.stats import norm

    m = np.asarray(members, float)
    m = m[np.isfinite(m)]
    if m.size == 0:
        return math.nan
    z = (m - y) / sd
    e_xy = float(np.mean(sd * (2.0 * norm.pdf(z) + z * (2.0 * norm.cdf(z) - 1.0))))
    half_e_xx = float(np.mean(np.abs(m - y))) - crps_ensemble(m, y)
    return e_xy - half_e_xx - sd / math.sqrt(math.pi)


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


def _scores(e: np.ndarray, y: np.ndarray, sd: np.ndarray, *, correlation: bool) -> dict:
    """Leave-one-out scores of the ensembles ``e`` (one row a jump) for the outcomes ``y``."""
    n = y.size
    lo50, hi50 = np.array([interval(r, 0.5) for r in e]).T
    lo90, hi90 = np.array([interval(r, 0.9) for r in e]).T
    med = np.nanmedian(e, axis=1)
    crps = np.array([crps_ensemble(e[i], y[i]) for i in range(n)])
    crps_sd = np.array([crps_with_observation_sd(e[i], y[i], sd[i]) for i in range(n)])
    err = med - y
    return {
        "coverage_50": float(np.mean((y >= lo50) & (y <= hi50))),
        "coverage_90": float(np.mean((y >= lo90) & (y <= hi90))),
        "crps_g": float(np.mean(crps)),
        "crps_g_with_observation_sd": float(np.mean(crps_sd)),
        "median_abs_error_g": float(np.median(np.abs(err))),
        "mean_abs_error_g": float(np.mean(np.abs(err))),
        "correlation": _corr(med, y) if correlation else None,
        "mean_interval_90_width_g": float(np.mean(hi90 - lo90)),
    }


def prediction(jumps: list[dict]) -> dict:
    """The population JSON's ``prediction`` object (method: module docstring)."""
    xs, ens = ensembles(jumps)
    n = len(xs)
    if n < 5:
        return {"n": n, "note": "fewer than 5 jumps with an opening g: no prediction"}
    y = np.array([x.g for x in xs])
    sd = np.array([x.g_sd for x in xs])
    model, beta, used, v0m = shrunk_ensembles(xs)
    named = {
        "model": model,
        "climatology": ens["climatology"],
        "v_ff_squared": ens["v_ff_squared"],
        "physics_carry": ens["model"],
    }
    scores = {
        name: _scores(e, y, sd, correlation=name != "climatology") for name, e in named.items()
    }
    c_m, c_c = scores["model"]["crps_g"], scores["climatology"]["crps_g"]
    bases = sorted({d["opening_g_basis"] for d in jumps if d.get("opening_g_basis")})
    n_unusable = sum(not x.usable for x in xs)
    return {
        "n": n,
        "opening_g_basis_used": xs[0].basis,
        "method": "leave-one-out; every other jump's opening g carried to this jump's "
        "conditions by Eq. 11 (v0 from the data-chosen v0 model, K pooled over the other "
        "plausible jumps, scaled with rho) with the exponent beta learned from the other "
        "jumps by nested leave-one-out (beta 0: the jumper's own climatology)",
        "opening_g_bases": bases,
        "scores": scores,
        "crps_skill_vs_climatology": float(1.0 - c_m / c_c) if c_c > 0 else None,
        "beats_climatology": bool(c_m < c_c),
        "shrinkage": {
            "beta_grid": list(BETA_GRID),
            "beta_median": float(np.median(beta)),
            "beta_min": float(beta.min()),
            "beta_max": float(beta.max()),
            "n_left_out_of_fits": n_unusable,
            "carries_used": {c: used.count(c) for c in (*CARRIES, "climatology")},
            "note": "beta 1: the full physics carry; 0: the other jumps' opening g as measured",
        },
        "v0_model": v0m.to_dict(),
        "signal": {
            "correlation_with_v_ff": _corr([x.v_ff for x in xs], y),
            "correlation_with_t_ep": _corr([x.t_ep for x in xs], y),
            "correlation_with_density": _corr([x.rho for x in xs], y),
            "correlation_with_sigma0": _corr(
                [np.nan if x.sigma0_canopy is None else x.sigma0_canopy for x in xs], y
            ),
            "correlation_with_path_angle": _corr(
                [np.nan if x.path_angle is None else x.path_angle for x in xs], y
            ),
            "correlation_with_v0_measured": _corr(
                [np.nan if x.v0_measured is None else x.v0_measured for x in xs], y
            ),
        },
        "jumps": [
            {
                "file": x.file,
                "opening_g": float(y[i]),
                "opening_g_sd": float(sd[i]),
                "predicted_median_g": float(np.nanmedian(model[i])),
                "interval_50_g": list(interval(model[i], 0.5)),
                "interval_90_g": list(interval(model[i], 0.9)),
                "beta": float(beta[i]),
                "carry": used[i],
                "usable_for_prediction": x.usable,
            }
            for i, x in enumerate(xs)
        ],
    }
