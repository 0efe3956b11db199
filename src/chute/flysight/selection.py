"""Which model explains a real opening (issue 21, item 2): the IPM against the power law.

On each jump the two-stage IPM (the fit of :mod:`chute.flysight.fit`) and the power-law
drag-area growth of :mod:`chute.methods.power_law`,

    Sigma(t) = Sigma0 + (Sigma_f - Sigma0) ((t - t_s) / t_f)^j,    t_s <= t <= t_s + t_f,

(Sigma0 before t_s, Sigma_f after; ``t_s`` the start of inflation, line stretch), with the
payload equation ``m dv/dt = W - 1/2 rho Sigma v^2`` (Eq. 1) and ``|f| = 1/2 rho Sigma v^2 / W``,
are compared on the same residuals: the GNSS 3-D speed over the IPM fit's window, each divided by
its sAcc (floor 0.1 m/s), and the IMU |f| over the IPM fit's window (the line-stretch spike
excluded as the IPM fit excludes it), divided by the IPM fit's RMS |f| residual (floor 0.05 g; one
weight for every model). The whole-opening sequence model (:mod:`chute.flysight.sequence`) joins
when asked (``compare_models="all"``): it is slow.

Power-law parameters fitted: ``t_s`` (held to the measured line stretch within its uncertainty
when the IMU measured it, as the IPM fit is), ``t_f`` and ``j``; Sigma0 and Sigma_f are the
IPM fit's (Sigma0 measured from the plateau or the main rise, the jumper's drag area included). The
fill constant is Knacke's ``n_fill = t_f v_s / D_0`` with ``v_s`` the speed at t_s and
``D_0 = sqrt(4 S / pi)``, ``S = Sigma_f / cd_final`` (the canopy's, without the jumper's).

Information criteria (Gaussian likelihood of the N weighted data residuals r_i with one unknown
common variance, maximised: ``-2 ln L = N ln(RSS / N) + N (1 + ln 2 pi)``, RSS = sum r_i^2):

    AIC = N ln(RSS / N) + 2 k,        BIC = N ln(RSS / N) + k ln N

(the constant dropped: the same for every model), k = the model's fitted parameters (the common
variance is the same for all and is not counted). The priors of the measured stages are not in
the likelihood (they are measurements, not data residuals). Samples are autocorrelated, so the
differences overstate the evidence; they rank the models, they are not probabilities.

Main peak reproduced: the model's opening g on the jump's basis (the raw-IMU basis: the model at
the IMU times averaged over one IMU period; FlySight 1: the model speed differentiated as the GNSS
data) within ±20 % of the measured ``opening_g`` and its time within ±0.3 s, with the parameters
inside the physical ranges: K within the catalog's K for the canopy class x/÷ 10
(:mod:`chute.flysight.plausibility`), Sigma0 5-60 ft^2, n_fill 2-20, j 0.5-6. The winner is the
model of lowest BIC among those with physical parameters (None when none has).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from chute.core.constants import G0
from chute.flysight.fit import SPIKE_WINDOW, FitSamples, fit_samples
from chute.flysight.signals import smoothed_derivative
from chute.flysight.types import HALF_WIDTH, Record

if TYPE_CHECKING:
    from chute.flysight.fit import OpeningFit
    from chute.flysight.types import Opening
    from chute.io.flysight_records import GnssTrack, ImuRecord

#: Physical ranges of the power law's parameters.
N_FILL_RANGE = (2.0, 20.0)
J_RANGE = (0.5, 6.0)
#: Search ranges (wider than the physical ones, so that "outside" can be seen).
T_F_SEARCH = (0.2, 20.0)
J_SEARCH = (0.1, 15.0)
#: Main peak reproduced within these [-], [s].
PEAK_HEIGHT_TOL = 0.20
PEAK_TIME_TOL = 0.3
#: RK4 step of the power-law speed [s].
DT = 0.01
#: Models compared: the default, and ``"all"``.
COMPARE = {"default": ("ipm", "power_law"), "all": ("ipm", "power_law", "sequence")}
COMPARE_CHOICES = ("default", "all", "none")


@njit(cache=True)
def _sig(tr, s0, sf, t_f, j):
    if tr <= 0.0:
        return s0
    if tr >= t_f:
        return sf
    return s0 + (sf - s0) * (tr / t_f) ** j


@njit(cache=True)
def _rk4(v, tr, h, s0, sf, t_f, j, g, c):
    k1 = g - c * _sig(tr, s0, sf, t_f, j) * v * v
    va = v + 0.5 * h * k1
    k2 = g - c * _sig(tr + 0.5 * h, s0, sf, t_f, j) * va * va
    vb = v + 0.5 * h * k2
    k3 = g - c * _sig(tr + 0.5 * h, s0, sf, t_f, j) * vb * vb
    vc = v + h * k3
    k4 = g - c * _sig(tr + h, s0, sf, t_f, j) * vc * vc
    return v + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0


@njit(cache=True)
def _power_law_many(tq, t_s, t_f, j, v_s, s0, sf, g, c, dt, out_v, out_s):
    nq = tq.size
    for m in range(t_s.size):
        v = v_s
        tr = 0.0
        for q in range(nq):
            x = tq[q] - t_s[m]
            if x <= 0.0:
                out_v[m, q] = v_s
                out_s[m, q] = s0
                continue
            # march whole steps up to x, then a partial step to x (from a copy)
            while tr + dt <= x:
                v = _rk4(v, tr, dt, s0, sf, t_f[m], j[m], g, c)
                tr += dt
            h = x - tr
            out_v[m, q] = _rk4(v, tr, h, s0, sf, t_f[m], j[m], g, c) if h > 0.0 else v
            out_s[m, q] = _sig(x, s0, sf, t_f[m], j[m])


def power_law_speed(t_rel, t_f, j, *, v_s, sigma0, sigma_f, weight, density, mass=None, dt=DT):
    """Power-law speed [m/s] and drag area [m^2] at ``t_rel`` (any order) since the start of
    inflation [s]: fixed-step RK4 (``dt`` [s]) of ``m dv/dt = W - 1/2 rho Sigma v^2``.

    ``t_f``, ``j`` may be arrays (one row per parameter set); returns arrays (n_sets, n_t).
    """
    m = weight / G0 if mass is None else mass
    t_rel = np.atleast_1d(np.asarray(t_rel, float))
    order = np.argsort(t_rel, kind="stable")
    tq = np.ascontiguousarray(t_rel[order])
    t_f = np.atleast_1d(np.asarray(t_f, float))
    j = np.broadcast_to(np.asarray(j, float), t_f.shape).copy()
    ov = np.empty((t_f.size, tq.size))
    os_ = np.empty_like(ov)
    _power_law_many(
        tq, np.zeros(t_f.size), t_f, j, float(v_s), float(sigma0), float(sigma_f), weight / m,
        density / (2.0 * m), float(dt), ov, os_,
    )  # fmt: skip
    v, s = np.empty_like(ov), np.empty_like(os_)
    v[:, order], s[:, order] = ov, os_
    return v, s


class PowerLawHistory:
    """A fitted power law seen as a fit model: ``speed(t_rel)`` [m/s] and ``force_g(t_rel,
    f_pre)`` [g] at times since the start of inflation ``t_s`` [s]."""

    name = "power_law"

    def __init__(self, t_f: float, j: float, v_s: float, c) -> None:
        self.t_f, self.j, self.v_s, self.c = t_f, j, v_s, c

    def _run(self, t_rel):
        c = self.c
        v, s = power_law_speed(
            t_rel, self.t_f, self.j, v_s=self.v_s, sigma0=c.sigma0, sigma_f=c.sigma_f,
            weight=c.weight, density=c.density, mass=c.mass,
        )  # fmt: skip
        return v[0], s[0]

    def speed(self, t_rel) -> np.ndarray:
        """Speed at ``t_rel`` [m/s]."""
        return self._run(t_rel)[0]

    def force_g(self, t_rel, f_pre: float) -> np.ndarray:
        """|f| at ``t_rel`` [g], ``f_pre`` before the start of inflation."""
        t_rel = np.atleast_1d(np.asarray(t_rel, float))
        v, s = self._run(t_rel)
        f = 0.5 * self.c.density * s * v**2 / self.c.weight
        return np.where(t_rel < 0, f_pre, f)


@dataclass(frozen=True)
class CommonData(Record):
    """The residuals' data and weights every compared model is scored on (:func:`common_data`).

    Attributes
    ----------
    samples : FitSamples  The GNSS speed and IMU |f| samples, the IPM fit's windows.
    w_f : float  Weight of an IMU |f| residual, 1 / the IPM fit's RMS |f| residual [1/g].
    """

    samples: FitSamples
    w_f: float


@dataclass(frozen=True)
class PowerLawFit(Record):
    """A power law fitted to one opening (:func:`fit_power_law`).

    Attributes
    ----------
    t_s : float  Start of inflation, UTC POSIX [s].
    t_f : float  Inflation time [s].
    j : float  Exponent [-].
    history : PowerLawHistory  The model at the fit.
    """

    t_s: float
    t_f: float
    j: float
    history: PowerLawHistory = field(repr=False)


def fit_power_law(data: CommonData, c, v_s: float, t_ls0: float, t_ls_prior=None) -> PowerLawFit:
    """Fit t_s, t_f, j of the power law to the common residuals ``data`` (:func:`common_data`);
    ``t_ls_prior``: a :class:`~chute.flysight.fit.Measured` line stretch (UTC POSIX [s]), or
    None."""
    from scipy.optimize import least_squares

    d = data.samples
    td, vd, wv = d.td, d.vd, d.w_v
    ti, fi, wf, f_pre = d.ti, d.fi, data.w_f, d.f_pre
    m = c.weight / G0 if c.mass is None else c.mass
    tq_all = np.concatenate([td, ti])
    order = np.argsort(tq_all, kind="stable")
    tq = np.ascontiguousarray(tq_all[order])
    n_v = td.size
    # x[0] = t_s - t_ls0 + 1 (a relative step of order 1e-4 s, not of the UTC clock's)
    lo = np.array([0.4, math.log(T_F_SEARCH[0]), math.log(J_SEARCH[0])])
    hi = np.array([2.5, math.log(T_F_SEARCH[1]), math.log(J_SEARCH[1])])

    def resid(x):
        t_s, t_f, j = x[0] - 1.0 + t_ls0, math.exp(x[1]), math.exp(x[2])
        ov = np.empty((1, tq.size))
        os_ = np.empty_like(ov)
        _power_law_many(
            tq - t_s, np.zeros(1), np.array([t_f]), np.array([j]), v_s, c.sigma0, c.sigma_f,
            c.weight / m, c.density / (2.0 * m), DT, ov, os_,
        )  # fmt: skip
        v = np.empty(tq.size)
        s = np.empty(tq.size)
        v[order], s[order] = ov[0], os_[0]
        f = 0.5 * c.density * s[n_v:] * v[n_v:] ** 2 / c.weight
        f = np.where(ti < t_s, f_pre, f)
        parts = [(v[:n_v] - vd) * wv, (f - fi) * wf]
        if t_ls_prior is not None:
            parts.append(np.array([(t_s - t_ls_prior.value) / t_ls_prior.sd]))
        return np.concatenate(parts)

    best = None
    for tf0 in (1.5, 3.0, 6.0):
        for j0 in (1.0, 3.0):
            x0 = np.clip([1.0, math.log(tf0), math.log(j0)], lo + 1e-9, hi - 1e-9)
            r = least_squares(
                resid, x0, bounds=(lo, hi), diff_step=1e-4, loss="soft_l1", f_scale=2.0,
                x_scale=[0.1, 0.3, 0.3],
            )  # fmt: skip
            if best is None or r.cost < best.cost:
                best = r
    t_s, t_f, j = best.x[0] - 1.0 + t_ls0, math.exp(best.x[1]), math.exp(best.x[2])
    return PowerLawFit(t_s=t_s, t_f=t_f, j=j, history=PowerLawHistory(t_f, j, v_s, c))


@dataclass(frozen=True)
class FitWindows(Record):
    """Where the IPM fit took its data, which every compared model is scored on (UTC POSIX [s]).

    Attributes
    ----------
    imu_exclude : (float, float) or None  IMU samples left out (the line-stretch spike, and
        before a held slider descent the early pressurization).
    speed_end : float or None  End of the fitted GNSS speed.
    imu_end : float or None  End of the fitted IMU |f|.
    """

    imu_exclude: tuple[float, float] | None = None
    speed_end: float | None = None
    imu_end: float | None = None


def common_data(
    good: GnssTrack,
    v: np.ndarray,
    imu: ImuRecord | None,
    op: Opening,
    fit: OpeningFit,
    windows: FitWindows,
) -> CommonData:
    """The residuals' data and weights, the IPM fit's windows (module doc): the GNSS speed up to
    ``windows.speed_end``, the IMU up to ``windows.imu_end`` without ``windows.imu_exclude``
    (UTC POSIX [s]), as the fit takes them (:func:`chute.flysight.fit.fit_samples`; the GNSS
    weights from ``good.s_acc``)."""
    samples = fit_samples(
        good.t, v, op, s_acc=good.s_acc, imu=imu, imu_exclude=windows.imu_exclude,
        speed_end=windows.speed_end, n_par=0, imu_end=windows.imu_end,
    )  # fmt: skip
    rms_f = fit.rms_imu_g if math.isfinite(fit.rms_imu_g) else 0.3
    return CommonData(samples=samples, w_f=1.0 / max(rms_f, 0.05))


@dataclass(frozen=True)
class Criteria(Record):
    """Residual RMS and information criteria of one model on the common residuals.

    Attributes
    ----------
    rms_speed_m_s : float  RMS GNSS speed residual [m/s].
    rms_imu_g : float or None  RMS IMU |f| residual [g] (None without IMU samples).
    n_params : int  Fitted parameters.
    n_residuals : int  Weighted data residuals N.
    aic, bic : float  AIC and BIC (module doc).
    """

    rms_speed_m_s: float
    rms_imu_g: float | None
    n_params: int
    n_residuals: int
    aic: float
    bic: float


def criteria(data: CommonData, history, t_ls: float, n_params: int) -> Criteria:
    """Residual RMS, AIC and BIC of one model (``history`` with speed/force_g since ``t_ls``)."""
    d = data.samples
    rv = history.speed(d.td - t_ls) - d.vd
    rf = history.force_g(d.ti - t_ls, d.f_pre) - d.fi if d.ti.size else np.empty(0)
    r = np.concatenate([rv * d.w_v, rf * data.w_f])
    n = r.size
    rss = float(np.sum(r**2))
    ll = n * math.log(max(rss, 1e-300) / n)
    return Criteria(
        rms_speed_m_s=float(np.sqrt(np.mean(rv**2))),
        rms_imu_g=float(np.sqrt(np.mean(rf**2))) if rf.size else None,
        n_params=n_params,
        n_residuals=n,
        aic=ll + 2.0 * n_params,
        bic=ll + n_params * math.log(n),
    )


def model_peak(
    force_utc, speed_utc, *, good, imu, op, t_ls: float, half_width: float = HALF_WIDTH
) -> tuple[float, float]:
    """(opening g [g], its time UTC [s]) of a model on the jump's opening-g basis."""
    if imu is not None:
        from chute.flysight.opening_g import model_lowpass

        if not np.any((imu.t >= t_ls + SPIKE_WINDOW) & (imu.t <= op.t_end)):
            return math.nan, math.nan
        g, t_c, _, _ = model_lowpass(force_utc, t_ls + SPIKE_WINDOW, op.t_end)
        return g, t_c
    t = good.t
    win = (t >= op.t_deploy - 0.5) & (t <= op.t_end)
    tw = t[win]
    if tw.size < 3:
        return math.nan, math.nan
    f = 1.0 - smoothed_derivative(tw, speed_utc(tw), half_width) / G0
    i = int(np.argmax(f))
    return float(f[i]), float(tw[i])


def physical(name: str, params: dict, sigma0_canopy: float, k_range) -> tuple[bool, list[str]]:
    """Whether a model's parameters are inside the physical ranges; the failing ones."""
    from chute.flysight.plausibility import M2_PER_FT2, SIGMA0_FT2

    bad = []
    s_ft2 = sigma0_canopy / M2_PER_FT2
    if not SIGMA0_FT2[0] <= s_ft2 <= SIGMA0_FT2[1]:
        bad.append("sigma0")
    if name in ("ipm", "sequence") and not k_range[0] <= params["k"] <= k_range[1]:
        bad.append("k")
    if name == "power_law":
        if not N_FILL_RANGE[0] <= params["n_fill"] <= N_FILL_RANGE[1]:
            bad.append("n_fill")
        if not J_RANGE[0] <= params["j"] <= J_RANGE[1]:
            bad.append("j")
    return not bad, bad


@dataclass(frozen=True)
class ModelScore(Record):
    """One model scored on the common residuals of a jump (:func:`compare`).

    Attributes
    ----------
    criteria : Criteria  Residual RMS, AIC, BIC.
    parameters : dict  The model's fitted parameters (``k``, ``t_ep_s``; ``t_f_s``, ``j``,
        ``n_fill``, ``t_s_after_ipm_line_stretch_s``).
    opening_g_model : float  The model's opening g on the jump's basis [g].
    peak_height_error : float  Relative to the measured opening g [-].
    peak_time_error_s : float  Model minus measured peak time [s].
    peak_height_ok, peak_time_ok : bool  Within PEAK_HEIGHT_TOL, PEAK_TIME_TOL.
    physical : bool  All parameters inside the physical ranges.
    outside_physical_ranges : tuple of str  The parameters outside.
    """

    criteria: Criteria
    parameters: dict
    opening_g_model: float
    peak_height_error: float
    peak_time_error_s: float
    peak_height_ok: bool
    peak_time_ok: bool
    physical: bool
    outside_physical_ranges: tuple[str, ...]

    @property
    def reproduces_main_peak(self) -> bool:
        """Height and time of the main peak within tolerance, with physical parameters."""
        return self.peak_height_ok and self.peak_time_ok and self.physical

    @property
    def bic(self) -> float:
        """The model's BIC."""
        return self.criteria.bic

    def to_dict(self) -> dict:
        """The JSON object of one model in ``model_selection.models``."""
        out = super().to_dict()
        criteria = out.pop("criteria")
        return {**criteria, **out, "reproduces_main_peak": self.reproduces_main_peak}


@dataclass(frozen=True)
class ModelFailure(Record):
    """A model that could not be fitted to the jump: the error message."""

    error: str
    physical: bool = False

    def to_dict(self) -> dict:
        """``{"error": message}``."""
        return {"error": self.error}


@dataclass(frozen=True)
class ModelSelection(Record):
    """The ``model_selection`` object of one jump (module doc; :func:`compare`).

    Attributes
    ----------
    models : dict of str to ModelScore or ModelFailure  Each model compared, by name.
    winner : str or None  Lowest BIC among the models with physical parameters.
    delta_bic_power_law_minus_ipm : float or None  Negative: the power law is preferred.
    data_opening_g : float  The measured opening g [g].
    data_opening_g_basis : str  Its basis.
    k_range : (float, float)  The physical range of K for the canopy class [-].
    notes : tuple of str
    """

    models: dict
    winner: str | None
    delta_bic_power_law_minus_ipm: float | None
    data_opening_g: float
    data_opening_g_basis: str
    k_range: tuple[float, float]
    notes: tuple[str, ...] = ()

    def with_model(self, name: str, model: ModelScore | ModelFailure) -> ModelSelection:
        """The same with ``model`` added (or replaced) under ``name``."""
        from dataclasses import replace

        return replace(self, models={**self.models, name: model})

    def to_dict(self) -> dict:
        """The ``model_selection`` JSON object."""
        from chute.flysight.plausibility import SIGMA0_FT2

        return {
            "models": {n: m.to_dict() for n, m in self.models.items()},
            "winner": self.winner,
            "delta_bic_power_law_minus_ipm": self.delta_bic_power_law_minus_ipm,
            "data_opening_g": self.data_opening_g,
            "data_opening_g_basis": self.data_opening_g_basis,
            "residuals": "GNSS 3-D speed / sAcc and IMU |f| / the IPM fit's RMS |f|, the IPM "
            "fit's windows (spike excluded)",
            "criteria": "AIC = N ln(RSS/N) + 2k, BIC = N ln(RSS/N) + k ln N (Gaussian, one "
            "unknown variance, weighted residuals)",
            "physical_ranges": {
                "k": list(self.k_range),
                "sigma0_ft2": list(SIGMA0_FT2),
                "n_fill": list(N_FILL_RANGE),
                "j": list(J_RANGE),
            },
            "notes": list(self.notes),
        }


@dataclass(frozen=True)
class CanopyContext(Record):
    """What the physical ranges of a jump's models are read from.

    Attributes
    ----------
    canopy_label : str  Catalog canopy (the class of K's physical range), or ``"custom"``.
    sigma_f_canopy : float  The canopy's Sigma_f, without the jumper's drag area [m^2].
    payload_drag_area : float  The jumper's own drag area [m^2].
    """

    canopy_label: str
    sigma_f_canopy: float
    payload_drag_area: float


def compare(
    *,
    good: GnssTrack,
    v: np.ndarray,
    imu: ImuRecord | None,
    op: Opening,
    fit: OpeningFit,
    og,
    windows: FitWindows,
    context: CanopyContext,
    t_ls_prior=None,
    half_width: float = HALF_WIDTH,
    sequence_fit: OpeningFit | None = None,
) -> ModelSelection:
    """The ``model_selection`` of one jump (module doc): ``og`` the jump's
    :class:`~chute.flysight.jump.OpeningG`, ``t_ls_prior`` the measured line stretch
    (:class:`~chute.flysight.fit.Measured`, or None)."""
    from chute.catalog import defaults
    from chute.flysight.plausibility import K_FACTOR, catalog_k

    c = fit.canopy
    data = common_data(good, v, imu, op, fit, windows)
    _, kc = catalog_k(context.canopy_label, context.sigma_f_canopy)
    k_range = (kc / K_FACTOR, kc * K_FACTOR)
    s0_canopy = c.sigma0 - context.payload_drag_area
    area = context.sigma_f_canopy / defaults()["cd_final"]
    d0 = math.sqrt(4.0 * area / math.pi)
    models: dict = {}
    fits = {"ipm": (fit.history, fit.t_ls, {"k": float(fit.k), "t_ep_s": float(fit.t_ep)})}
    try:
        pl = fit_power_law(data, c, fit.v_ff, fit.t_ls, t_ls_prior)
        v_s = fit.v_ff
        fits["power_law"] = (
            pl.history, pl.t_s,
            {"t_f_s": float(pl.t_f), "j": float(pl.j),
             "n_fill": float(pl.t_f * v_s / d0),
             "t_s_after_ipm_line_stretch_s": float(pl.t_s - fit.t_ls)},
        )  # fmt: skip
    except (ValueError, FloatingPointError) as exc:
        models["power_law"] = ModelFailure(str(exc))
    if sequence_fit is not None:
        sf = sequence_fit
        fits["sequence"] = (sf.history, sf.t_ls, {"k": float(sf.k), "t_ep_s": float(sf.t_ep)})
    for name, (h, t0, params) in fits.items():
        crit = criteria(data, h, t0, 3)
        g, t_pk = model_peak(
            lambda tt, h=h, t0=t0: h.force_g(np.asarray(tt) - t0, data.samples.f_pre),
            lambda tt, h=h, t0=t0: h.speed(np.asarray(tt) - t0),
            good=good, imu=imu, op=op, t_ls=fit.t_ls, half_width=half_width,
        )  # fmt: skip
        h_err = float((g - og.g) / og.g) if og.g else math.nan
        t_err = float(t_pk - og.utc_s)
        phys, bad = physical(name, params, s0_canopy, k_range)
        models[name] = ModelScore(
            criteria=crit, parameters=params, opening_g_model=g, peak_height_error=h_err,
            peak_time_error_s=t_err, peak_height_ok=bool(abs(h_err) <= PEAK_HEIGHT_TOL),
            peak_time_ok=bool(abs(t_err) <= PEAK_TIME_TOL), physical=phys,
            outside_physical_ranges=tuple(bad),
        )  # fmt: skip
    ranked = [n for n, m in models.items() if m.physical]
    winner = min(ranked, key=lambda n: models[n].bic) if ranked else None
    notes = []
    ipm = models["ipm"]
    if not (ipm.peak_height_ok and ipm.peak_time_ok):
        miss = [
            f"height {100 * ipm.peak_height_error:+.0f} %" if not ipm.peak_height_ok else "",
            f"time {ipm.peak_time_error_s:+.2f} s" if not ipm.peak_time_ok else "",
        ]
        notes.append(
            "the IPM cannot match the main peak's timing and height together on this jump ("
            + ", ".join(x for x in miss if x)
            + f" against the measured {og.g:.2f} g; tolerances ±20 %, ±0.3 s)"
        )
    if winner is None:
        notes.append("no model has all its parameters inside the physical ranges: no winner")
    pl_m = models.get("power_law")
    dbic = pl_m.bic - ipm.bic if isinstance(pl_m, ModelScore) else None
    return ModelSelection(
        models=models, winner=winner, delta_bic_power_law_minus_ipm=dbic, data_opening_g=og.g,
        data_opening_g_basis=og.basis, k_range=k_range, notes=tuple(notes),
    )  # fmt: skip


def summary(per_jump: list[dict]) -> dict:
    """Population summary of the ``model_selection`` objects (None entries skipped): wins per
    model, the median BIC difference (power law minus IPM; negative: the power law is preferred)
    and on how many jumps each model reproduces the main peak."""
    ms = [m for m in per_jump if m]
    names = sorted({n for m in ms for n in m["models"]})
    wins = {n: sum(1 for m in ms if m["winner"] == n) for n in names}
    wins["none"] = sum(1 for m in ms if m["winner"] is None)
    d = [m["delta_bic_power_law_minus_ipm"] for m in ms]
    d = np.asarray([x for x in d if x is not None and math.isfinite(x)], float)
    best = max(names, key=lambda n: wins[n]) if names and max(wins[n] for n in names) else None
    return {
        "n_compared": len(ms),
        "wins": wins,
        "overall_winner": best,
        "median_delta_bic_power_law_minus_ipm": float(np.median(d)) if d.size else None,
        "n_power_law_preferred_by_bic": int(np.sum(d < 0)),
        "reproduces_main_peak": {
            n: sum(1 for m in ms if m["models"].get(n, {}).get("reproduces_main_peak"))
            for n in names
        },
        "peak_height_and_time_ok": {
            n: sum(
                1
                for m in ms
                if m["models"].get(n, {}).get("peak_height_ok")
                and m["models"][n].get("peak_time_ok")
            )
            for n in names
        },
        "physical": {
            n: sum(1 for m in ms if m["models"].get(n, {}).get("physical")) for n in names
        },
    }
