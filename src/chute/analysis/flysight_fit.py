"""FlySight openings: the IPM fit of the speed history, per-jump analysis and predictions.

Method (which speed, detection, fit): see :mod:`chute.analysis.flysight`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from chute.analysis.flysight import (
    Opening,
    detect_opening,
    imu_deceleration_g,
    imu_gnss_lag,
    moving_mean,
    smoothed_derivative,
    track_speed,
)
from chute.core.constants import G0
from chute.core.inputs import v0_from_early_pressurization
from chute.core.sequence import early_pressurization_speed, opening_history
from chute.errors import InputError, ModelError
from chute.io.flysight import GnssTrack, ImuRecord


@dataclass(frozen=True)
class FixedInputs:
    """The fixed inputs of a fit, in SI.

    Attributes
    ----------
    weight : float  Total weight [N].
    density : float  Air density [kg/m^3].
    sigma0 : float  Drag area during early pressurization [m^2].
    sigma_f : float  Drag area at the end of slider descent [m^2].
    mass : float or None  Total mass [kg]; None means weight / G0.
    """

    weight: float
    density: float
    sigma0: float
    sigma_f: float
    mass: float | None = None


def model_speed(t_rel, v_ff: float, t_ep: float, k: float, c: FixedInputs, *, rtol: float = 1e-9):
    """Model speed at times ``t_rel`` since the start of early pressurization [m/s].

    ``v_ff`` before 0, Eq. 8's closed form over t_ep, the IPM slider descent to Sigma_f, then
    constant Sigma_f. Returns ``(v, history)`` with the :class:`OpeningHistory`.
    """
    hist = opening_history(
        v_ff,
        t_ep,
        c.weight,
        c.density,
        k,
        c.sigma0,
        c.sigma_f,
        c.mass,
        n_ep=60,
        rtol=rtol,
        n_samples=241,
    )
    t_rel = np.asarray(t_rel, float)
    v = np.interp(t_rel, hist.t, hist.v)
    v[t_rel < 0] = v_ff
    after = t_rel > hist.t_end
    if np.any(after):
        sd = hist.slider_descent
        v[after] = early_pressurization_speed(
            t_rel[after] - hist.t_end, sd.v_f, c.sigma_f, c.weight, c.density, c.mass
        )
    return v, hist


@dataclass(frozen=True)
class OpeningFit:
    """IPM fitted to one measured speed history.

    Attributes
    ----------
    t_ls : float  Start of early pressurization (~line stretch), UTC POSIX [s].
    t_ep : float  Early-pressurization time [s].
    k : float  Spreading-rate constant K [-].
    v0 : float  Speed at the start of slider descent, Eq. 8 [m/s].
    v_ff : float  Free-fall speed [m/s].
    sigma_t_ls, sigma_t_ep, sigma_k, sigma_v0 : float  1-sigma uncertainties [s, s, -, m/s]
        (nan for a parameter held fixed).
    corr_t_ep_k : float  Correlation of t_ep and K (nan when K is fixed).
    k_fixed : bool  Whether K was held (prediction from a reference).
    rms : float  RMS speed residual [m/s].
    n_points : int  Samples fitted.
    t_data, v_data, v_model : ndarray  Fitted samples [s, m/s, m/s].
    history : OpeningHistory  The model at the best fit (time since t_ls).
    canopy : FixedInputs  The fixed inputs.
    """

    t_ls: float
    t_ep: float
    k: float
    v0: float
    v_ff: float
    sigma_t_ls: float
    sigma_t_ep: float
    sigma_k: float
    sigma_v0: float
    corr_t_ep_k: float
    k_fixed: bool
    rms: float
    n_points: int
    t_data: np.ndarray = field(repr=False)
    v_data: np.ndarray = field(repr=False)
    v_model: np.ndarray = field(repr=False)
    history: object = field(repr=False)
    canopy: FixedInputs = field(repr=False)


def fit_opening(
    t: np.ndarray,
    v: np.ndarray,
    opening: Opening,
    canopy: FixedInputs,
    *,
    k: float | None = None,
    k_start: float = 0.1,
    t_ep_max: float = 3.0,
) -> OpeningFit:
    """Fit t_ls, t_ep and K (or t_ls and t_ep with ``k`` given) to a measured speed history.

    Parameters
    ----------
    t, v : ndarray  Sample times (UTC POSIX) [s] and the speed to fit [m/s].
    opening : Opening  The detection (window, v_ff).
    canopy : FixedInputs  Weight, density, Sigma0, Sigma_f [SI].
    k : float, optional  Hold K at this value (predict from a reference) [-].
    k_start : float  Initial K [-].
    t_ep_max : float  Upper bound of t_ep [s].
    """
    from scipy.optimize import least_squares

    sel = (t >= opening.t_deploy - 1.0) & (t <= opening.t_end)
    td, vd = np.asarray(t[sel], float), np.asarray(v[sel], float)
    n_par = 2 if k is not None else 3
    if td.size <= n_par + 1:
        raise ModelError(f"only {td.size} samples in the opening window: too few to fit")
    t_ref = opening.t_deploy
    v_ff = opening.v_ff

    # x = (1 + t_ls - t_deploy, 1 + t_ep, log K): offsets by 1 s keep the relative
    # finite-difference steps of least_squares away from zero.
    def unpack(x):
        return x[0] - 1.0 + t_ref, x[1] - 1.0, (k if k is not None else math.exp(x[2]))

    def resid(x):
        t_ls, t_ep, kk = unpack(x)
        return model_speed(td - t_ls, v_ff, t_ep, kk, canopy)[0] - vd

    t_ep0 = 0.5 * min(opening.duration, t_ep_max)
    kx = [] if k is not None else [math.log(k_start)]
    lo = [0.0, 1.0] + ([] if k is not None else [math.log(1e-3)])
    hi = [1.5, 1.0 + t_ep_max] + ([] if k is not None else [math.log(20.0)])
    best = None
    for f_ep in (1.0, 0.25, 1.5):
        start = [1.0, 1.0 + f_ep * t_ep0, *kx]
        try:
            r = least_squares(
                resid, start, bounds=(lo, hi), diff_step=1e-4, x_scale=[0.1, 0.1, 0.5][:n_par]
            )
        except ModelError:
            continue
        if best is None or r.cost < best.cost:
            best = r
    if best is None:
        raise ModelError("the fit failed: the model did not reach Sigma_f for any start")
    t_ls, t_ep, kk = unpack(best.x)
    dof = max(td.size - n_par, 1)
    s2 = 2.0 * best.cost / dof
    try:
        cov = s2 * np.linalg.inv(best.jac.T @ best.jac)
    except np.linalg.LinAlgError:
        cov = np.full((n_par, n_par), np.nan)
    sig = np.sqrt(np.clip(np.diag(cov), 0, None))
    v0 = v0_from_early_pressurization(
        v_ff, t_ep, canopy.sigma0, canopy.weight, canopy.density, canopy.mass
    )
    dv0 = (
        v0_from_early_pressurization(
            v_ff, t_ep + 1e-4, canopy.sigma0, canopy.weight, canopy.density, canopy.mass
        )
        - v0
    ) / 1e-4
    v_model, hist = model_speed(td - t_ls, v_ff, t_ep, kk, canopy)
    return OpeningFit(
        t_ls=t_ls,
        t_ep=t_ep,
        k=kk,
        v0=v0,
        v_ff=v_ff,
        sigma_t_ls=float(sig[0]),
        sigma_t_ep=float(sig[1]),
        sigma_k=float(kk * sig[2]) if k is None else math.nan,
        sigma_v0=float(abs(dv0) * sig[1]),
        corr_t_ep_k=float(cov[1, 2] / (sig[1] * sig[2]))
        if k is None and sig[1] * sig[2] > 0
        else math.nan,
        k_fixed=k is not None,
        rms=float(math.sqrt(2.0 * best.cost / td.size)),
        n_points=int(td.size),
        t_data=td,
        v_data=vd,
        v_model=v_model,
        history=hist,
        canopy=canopy,
    )


@dataclass(frozen=True)
class JumpAnalysis:
    """One FlySight jump: detection, fit, measured and model peaks.

    Attributes
    ----------
    track : GnssTrack  The track read.
    imu : ImuRecord or None  The IMU, when a SENSOR.CSV was given.
    opening : Opening  The detection.
    fit : OpeningFit  The IPM fit.
    a_max_g_gnss : float  Peak deceleration from the fitted GNSS speed (+/- half_width slope) [g].
    t_peak_gnss : float  Its time, UTC POSIX [s].
    a_max_g_imu : float  Peak of the IMU |f| - 1 after a +/- half_width moving mean [g] (nan).
    a_max_g_imu_raw : float  Peak of the raw IMU |f| - 1 [g] (nan without IMU).
    t_peak_imu : float  Time of the smoothed IMU peak, UTC POSIX [s] (nan without IMU).
    imu_lag : float  IMU-vs-GNSS lag from cross-correlation [s] (nan without IMU).
    a_max_g_model : float  Peak of the two-stage model deceleration [g].
    t_peak_model : float  Its time, UTC POSIX [s].
    a_max_g_model_smoothed : float  Peak of the model speed sampled at the GNSS times and
        differentiated like the data [g] (the like-for-like comparison with a_max_g_gnss).
    t_peak_model_smoothed : float  Its time (a GNSS sample time), UTC POSIX [s].
    """

    track: GnssTrack
    imu: ImuRecord | None
    opening: Opening
    fit: OpeningFit
    a_max_g_gnss: float
    t_peak_gnss: float
    a_max_g_imu: float
    a_max_g_imu_raw: float
    t_peak_imu: float
    imu_lag: float
    a_max_g_model: float
    t_peak_model: float
    a_max_g_model_smoothed: float
    t_peak_model_smoothed: float

    @property
    def a_max_g_measured(self) -> float:
        """The measured peak: IMU when present, else GNSS [g]."""
        return self.a_max_g_imu if self.imu is not None else self.a_max_g_gnss

    @property
    def t_peak_measured(self) -> float:
        """Time of the measured peak, UTC POSIX [s]."""
        return self.t_peak_imu if self.imu is not None else self.t_peak_gnss


def analyse_jump(
    track: GnssTrack,
    fixed: FixedInputs,
    imu: ImuRecord | None = None,
    *,
    speed: str = "total",
    k: float | None = None,
    half_width: float = 0.25,
    opening: Opening | None = None,
) -> JumpAnalysis:
    """Detect the opening, fit the IPM (K free, or held at ``k``) and compare the peaks.

    Parameters
    ----------
    track : GnssTrack  The FlySight track.
    fixed : FixedInputs  Weight, density, Sigma0, Sigma_f [SI].
    imu : ImuRecord, optional  IMU on the GNSS clock (FlySight 2 SENSOR.CSV).
    speed : str  Speed fitted (see the module docstring).
    k : float, optional  Hold K (prediction from a reference jump) [-].
    half_width : float  Half-width of the differentiating / averaging window [s].
    opening : Opening, optional  A detection to reuse.
    """
    op = opening or detect_opening(track, speed, half_width=half_width)
    v = track_speed(track, op.speed_kind, (op.wind_n, op.wind_e))
    fit = fit_opening(track.t, v, op, fixed, k=k)
    t = track.t
    win = (t >= op.t_deploy - 0.5) & (t <= op.t_end)
    a_gnss = -smoothed_derivative(t, v, half_width) / G0
    i_g = int(np.argmax(np.where(win, a_gnss, -np.inf)))
    h = fit.history
    i_m = int(np.argmax(h.a_g))
    tw = t[win]
    vm = model_speed(tw - fit.t_ls, fit.v_ff, fit.t_ep, fit.k, fixed)[0]
    a_sm = -smoothed_derivative(tw, vm, half_width) / G0
    a_ms, t_ms = float(np.max(a_sm)), float(tw[int(np.argmax(a_sm))])
    nan = math.nan
    a_imu = a_imu_raw = t_imu = lag = nan
    if imu is not None:
        iw = (imu.t >= op.t_deploy - 0.5) & (imu.t <= op.t_end)
        if np.count_nonzero(iw) == 0:
            raise InputError("sensor", "the IMU has no samples inside the opening window")
        ai = imu_deceleration_g(imu)
        am = moving_mean(imu.t, ai, half_width)
        j = int(np.argmax(np.where(iw, am, -np.inf)))
        a_imu, t_imu = float(am[j]), float(imu.t[j])
        a_imu_raw = float(np.max(ai[iw]))
        lag = imu_gnss_lag(track, imu, op, half_width)
    return JumpAnalysis(
        track=track,
        imu=imu,
        opening=op,
        fit=fit,
        a_max_g_gnss=float(a_gnss[i_g]),
        t_peak_gnss=float(t[i_g]),
        a_max_g_imu=a_imu,
        a_max_g_imu_raw=a_imu_raw,
        t_peak_imu=t_imu,
        imu_lag=lag,
        a_max_g_model=float(h.a_g[i_m]),
        t_peak_model=float(fit.t_ls + h.t[i_m]),
        a_max_g_model_smoothed=a_ms,
        t_peak_model_smoothed=t_ms,
    )


def match_report(
    j: JumpAnalysis, a_tol_g: float = 0.5, a_tol_rel: float = 0.15, t_tol: float = 0.3
) -> dict:
    """Measured vs model a_max and t_max for one jump, with a good-match flag.

    ``t_max`` is measured from the start of slider descent, ``t_ls + t_ep``, as in the paper
    (for both, with the fitted t_ls and t_ep). The like-for-like peak comparison uses the model
    speed passed through the same differentiator as the GNSS data (``a_max_g_model_smoothed``
    vs ``a_max_g_gnss``). Good match: ``|da_max| <= a_tol_g + a_tol_rel * a_max_measured`` and
    ``|dt_max| <= t_tol`` (chute's thresholds: about the GNSS resolution of 2-3 samples and the
    paper's "within about 1 g" spread, tightened).
    """
    t_sd = j.fit.t_ls + j.fit.t_ep
    a_meas, a_mod = j.a_max_g_gnss, j.a_max_g_model_smoothed
    t_meas, t_mod = j.t_peak_gnss - t_sd, j.t_peak_model_smoothed - t_sd
    good = abs(a_mod - a_meas) <= a_tol_g + a_tol_rel * abs(a_meas) and abs(t_mod - t_meas) <= t_tol
    return {
        "a_max_g_measured": j.a_max_g_measured,
        "a_max_g_gnss": a_meas,
        "a_max_g_model": j.a_max_g_model,
        "a_max_g_model_smoothed": a_mod,
        "t_max_s_measured": t_meas,
        "t_max_s_model": t_mod,
        "t_max_s_model_unsmoothed": j.t_peak_model - t_sd,
        "good_match": bool(good),
        "good_match_rule": f"|da_max| <= {a_tol_g:g} g + {a_tol_rel:g} x measured (GNSS vs model "
        f"through the same differentiator) and |dt_max| <= {t_tol:g} s",
    }
