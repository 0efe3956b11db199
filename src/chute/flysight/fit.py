"""FlySight openings: the two-stage IPM fitted to what the sensors measure, and the peaks.

Method (detection, which speed): see :mod:`chute.flysight.detect`.

Model
-----
Time zero is the start of early pressurization ``t_ls`` (line stretch). The model speed is ``v_ff``
before it, Eq. 8's closed form under Sigma0 for ``t_ep``, the IPM slider descent to Sigma_f
(:func:`chute.core.two_stage.opening_history`), then a fall at constant Sigma_f. The model specific
force, what an IMU on the jumper reads, is ``|f| = D/m = (a + g)/g`` in g along the IPM's vertical
path (drag is the only non-gravitational force); before ``t_ls`` it is the measured free-fall level
(median IMU ``|f|`` over the second before deployment).

Fit
---
Parameters ``t_ls``, ``t_ep`` and ``log K`` (K held in predictions). Residuals: the GNSS speed from
1 s before deployment to the end of the opening, each divided by its own ``sAcc`` (floor 0.1 m/s);
with an IMU, also the IMU ``|f|`` over the same window, divided by the IMU channel's own scatter
about the model (estimated from a first pass: the 4-8 Hz line oscillation and the canopy's rocking,
not the sensor's noise, dominate it). scipy ``least_squares``, soft-L1 loss (the line-stretch spike
and the surge to glide are outside the model and must not pull it), 3 starts of t_ep.

Uncertainties: ``cov = s^2 (J^T J)^-1`` with ``s^2`` the weighted residual variance, times the
integrated autocorrelation time of the residuals (samples are not independent). A parameter at a
bound, or an ill-conditioned fit (condition number of ``J^T J`` above 1e10 or a correlation above
0.995), has no uncertainty: it is null, and ``notes`` says why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from chute.core.constants import G0
from chute.core.inputs import v0_from_early_pressurization
from chute.core.records import frozen_record
from chute.core.results import Renamed
from chute.core.two_stage import early_pressurization_speed, opening_history
from chute.errors import ModelError
from chute.flysight.types import Opening, Record
from chute.io.flysight_records import ImuRecord
from chute.signal import integrated_autocorrelation_time

#: Seconds after line stretch that belong to the line-stretch spike (snatch) [s].
SPIKE_WINDOW = 0.35
K_BOUNDS = (1e-4, 10.0)
T_EP_MAX = 5.0
#: The compiled fit finds the model's slider-descent peak on a grid from this long before to
#: this long after the measured main peak [s] (Eq. 12's t_max where the grid has none).
PEAK_GRID = (3.0, 1.5)
#: t_ls is searched within this many seconds of the detected deployment [s].
T_LS_RANGE = (-0.6, 1.5)


@dataclass(frozen=True)
class FixedInputs(Record):
    """The fixed inputs of a fit, in SI.

    Attributes
    ----------
    weight : float  Total weight [N].
    density : float  Air density [kg/m^3].
    sigma0 : float  Drag area during early pressurization [m^2].
    sigma_f : float  Drag area at the end of slider descent [m^2].
    mass : float or None  Total mass [kg]; None means weight / G0.
    sigma_sd : float or None  Drag area at the start of slider descent [m^2]; None means
        Sigma0 (the paper's IPM). A measured plateau whose drag area grows gives its end value
        (:attr:`chute.flysight.stages.OpeningStages.sigma_sd_total`).
    sigma_ls : float or None  Drag area at line stretch [m^2]: early pressurization's then grows
        linearly to ``sigma_sd`` (a measured plateau: |f| held while the speed falls); None
        means the constant Sigma0 of Eq. 8.
    """

    weight: float
    density: float
    sigma0: float
    sigma_f: float
    mass: float | None = None
    sigma_sd: float | None = None
    sigma_ls: float | None = None


@dataclass(frozen=True)
class Measured(Record):
    """A measured value and its 1-standard-deviation uncertainty (same unit)."""

    value: float
    sd: float


@dataclass(frozen=True)
class StagePriors(Record):
    """Measured stages a fit is held to within their uncertainties (None: not measured).

    Attributes
    ----------
    t_peak : Measured or None  The data's main peak, as the model's slider-descent peak time
        (UTC POSIX [s]).
    t_ls : Measured or None  Line stretch (UTC POSIX [s]).
    t_ep : Measured or None  Early-pressurization time [s].
    v0 : Measured or None  Speed at the start of slider descent [m/s].
    """

    t_peak: Measured | None = None
    t_ls: Measured | None = None
    t_ep: Measured | None = None
    v0: Measured | None = None

    #: The prior names, in the order of the fit's residuals.
    NAMES = ("t_peak", "t_ls", "t_ep", "v0")

    @classmethod
    def from_dict(cls, priors: dict | None) -> StagePriors:
        """From the legacy ``{name: (value, sd)}`` form (unknown names refused)."""
        priors = priors or {}
        bad = sorted(set(priors) - set(cls.NAMES))
        if bad:
            raise ValueError(f"unknown prior {bad[0]!r}; known: {', '.join(cls.NAMES)}")
        return cls(**{n: None if p is None else Measured(*p) for n, p in priors.items()})

    def items(self) -> list[tuple[str, Measured]]:
        """(name, Measured) of the measured stages, in :attr:`NAMES` order."""
        return [(n, getattr(self, n)) for n in self.NAMES if getattr(self, n) is not None]

    def names(self) -> tuple[str, ...]:
        """The names of the measured stages, in :attr:`NAMES` order."""
        return tuple(n for n, _ in self.items())

    def usable(self) -> StagePriors:
        """These priors without those of no (or a non-positive) uncertainty."""
        return StagePriors(
            **{n: p for n, p in self.items() if p.sd and p.sd > 0}  # type: ignore[arg-type]
        )

    def __contains__(self, name: str) -> bool:
        return getattr(self, name, None) is not None

    def __bool__(self) -> bool:
        return bool(self.items())

    def to_dict(self) -> dict:
        """``{name: {"value", "sd"}}`` of the measured stages."""
        return {n: p.to_dict() for n, p in self.items()}


@dataclass(frozen=True, repr=False, eq=False)
class FitSamples(Record):
    """The samples a fit uses (:func:`fit_samples`).

    Attributes
    ----------
    td, vd, w_v : ndarray  GNSS times (UTC POSIX) [s], speeds [m/s] and weights 1 / sAcc [s/m].
    ti, fi : ndarray  IMU times [s] and |f| [g].
    f_pre : float  Specific force before line stretch [g].
    """

    td: np.ndarray
    vd: np.ndarray
    w_v: np.ndarray
    ti: np.ndarray
    fi: np.ndarray
    f_pre: float

    def to_dict(self) -> dict:
        """JSON object by attribute name (the arrays as lists)."""
        return {k: v.tolist() if isinstance(v, np.ndarray) else v for k, v in vars(self).items()}


def model_speed(t_rel, v_ff: float, t_ep: float, k: float, c: FixedInputs, *, rtol: float = 1e-9):
    """Model speed at times ``t_rel`` since the start of early pressurization [m/s].

    Returns ``(v, history)`` with the :class:`~chute.core.two_stage.OpeningHistory`.
    """
    hist = opening_history(
        v_ff, t_ep, c.weight, c.density, k, c.sigma0, sigma_f=c.sigma_f, mass=c.mass, n_ep=60,
        rtol=rtol, n_samples=241, sigma_sd=c.sigma_sd, sigma_ls=c.sigma_ls,
    )  # fmt: skip
    return model_speed_at(np.asarray(t_rel, float), hist, c), hist


def model_speed_at(t_rel: np.ndarray, hist, c: FixedInputs) -> np.ndarray:
    v = np.interp(t_rel, hist.t, hist.v)
    v[t_rel < 0] = hist.v_ff
    after = t_rel > hist.t_end
    if np.any(after):
        v[after] = early_pressurization_speed(
            t_rel[after] - hist.t_end, hist.slider_descent.v_f, c.sigma_f, c.weight, c.density,
            c.mass,
        )  # fmt: skip
    return v


def model_specific_force_g(t_rel: np.ndarray, hist, c: FixedInputs, f_pre: float) -> np.ndarray:
    """Model ``|f|`` [g] at ``t_rel`` [s]: ``f_pre`` before 0, drag / weight after (Eq. 1)."""
    t_rel = np.asarray(t_rel, float)
    v = model_speed_at(t_rel, hist, c)
    sigma = np.where(t_rel < hist.t_end, np.interp(t_rel, hist.t, hist.sigma), c.sigma_f)
    f = 0.5 * c.density * sigma * v**2 / c.weight
    return np.where(t_rel < 0, f_pre, f)


class IPMHistory:
    """The two-stage model's :class:`~chute.core.two_stage.OpeningHistory` with the speed and the
    specific force at any time since line stretch (the interface the fit uses for any model:
    ``speed(t_rel)`` [m/s], ``force_g(t_rel, f_pre)`` [g]; the history's attributes pass through).
    """

    def __init__(self, hist, c: FixedInputs) -> None:
        self.hist, self.c = hist, c

    def __getattr__(self, name: str):
        if name in ("hist", "c"):  # not set yet (unpickling)
            raise AttributeError(name)
        return getattr(self.hist, name)

    @property
    def v0(self) -> float:
        """Speed at the start of slider descent [m/s] (Eq. 8)."""
        return self.hist.v0

    def speed(self, t_rel) -> np.ndarray:
        """Model speed at ``t_rel`` since line stretch [m/s]."""
        return model_speed_at(np.atleast_1d(np.asarray(t_rel, float)), self.hist, self.c)

    def force_g(self, t_rel, f_pre: float) -> np.ndarray:
        """Model |f| at ``t_rel`` [g], ``f_pre`` before line stretch."""
        return model_specific_force_g(np.atleast_1d(t_rel), self.hist, self.c, f_pre)


def ipm_model(c: FixedInputs):
    """The two-stage IPM as a fit model: ``run(v_ff, t_ep, k) -> IPMHistory``."""

    def run(v_ff: float, t_ep: float, k: float) -> IPMHistory:
        hist = opening_history(
            v_ff, t_ep, c.weight, c.density, k, c.sigma0, sigma_f=c.sigma_f, mass=c.mass,
            n_ep=60, rtol=1e-9, n_samples=241, sigma_sd=c.sigma_sd, sigma_ls=c.sigma_ls,
        )  # fmt: skip
        return IPMHistory(hist, c)

    return run


class _CompiledIPM:
    """The two-stage model's GNSS speed and IMU |f| at the fitted samples, for many parameter
    sets in one call of the compiled kernel (:func:`chute.flysight.kernels.two_stage_many`):
    the residual function and the finite-difference Jacobian of the default (IPM) fit.

    The values are those of :func:`ipm_model` (the same equations) evaluated exactly at the sample
    times instead of interpolated in a 241-sample history: they differ from it by that
    interpolation's error (~1e-3 m/s), far below the data's noise.
    """

    def __init__(
        self, c: FixedInputs, v_ff: float, td: np.ndarray, ti: np.ndarray, tg: np.ndarray
    ) -> None:
        from chute.flysight.signals import kernels

        self.kernels = kernels()
        self.c, self.v_ff = c, float(v_ff)
        self.mass = c.weight / G0 if c.mass is None else c.mass
        tq = np.concatenate([td, ti, tg])
        self.order = np.argsort(tq, kind="stable")
        self.tq = np.ascontiguousarray(tq[self.order])
        self.n_v, self.n_i = td.size, ti.size
        self.tg = tg

    def peak_times(self, f_grid: np.ndarray, t_sd: np.ndarray) -> np.ndarray:
        """The model's slider-descent |f| peak time [s] per row, from its values ``f_grid`` on
        the grid ``tg`` (parabola through the largest sample and its neighbours, so that it
        moves continuously with the parameters); nan without grid points in slider descent."""
        tg = self.tg
        out = np.full(f_grid.shape[0], np.nan)
        if tg.size < 3:
            return out
        h = tg[1] - tg[0]
        for r in range(f_grid.shape[0]):
            fr = np.where(tg >= t_sd[r], f_grid[r], -np.inf)
            i = int(np.argmax(fr))
            if not np.isfinite(fr[i]):
                continue
            if 0 < i < tg.size - 1 and np.isfinite(fr[i - 1]):
                a, b, c3 = fr[i - 1], fr[i], fr[i + 1]
                den = a - 2.0 * b + c3
                out[r] = tg[i] + (0.5 * h * (a - c3) / den if den < 0 else 0.0)
            else:
                out[r] = tg[i]
        return out

    def evaluate(self, t_ls, t_ep, k, f_pre: float, with_peak: bool = False):
        """Speed [m/s] and |f| [g] at the GNSS and IMU samples, one row per parameter set (and
        with ``with_peak`` the model's slider-descent peak time on the grid [s] and its v0, the
        speed at the end of early pressurization [m/s])."""
        c = self.c
        v, sg, info, status = self.kernels.two_stage_many(
            self.tq, t_ls, t_ep, k, v_ff=self.v_ff, weight=c.weight, mass=self.mass,
            rho=c.density, sigma0=c.sigma0, sigma_f=c.sigma_f, sigma_sd=c.sigma_sd,
            sigma_ls=c.sigma_ls,
        )  # fmt: skip
        if np.any(status != 0):
            raise ModelError("the model did not reach Sigma_f (two-stage kernel)")
        f = 0.5 * c.density * sg * v**2 / c.weight
        before = self.tq[None, :] < np.asarray(t_ls, float)[:, None]
        f = np.where(before, f_pre, f)
        out_v = np.empty_like(v)
        out_f = np.empty_like(f)
        out_v[:, self.order] = v
        out_f[:, self.order] = f
        n_vi = self.n_v + self.n_i
        if with_peak:
            t_sd = np.asarray(t_ls, float) + np.asarray(t_ep, float)
            return (
                out_v[:, : self.n_v],
                out_f[:, self.n_v : n_vi],
                self.peak_times(out_f[:, n_vi:], t_sd),
                info[:, 0],
            )
        return out_v[:, : self.n_v], out_f[:, self.n_v : n_vi]


#: Scale of the fit's soft-L1 loss (in units of the weighted residuals).
F_SCALE = 2.0


def _gaussian_under_soft_l1(r: np.ndarray) -> np.ndarray:
    """The residuals ``r'`` whose soft-L1 cost is ``r^2``: the priors of the measured stages stay
    Gaussian constraints (a measurement held to its uncertainty), while the robust loss lets the
    data's outliers (spike, surge) go. ``rho(z) = 2 (sqrt(1 + z) - 1)`` with ``z = (r'/f)^2`` and
    a cost ``f^2 rho``, so ``r' = sign(r) f sqrt((1 + r^2 / (2 f^2))^2 - 1)``."""
    f = F_SCALE
    u = 1.0 + r * r / (2.0 * f * f)
    return np.sign(r) * f * np.sqrt(u * u - 1.0)


def _fd_steps(x: np.ndarray, lo: np.ndarray, hi: np.ndarray, rel_step: float) -> np.ndarray:
    """Forward-difference steps as ``scipy.optimize.least_squares(diff_step=rel_step)`` takes
    them (scipy's 2-point rule: ``rel_step sign(x) |x|``, reversed or shortened at a bound)."""
    sign = np.where(x >= 0, 1.0, -1.0)
    h = rel_step * sign * np.abs(x)
    dx = (x + h) - x
    h = np.where(dx == 0, np.finfo(float).eps ** 0.5 * sign * np.maximum(1.0, np.abs(x)), h)
    lower, upper = x - lo, hi - x
    xh = x + h
    violated = (xh < lo) | (xh > hi)
    fitting = np.abs(h) <= np.maximum(lower, upper)
    h = np.where(violated & fitting, -h, h)
    h = np.where(~fitting & (upper >= lower), upper, h)
    h = np.where(~fitting & (upper < lower), -lower, h)
    return h


@frozen_record
class OpeningFit(Record):
    """IPM fitted to one measured opening.

    Attributes
    ----------
    t_ls : float  Start of early pressurization (~line stretch), UTC POSIX [s].
    t_ep : float  Early-pressurization time [s].
    k : float  Spreading-rate constant K [-].
    v0 : float  Speed at the start of slider descent, Eq. 8 [m/s].
    v_ff : float  Speed at deployment [m/s].
    t_ls_sd, t_ep_sd, k_sd, v0_sd : float  1-standard-deviation uncertainties [s, s, -, m/s];
        nan when held fixed, at a bound or not identifiable (see ``notes``). (The old names
        ``sigma_t_ls``, ``sigma_t_ep``, ``sigma_k``, ``sigma_v0`` are deprecated aliases.)
    corr_t_ep_k : float  Correlation of t_ep and K (nan when K is fixed).
    k_fixed : bool  Whether K was held (prediction from a reference).
    uses_imu : bool  Whether the IMU |f| was fitted with the GNSS speed.
    rms : float  RMS GNSS speed residual [m/s].
    rms_imu_g : float  RMS IMU residual [g] (nan without IMU).
    n_points : int  GNSS samples fitted.
    n_imu_points : int  IMU samples fitted.
    at_bound : tuple of str  Parameters that ended at a bound.
    notes : tuple of str  Identifiability warnings.
    f_pre : float  Specific force before line stretch used by the model [g].
    t_data, v_data, v_model : ndarray  Fitted GNSS samples [s, m/s, m/s].
    history : IPMHistory or SequenceHistory  The model at the best fit (time since t_ls).
    canopy : FixedInputs  The fixed inputs.
    model : str  ``"ipm"`` (two-stage) or ``"sequence"`` (whole-opening model).
    """

    t_ls: float
    t_ep: float
    k: float
    v0: float
    v_ff: float
    t_ls_sd: float
    t_ep_sd: float
    k_sd: float
    v0_sd: float
    corr_t_ep_k: float
    k_fixed: bool
    uses_imu: bool
    rms: float
    rms_imu_g: float
    n_points: int
    n_imu_points: int
    at_bound: tuple[str, ...]
    notes: tuple[str, ...]
    f_pre: float
    t_data: np.ndarray
    v_data: np.ndarray
    v_model: np.ndarray
    history: object = field(repr=False)
    canopy: FixedInputs = field(repr=False)
    model: str = "ipm"
    #: The measured stages the fit was held to (the names of ``priors``: t_ls, t_ep, v0).
    held_to: tuple[str, ...] = ()

    sigma_t_ls = Renamed("t_ls_sd")  # the deprecated name, one release
    sigma_t_ep = Renamed("t_ep_sd")  # the deprecated name, one release
    sigma_k = Renamed("k_sd")  # the deprecated name, one release
    sigma_v0 = Renamed("v0_sd")  # the deprecated name, one release

    def specific_force_g(self, t: np.ndarray) -> np.ndarray:
        """Model |f| at UTC times ``t`` [g]."""
        return self.history.force_g(np.asarray(t) - self.t_ls, self.f_pre)


def fit_opening(
    t: np.ndarray,
    v: np.ndarray,
    opening: Opening,
    canopy: FixedInputs,
    *,
    s_acc: np.ndarray | None = None,
    imu: ImuRecord | None = None,
    k: float | None = None,
    k_start: float = 0.03,
    t_ep_max: float = T_EP_MAX,
    model=None,
    priors: StagePriors | dict | None = None,
    imu_exclude: tuple[float, float] | None = None,
    speed_end: float | None = None,
    imu_end: float | None = None,
    k_bounds: tuple[float, float] | None = None,
) -> OpeningFit:
    """Fit t_ls, t_ep and K (t_ls and t_ep with ``k`` given) to the GNSS speed and the IMU |f|.

    Parameters
    ----------
    t, v : ndarray  GNSS sample times (UTC POSIX) [s] and the speed to fit [m/s].
    opening : Opening  The detection (window, v_ff).
    canopy : FixedInputs  Weight, density, Sigma0, Sigma_f [SI].
    s_acc : ndarray, optional  GNSS speed accuracy of each sample [m/s] (weights; default 0.3).
    imu : ImuRecord, optional  Fit the IMU specific force too (on the GNSS clock).
    k : float, optional  Hold K at this value [-].
    k_start : float  Initial K [-].
    t_ep_max : float  Upper bound of t_ep [s].
    model : callable, optional  ``model(v_ff, t_ep, k)`` returning a history with ``speed`` and
        ``force_g`` (default :func:`ipm_model` of ``canopy``; see also
        :func:`chute.flysight.sequence.sequence_model`).
    priors : StagePriors, optional  Measured stages the fit is held to within their
        uncertainties (t_ls, t_peak UTC POSIX [s]; t_ep [s]; v0 [m/s]; any subset;
        :func:`chute.flysight.stages.measure_stages`; the legacy ``{name: (value, sd)}`` dict is
        read too). Each adds the residual
        ``(value - measured) / sd`` (v0: Eq. 8's under ``canopy.sigma0``; t_peak: the model's
        slider-descent peak, t_ls + t_ep + Eq. 12's t_max), and t_ls, t_ep start the search
        there.
    imu_exclude : (t0, t1), optional  IMU samples within [t0, t1] (UTC POSIX [s]) are not
        fitted: the measured line-stretch spike (the snatch), which the two-stage model lacks.
    speed_end : float, optional  Fit the GNSS speed only up to this time (UTC POSIX [s]): the
        IPM ends where the canopy begins to glide; the glide's speed is not the model's.
    imu_end : float, optional  Fit the IMU |f| only up to this time (UTC POSIX [s]): the
        canopy's drag falls as it begins to fly, right after the main peak, while the model's
        holds Sigma_f.
    k_bounds : (float, float), optional  K's search range [-] (default :data:`K_BOUNDS`; the
        physical range of the canopy class, :func:`chute.flysight.plausibility.k_range`).
    """
    run_model = model or ipm_model(canopy)
    n_par = 2 if k is not None else 3
    samples = fit_samples(
        t, v, opening, s_acc=s_acc, imu=imu, imu_exclude=imu_exclude, speed_end=speed_end,
        n_par=n_par, imu_end=imu_end,
    )  # fmt: skip
    if not isinstance(priors, StagePriors):
        priors = StagePriors.from_dict(priors)
    priors = priors.usable()
    lo, hi = _search_bounds(k, t_ep_max, k_bounds)
    tg = np.empty(0)
    if priors.t_peak is not None:
        # the model's own peak, on a 5 ms grid about the measured one (the t_peak prior)
        tg = priors.t_peak.value + np.arange(-PEAK_GRID[0], PEAK_GRID[1], 0.005)
    compiled = (
        _CompiledIPM(canopy, opening.v_ff, samples.td, samples.ti, tg) if model is None else None
    )
    prob = _FitProblem(
        samples, opening=opening, canopy=canopy, k=k, run_model=run_model, compiled=compiled,
        priors=priors, bounds=(lo, hi),
    )  # fmt: skip
    best = _fit_passes(prob, opening, imu is not None, k_start, t_ep_max, n_par)
    return _opening_fit(prob, best, n_par, imu is not None)


def fit_samples(
    t: np.ndarray,
    v: np.ndarray,
    opening: Opening,
    *,
    s_acc: np.ndarray | None,
    imu: ImuRecord | None,
    imu_exclude: tuple[float, float] | None,
    speed_end: float | None,
    n_par: int,
    imu_end: float | None = None,
) -> FitSamples:
    """The GNSS and IMU samples a fit uses (:func:`_speed_window`, :func:`_imu_window`), the
    speed cut at ``speed_end`` [s] and the IMU without ``imu_exclude`` [s].

    Returns the :class:`FitSamples`.

    Raises
    ------
    ModelError  Too few GNSS samples for ``n_par`` parameters.
    """
    td, vd, w_v = _speed_window(t, v, opening, s_acc)
    if speed_end is not None:
        keep = td <= speed_end
        td, vd, w_v = td[keep], vd[keep], w_v[keep]
    if td.size <= n_par + 1:
        raise ModelError(f"only {td.size} samples in the opening window: too few to fit")
    ti, fi, f_pre = _imu_window(imu, opening)
    if imu_end is not None and ti.size:
        keep = ti <= imu_end
        ti, fi = ti[keep], fi[keep]
    if imu_exclude is not None and ti.size:
        keep = (ti < imu_exclude[0]) | (ti > imu_exclude[1])
        ti, fi = ti[keep], fi[keep]
    return FitSamples(td=td, vd=vd, w_v=w_v, ti=ti, fi=fi, f_pre=f_pre)


def _search_bounds(
    k: float | None, t_ep_max: float, k_bounds: tuple[float, float] | None = None
) -> tuple[list[float], list[float]]:
    """Bounds of the fit's variables ``(1 + t_ls - t_deploy [s], 1 + t_ep [s], log K)`` (no log K
    with ``k`` held; K within ``k_bounds``, default :data:`K_BOUNDS`): ``(lo, hi)``."""
    kb = K_BOUNDS if k_bounds is None else k_bounds
    lo = [1.0 + T_LS_RANGE[0], 1.0] + ([] if k is not None else [math.log(kb[0])])
    hi = [1.0 + T_LS_RANGE[1], 1.0 + t_ep_max] + ([] if k is not None else [math.log(kb[1])])
    return lo, hi


class _FitProblem:
    """The weighted residuals of one opening fit and their Jacobian.

    The fit's variables are ``x = (1 + t_ls - t_deploy [s], 1 + t_ep [s], log K)`` (without log K
    when ``k`` is held). The residuals are the GNSS speed's over its ``sAcc`` [-], the IMU |f|'s
    times ``w_f`` [1/g] (the IMU channel's scatter, set after a first pass), then one per measured
    stage in ``priors``.
    """

    def __init__(
        self,
        samples: FitSamples,
        *,
        opening: Opening,
        canopy: FixedInputs,
        k: float | None,
        run_model,
        compiled: _CompiledIPM | None,
        priors: StagePriors,
        bounds: tuple[list[float], list[float]],
    ) -> None:
        self.td, self.vd, self.w_v = samples.td, samples.vd, samples.w_v
        self.ti, self.fi, self.f_pre = samples.ti, samples.fi, samples.f_pre
        lo, hi = bounds
        self.t_ref, self.v_ff = opening.t_deploy, opening.v_ff
        self.canopy, self.k = canopy, k
        self.run_model, self.compiled = run_model, compiled
        self.priors, self.lo, self.hi = priors, lo, hi
        self.w_f = 1.0 / 0.3  # first pass; then the IMU channel's own scatter

    def prior_resid(
        self,
        xs: np.ndarray,
        t_model_peak: np.ndarray | None = None,
        v0s: np.ndarray | None = None,
    ) -> np.ndarray:
        """Residuals of the measured stages, one row per parameter vector (``t_model_peak``: the
        model's own slider-descent peak times [s], else t_ls + t_ep + Eq. 12's t_max; ``v0s``:
        the model's speeds at the end of early pressurization [m/s], else :func:`ep_v0`)."""
        k, canopy, t_ref, v_ff = self.k, self.canopy, self.t_ref, self.v_ff
        teps = np.maximum(xs[:, 1] - 1.0, 0.0)
        if v0s is None and ("v0" in self.priors or "t_peak" in self.priors):
            v0s = ep_v0(v_ff, teps, canopy)
        cols = []
        for n, p in self.priors.items():
            mu, sg = p.value, p.sd
            if n == "t_ls":
                cols.append((xs[:, 0] - 1.0 + t_ref - mu) / sg)
            elif n == "t_ep":
                cols.append((xs[:, 1] - 1.0 - mu) / sg)
            elif n == "v0":
                cols.append((v0s - mu) / sg)
            elif n == "t_peak":
                # the model's slider-descent peak: t_ls + t_ep + t_max, t_max from Eq. 12
                kk = np.full(xs.shape[0], k) if k is not None else np.exp(xs[:, 2])
                t_pk = np.array(
                    [
                        x0 - 1.0 + t_ref + tep + t_max_eq12(v0, k1, canopy)
                        for x0, tep, v0, k1 in zip(xs[:, 0], teps, v0s, kk, strict=True)
                    ]
                )
                if t_model_peak is not None:
                    t_pk = np.where(np.isfinite(t_model_peak), t_model_peak, t_pk)
                cols.append((t_pk - mu) / sg)
        return np.stack(cols, axis=1) if cols else np.empty((xs.shape[0], 0))

    def unpack(self, x) -> tuple[float, float, float]:
        """``(t_ls [s, UTC POSIX], t_ep [s], K [-])`` of the variables ``x``."""
        return (
            x[0] - 1.0 + self.t_ref,
            x[1] - 1.0,
            (self.k if self.k is not None else math.exp(x[2])),
        )

    def parts(self, x, with_history: bool = True):
        """Unweighted residuals ``(speed [m/s], |f| [g], history)`` at ``x``; the history is None
        when not asked for and the compiled model gives the residuals."""
        compiled = self.compiled
        t_ls, t_ep, kk = self.unpack(x)
        hist = self.run_model(self.v_ff, t_ep, kk) if with_history or compiled is None else None
        if compiled is not None:
            vm, fm = compiled.evaluate([t_ls], [t_ep], [kk], self.f_pre)
            return vm[0] - self.vd, fm[0] - self.fi, hist
        rv = hist.speed(self.td - t_ls) - self.vd
        rf = hist.force_g(self.ti - t_ls, self.f_pre) - self.fi if self.ti.size else np.empty(0)
        return rv, rf, hist

    def resid_many(self, xs) -> np.ndarray:
        """Weighted residuals of several parameter vectors (rows), compiled model only."""
        xs = np.atleast_2d(xs)
        k = self.k
        kk = np.full(xs.shape[0], k) if k is not None else np.exp(xs[:, 2])
        vm, fm, t_pk, v0s = self.compiled.evaluate(
            xs[:, 0] - 1.0 + self.t_ref, xs[:, 1] - 1.0, kk, self.f_pre, with_peak=True
        )
        pr = _gaussian_under_soft_l1(self.prior_resid(xs, t_pk, v0s))
        return np.concatenate([(vm - self.vd) * self.w_v, (fm - self.fi) * self.w_f, pr], axis=1)

    def resid(self, x) -> np.ndarray:
        """Weighted residuals at ``x``."""
        if self.compiled is not None:
            return self.resid_many(np.asarray(x, float))[0]
        rv, rf, _ = self.parts(x)
        pr = _gaussian_under_soft_l1(self.prior_resid(np.atleast_2d(np.asarray(x, float)))[0])
        return np.concatenate([rv * self.w_v, rf * self.w_f, pr])

    def jac(self, x) -> np.ndarray:
        """Jacobian of :meth:`resid_many` at ``x`` (compiled model only)."""
        # scipy's own 2-point finite differences (diff_step=1e-4), the columns in one call
        x = np.asarray(x, float)
        h = _fd_steps(x, np.asarray(self.lo), np.asarray(self.hi), 1e-4)
        xs = np.vstack([x, x + np.diag(h)])
        r = self.resid_many(xs)
        dx = xs[1:].diagonal() - x
        return ((r[1:] - r[0]) / dx[:, None]).T


def _start_vectors(
    prob: _FitProblem, opening: Opening, k_start: float, t_ep_max: float
) -> list[list[float]]:
    """The fit's start vectors: t_ls at the deployment and three t_ep (0.4, 0.1 and 0.72 of the
    opening's duration, at most ``t_ep_max`` [s]), or the measured t_ls and t_ep (with three K
    when K is free) when ``priors`` has them."""
    k, priors, t_ref = prob.k, prob.priors, prob.t_ref
    t_ep0 = 0.4 * min(opening.duration, t_ep_max)
    kx = [] if k is not None else [math.log(k_start)]
    starts = [[1.0, 1.0 + f * t_ep0, *kx] for f in (1.0, 0.25, 1.8)]
    if priors.t_ep is not None or priors.t_ls is not None:
        x_ls = priors.t_ls.value - t_ref + 1.0 if priors.t_ls is not None else 1.0
        x_ep = priors.t_ep.value + 1.0 if priors.t_ep is not None else 1.0 + t_ep0
        starts = (
            [
                [x_ls, x_ep, *([] if k is not None else [math.log(q)])]
                for q in (k_start, 10 * k_start, 0.1 * k_start)
            ]
            if k is None
            else [[x_ls, x_ep]]
        )
    return starts


def _fit_passes(
    prob: _FitProblem, opening: Opening, with_imu: bool, k_start: float, t_ep_max: float, n_par: int
):
    """The least-squares fit: one pass, or with an IMU two (the second weighting the IMU |f| by
    its scatter about the first's model, from the first's result). Returns SciPy's result."""
    best = None
    for n_pass in range(2 if with_imu else 1):
        starts = _start_vectors(prob, opening, k_start, t_ep_max)
        if best is not None:
            starts = [list(best.x)]
        best = _best_of_starts(
            prob.resid,
            starts,
            prob.lo,
            prob.hi,
            n_par,
            jac=prob.jac if prob.compiled is not None else "2-point",
        )
        if with_imu and n_pass == 0 and prob.ti.size:
            rf = prob.parts(best.x, with_history=False)[1]
            prob.w_f = 1.0 / max(float(np.sqrt(np.mean(rf**2))), 0.05)
    return best


def _opening_fit(prob: _FitProblem, best, n_par: int, with_imu: bool) -> OpeningFit:
    """The :class:`OpeningFit` of the best fit: the model, residuals, bounds and uncertainties."""
    k, canopy, v_ff = prob.k, prob.canopy, prob.v_ff
    t_ls, t_ep, kk = prob.unpack(best.x)
    rv, rf, hist = prob.parts(best.x)
    notes: list[str] = []
    names = ["t_ls", "t_ep", "k"][:n_par]
    at_bound = _at_bound(names, best.x, prob.lo, prob.hi)
    for n in at_bound:
        notes.append(f"{n} ended at a bound of its search range: its value is not determined")
    r_pr = prob.prior_resid(np.atleast_2d(best.x))[0]
    r_all = np.concatenate([rv * prob.w_v, rf * prob.w_f, r_pr])
    sig, corr = _uncertainties(best, r_all, rv * prob.w_v, notes)
    for i, n in enumerate(names):
        if n in at_bound:
            sig[i] = np.nan
    v0 = hist.v0
    dv0 = _dv0_dt_ep(v_ff, t_ep, canopy)
    return OpeningFit(
        t_ls=t_ls,
        t_ep=t_ep,
        k=kk,
        v0=v0,
        v_ff=v_ff,
        t_ls_sd=float(sig[0]),
        t_ep_sd=float(sig[1]),
        k_sd=float(kk * sig[2]) if k is None else math.nan,
        v0_sd=float(abs(dv0) * sig[1]),
        corr_t_ep_k=float(corr[1, 2]) if k is None and np.isfinite(sig[1] * sig[2]) else math.nan,
        k_fixed=k is not None,
        uses_imu=with_imu and prob.ti.size > 0,
        rms=float(np.sqrt(np.mean(rv**2))),
        rms_imu_g=float(np.sqrt(np.mean(rf**2))) if rf.size else math.nan,
        n_points=int(prob.td.size),
        n_imu_points=int(prob.ti.size),
        at_bound=at_bound,
        notes=tuple(notes),
        f_pre=prob.f_pre,
        t_data=prob.td,
        v_data=prob.vd,
        v_model=rv + prob.vd,
        history=hist,
        model=getattr(hist, "name", "ipm"),
        canopy=canopy,
        held_to=prob.priors.names(),
    )


def t_max_eq12(v0: float, k: float, c: FixedInputs) -> float:
    """Time of the slider-descent peak after its start, Eq. 12: ``t_max g / v0 = 1.532
    R_p^-0.354`` with Eq. 10's ``R_p`` [s]."""
    from chute.core.ipm import r_p

    mass = c.weight / G0 if c.mass is None else c.mass
    rp = r_p(c.density, k, v0, c.weight, c.weight / mass)
    return 1.532 * rp**-0.354 * v0 / (c.weight / mass)


def _speed_window(
    t: np.ndarray, v: np.ndarray, opening: Opening, s_acc: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The GNSS samples fitted: from 1 s before deployment to the end of the opening.

    Returns ``(td [s], vd [m/s], w_v [s/m])``: times, speeds and weights 1 / sAcc (sAcc at
    least 0.1 m/s; 0.3 m/s where unknown).
    """
    sel = (t >= opening.t_deploy - 1.0) & (t <= opening.t_end)
    td, vd = np.asarray(t[sel], float), np.asarray(v[sel], float)
    sa = np.full(td.size, 0.3) if s_acc is None else np.asarray(s_acc, float)[sel]
    w_v = 1.0 / np.maximum(np.where(np.isfinite(sa), sa, 0.3), 0.1)
    return td, vd, w_v


def _imu_window(imu: ImuRecord | None, opening: Opening) -> tuple[np.ndarray, np.ndarray, float]:
    """The IMU samples fitted: from 0.5 s before deployment to the end of the opening.

    Returns ``(ti [s], fi [g], f_pre [g])``: times, specific force, and the median specific force
    1.5-0.3 s before deployment (1 g without it, or without an IMU; then ti, fi are empty).
    """
    ti = fi = np.empty(0)
    f_pre = 1.0
    if imu is not None:
        isel = (imu.t >= opening.t_deploy - 0.5) & (imu.t <= opening.t_end)
        ti, fi = imu.t[isel], imu.specific_force_g[isel]
        pre = (imu.t >= opening.t_deploy - 1.5) & (imu.t <= opening.t_deploy - 0.3)
        if np.count_nonzero(pre):
            f_pre = float(np.median(imu.specific_force_g[pre]))
    return ti, fi, f_pre


def _best_of_starts(
    resid, starts: list, lo: list[float], hi: list[float], n_par: int, jac="2-point"
):
    """The least-squares fit (soft L1 loss) of lowest cost over the start vectors.

    Starts whose model fails (ModelError) are skipped; ``jac`` is the Jacobian (a callable of
    the compiled model, or SciPy's finite differences).

    Raises
    ------
    ModelError  The model failed from every start.
    """
    from scipy.optimize import least_squares

    found = None
    for start in starts:
        start = np.clip(start, np.array(lo) + 1e-9, np.array(hi) - 1e-9)
        try:
            r = least_squares(
                resid, start, jac=jac, bounds=(lo, hi), diff_step=1e-4, loss="soft_l1",
                f_scale=F_SCALE, x_scale=[0.1, 0.1, 0.5][:n_par],
            )  # fmt: skip
        except ModelError:
            continue
        if found is None or r.cost < found.cost:
            found = r
    if found is None:
        raise ModelError("the fit failed: the model did not reach Sigma_f for any start")
    return found


def _at_bound(names: list[str], x_fit, lo: list[float], hi: list[float]) -> tuple[str, ...]:
    """The parameters within 1e-3 of their search range of a bound (their value is not
    determined)."""
    span = np.array(hi) - np.array(lo)
    return tuple(
        n
        for n, x, a, b, s in zip(names, x_fit, lo, hi, span, strict=True)
        if min(x - a, b - x) < 1e-3 * s
    )


def _uncertainties(
    best, r_all: np.ndarray, r_speed: np.ndarray, notes: list[str]
) -> tuple[np.ndarray, np.ndarray]:
    """Standard errors and correlations of the fitted parameters.

    The weighted covariance of the fit ``best``, inflated by the autocorrelation time of the
    weighted speed residuals ``r_speed`` (at least 1 sample); ``r_all`` are all the weighted
    residuals. An ill-conditioned fit gets nan errors and a note in ``notes``.

    Returns ``(sig, corr)``: errors in the fit's variables ([s], [s], log K) and their
    correlation matrix.
    """
    n_par = best.x.size
    dof = max(r_all.size - n_par, 1)
    s2 = float(np.sum(r_all**2) / dof)
    tau = max(integrated_autocorrelation_time(r_speed), 1.0)
    jtj = best.jac.T @ best.jac
    cond = float(np.linalg.cond(jtj)) if np.all(np.isfinite(jtj)) else math.inf
    try:
        cov = s2 * tau * np.linalg.inv(jtj)
    except np.linalg.LinAlgError:
        cov = np.full((n_par, n_par), np.nan)
    sig = np.sqrt(np.clip(np.diag(cov), 0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sig, sig)
    off = np.abs(corr[np.triu_indices(n_par, 1)])
    off = off[np.isfinite(off)]
    largest = float(np.max(off)) if off.size else math.nan
    ill = cond > 1e10 or not np.all(np.isfinite(sig)) or largest > 0.995
    if ill:
        notes.append(
            f"ill-conditioned fit (condition number {cond:.2g}, largest correlation "
            f"{largest:.3f}): the uncertainties are not reported"
        )
        sig[:] = np.nan
    return sig, corr


def _dv0_dt_ep(v_ff: float, t_ep: float, canopy: FixedInputs) -> float:
    """Sensitivity of the early-pressurization v0 [m/s] to t_ep [s], by a 1e-4 s forward
    difference [m/s^2]."""
    v = ep_v0(v_ff, np.array([t_ep + 1e-4, t_ep]), canopy)
    return float((v[0] - v[1]) / 1e-4)


def ep_v0(v_ff: float, t_ep: np.ndarray, canopy: FixedInputs) -> np.ndarray:
    """Speed at the end of early pressurization [m/s] for each t_ep [s]: Eq. 8 under a constant
    Sigma0, or with ``canopy.sigma_ls`` the linear drag-area ramp to ``sigma_sd`` (the compiled
    kernel's integration)."""
    t_ep = np.atleast_1d(np.asarray(t_ep, float))
    c = canopy
    if c.sigma_ls is None:
        return np.array(
            [
                v0_from_early_pressurization(v_ff, t, c.sigma0, c.weight, c.density, c.mass)
                for t in t_ep
            ]
        )
    from chute.flysight.signals import kernels

    mass = c.weight / G0 if c.mass is None else c.mass
    _, _, info, _ = kernels().two_stage_many(
        np.empty(0), np.zeros(t_ep.size), t_ep, 0.0, v_ff=v_ff, weight=c.weight, mass=mass,
        rho=c.density, sigma0=c.sigma0, sigma_f=c.sigma_f, sigma_sd=c.sigma_sd,
        sigma_ls=c.sigma_ls,
    )  # fmt: skip
    return info[:, 0]


class StageHeldIPM:
    """The two-stage IPM with line stretch and early pressurization held at the measured stages,
    K the only parameter: the fit of K to the main peak alone (:meth:`at`), when the full fit's
    K and t_ep trade off against the measured timings and K runs away (issue 30).

    Parameters
    ----------
    fit : OpeningFit  The full fit (its canopy inputs, f_pre and the samples it used).
    samples : FitSamples  The GNSS and IMU samples of the fit's windows (residuals reported).
    t_ls, t_ep : float  The held line stretch (UTC POSIX [s]) and early-pressurization time [s].
    t_ls_sd, t_ep_sd : float  Their measured uncertainties [s] (nan: not measured).
    """

    def __init__(
        self,
        fit: OpeningFit,
        samples: FitSamples,
        *,
        t_ls: float,
        t_ep: float,
        t_ls_sd: float,
        t_ep_sd: float,
    ) -> None:
        self.fit, self.samples = fit, samples
        self.t_ls, self.t_ep, self.t_ls_sd, self.t_ep_sd = t_ls, t_ep, t_ls_sd, t_ep_sd

    def at(
        self, k: float, notes: tuple[str, ...] = (), k_sd: float = math.nan, rtol: float = 1e-9
    ) -> OpeningFit:
        """The :class:`OpeningFit` at K = ``k`` [-] (t_ls, t_ep held; ``k_sd`` K's uncertainty
        [-], nan: not determined; ``notes`` replace the full fit's at-bound and conditioning
        notes; ``rtol`` the integration's relative tolerance, :func:`ipm_model`'s by default)."""
        f, s, c = self.fit, self.samples, self.fit.canopy
        hist = IPMHistory(
            opening_history(
                f.v_ff, self.t_ep, c.weight, c.density, k, c.sigma0, sigma_f=c.sigma_f,
                mass=c.mass, n_ep=60, rtol=rtol, n_samples=241, sigma_sd=c.sigma_sd,
                sigma_ls=c.sigma_ls,
            ),
            c,
        )  # fmt: skip
        rv = hist.speed(s.td - self.t_ls) - s.vd
        rf = hist.force_g(s.ti - self.t_ls, s.f_pre) - s.fi if s.ti.size else np.empty(0)
        kept = tuple(
            n for n in f.notes if "bound of its search range" not in n and "ill-cond" not in n
        )
        dv0 = _dv0_dt_ep(f.v_ff, self.t_ep, f.canopy)
        return replace(
            f,
            t_ls=self.t_ls,
            t_ep=self.t_ep,
            k=float(k),
            v0=hist.v0,
            t_ls_sd=self.t_ls_sd,
            t_ep_sd=self.t_ep_sd,
            k_sd=float(k_sd),
            v0_sd=float(abs(dv0) * self.t_ep_sd),
            corr_t_ep_k=math.nan,
            rms=float(np.sqrt(np.mean(rv**2))),
            rms_imu_g=float(np.sqrt(np.mean(rf**2))) if rf.size else math.nan,
            at_bound=(),
            notes=kept + tuple(notes),
            v_model=rv + s.vd,
            t_data=s.td,
            v_data=s.vd,
            history=hist,
            model="ipm",
        )
