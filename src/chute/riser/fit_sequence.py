"""Fit the whole-opening model (``chute fit --model sequence``) to a riser-load record.

Unlike :mod:`chute.riser.fit`, which matches the IPM to the slider-descent part only, this fit
compares the riser force of :func:`chute.core.opening.solve.solve_opening` with the measured force over
the whole opening: from just before line stretch to past the end of inflation (snatch, early
pressurization, slider descent and the start of glide).

Time alignment: the record time of the model's line stretch is first found by overlaying the
model's early force (snatch and early pressurization) on the record's, within 0.3 s of the force
onset detected by :func:`chute.riser.stages.detect_stages`; a time shift of at most 8 ms
about it is then fitted with the rest. Fitted: log K always; optionally t_ep (model time from
line stretch to slider descent, start value from the detected start of slider descent, within
+/- 0.3 s), log Sigma0, the line frequency and the drag-area fill time t_fill. Least squares on
``(F_model - F_data) / (m_p G0)`` with ``scipy.optimize.least_squares``; standard errors as in
:mod:`chute.riser.fit` (inflated by the integrated autocorrelation time of the residuals).

Reported: the fitted values, and which stage holds the measured and the model force peak (the
stage boundaries being the model's, in the record's time base).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from chute.core.constants import G0
from chute.core.opening.model import OpeningParameters, stiffness_from_frequency
from chute.core.opening.solution import OpeningSolution
from chute.core.opening.solve import solve_opening
from chute.core.records import json_fields
from chute.errors import InputError, ModelError
from chute.riser.fit_model import LINE_FREQUENCY_DEFAULT_HZ, T_EP_RANGE_S
from chute.riser.stages import Stages, detect_stages
from chute.signal import inflated_standard_errors

#: fit window: from this long after the aligned line stretch to this long after the detected end
#: of inflation [s]. Starting after line stretch keeps the step of the line damper's force there
#: (c_l times the snatch speed) out of the window for every shift the fit may try.
LEAD_S, TAIL_S = 0.01, 0.5
#: line stretch is searched within this much of the detected force onset [s]
SEARCH_S = 0.3
#: then refined by a fitted time shift of at most this much [s] (< LEAD_S)
ALIGN_S = 0.008
#: scale of each fitted parameter in the solver's variables (see fit_sequence)
_SCALES = {
    "log_k": 1.0,
    "shift": 0.01,
    "t_ep": 0.1,
    "log_sigma0": 1.0,
    "line_frequency": 1.0,
    "t_fill": 0.1,
}
#: largest drag-area fill time the fit may try [s]
FILL_TIME_MAX_S = 0.5
_OFFSET = 10.0
#: line frequency range allowed in the fit [Hz]
LINE_FREQUENCY_RANGE_HZ = (2.0, 20.0)


@dataclass(frozen=True)
class SequenceFit:
    """Result of :func:`fit_sequence`. Times in the record's time base unless stated.

    Attributes
    ----------
    file : str  Record name.
    params : OpeningParameters  The fitted model's inputs.
    solution : OpeningSolution  Its solve (times since line stretch).
    t_line_stretch : float  Record time of the model's line stretch [s].
    k, k_stderr : float  Fitted K and its standard error [-].
    t_ep_s, t_ep_stderr_s : float  Model t_ep (from line stretch) and its error [s] (nan: fixed).
    sigma0_m2, sigma0_stderr_m2 : float  Sigma0 and its error [m^2] (error nan: fixed).
    line_frequency_hz, line_frequency_stderr_hz : float  Line frequency and its error [Hz].
    fill_time_s, fill_time_stderr_s : float  Drag-area fill time t_fill and its error [s].
    peak_measured_g, t_peak_measured_s, peak_measured_stage : float, float, str
        Largest low-passed measured force as a deceleration F/(m_p g) - 1 [g], its time, its stage.
    peak_model_g, t_peak_model_s, peak_model_stage : float, float, str  The same for the model.
    rms_residual_g : float  Rms of the residuals [g].
    n_residuals : int  Samples compared.
    n_eff : float  Effective number of independent residuals.
    nfev : int  Model evaluations.
    at_bound : tuple of str  Fitted parameters that ended on a bound (no standard error).
    t, force_data, force_model : ndarray  Compared series [s], [N] (for plots).
    """

    file: str
    params: OpeningParameters = field(repr=False)
    solution: OpeningSolution = field(repr=False)
    t_line_stretch: float
    k: float
    k_stderr: float
    t_ep_s: float
    t_ep_stderr_s: float
    sigma0_m2: float
    sigma0_stderr_m2: float
    line_frequency_hz: float
    line_frequency_stderr_hz: float
    fill_time_s: float
    fill_time_stderr_s: float
    peak_measured_g: float
    t_peak_measured_s: float
    peak_measured_stage: str
    peak_model_g: float
    t_peak_model_s: float
    peak_model_stage: str
    rms_residual_g: float
    n_residuals: int
    n_eff: float
    nfev: int
    at_bound: tuple[str, ...] = ()
    t: np.ndarray = field(repr=False, default=None)
    force_data: np.ndarray = field(repr=False, default=None)
    force_model: np.ndarray = field(repr=False, default=None)

    def to_dict(self) -> dict:
        """JSON-ready summary (``chute fit --model sequence --json``)."""
        t0 = self.t_line_stretch
        return {
            "model": "sequence",
            **json_fields(
                self, "file", "k", "k_stderr", "t_ep_s", "t_ep_stderr_s", "sigma0_m2",
                "sigma0_stderr_m2", "line_frequency_hz", "line_frequency_stderr_hz",
                "fill_time_s", "fill_time_stderr_s",
            ),
            "t_line_stretch_s": t0,
            **json_fields(
                self, "peak_measured_g", "t_peak_measured_s", "peak_measured_stage",
                "peak_model_g", "t_peak_model_s", "peak_model_stage", "rms_residual_g",
                "n_residuals", "n_eff", "nfev", "at_bound",
            ),
            "stages": [
                dict(st.to_dict(), t_start_s=st.t_start + t0, t_end_s=st.t_end + t0)
                for st in self.solution.stages
            ],
        }  # fmt: skip


def _stage_name(sol: OpeningSolution, t_model: float) -> str:
    for st in sol.stages:
        if st.t_start <= t_model <= st.t_end and st.t_end > st.t_start:
            return st.name
    return "before_line_stretch" if t_model < 0 else "after_glide"


def _align(t: np.ndarray, st: Stages, sol: OpeningSolution) -> tuple[float, float]:
    """Record time of line stretch that best overlays the model's early force on the record's.

    Least squares between the record's lightly filtered force and the model's riser force from
    0.3 s before the detected force onset to the detected start of slider descent, over line
    stretch times within +/- SEARCH_S of the onset (1 ms steps). Returns (sum of squares, time).
    """
    early = (t >= st.t_onset - SEARCH_S) & (t <= st.t_sd_start)
    te, fe = t[early], st.light[early]
    best, t_best = math.inf, st.t_onset
    for t_ls in st.t_onset + np.arange(-SEARCH_S, SEARCH_S, 1e-3):
        fm = np.interp(te - t_ls, sol.t, sol.riser_force, left=0.0)
        sse = float(np.sum((fm - fe) ** 2))
        if sse < best:
            best, t_best = sse, float(t_ls)
    return best, t_best


def fit_sequence(
    record,
    base: OpeningParameters,
    *,
    fit_t_ep: bool = True,
    fit_sigma0: bool = False,
    fit_line_frequency: bool = False,
    fit_fill_time: bool = False,
    line_frequency: float | str | None = "auto",
    source: str = "auto",
) -> SequenceFit:
    """Fit K (and optionally t_ep, Sigma0, the line frequency) to a whole riser-load record.

    Parameters
    ----------
    record : RiserLoad  ``t`` [s], ``force`` [N], ``switch``, ``source``.
    base : OpeningParameters  Fixed inputs; its k, t_ep, sigma0 are start values. Its m_p is the
        mass hanging on the risers.
    fit_t_ep, fit_sigma0, fit_line_frequency, fit_fill_time : bool  What is fitted besides K
        (t_fill: the drag area's growth time to Sigma0, within 0-0.5 s and below t_ep).
    line_frequency : "auto", float or None  Line frequency [Hz] (start value if fitted); None:
        rigid lines; "auto": the record's spectral peak in 3-10 Hz
        (:func:`chute.riser.match.estimate_line_frequency`), else 6 Hz.
    source : str  Stage source for the detection: ``"auto"``, ``"peak"`` or ``"switch"``.

    Raises
    ------
    InputError  No opening found in the record; fitting the frequency of rigid lines.
    ModelError  The least-squares fit does not converge.
    """
    if fit_line_frequency and line_frequency is None:
        raise InputError("line_frequency", "a frequency is needed to fit it (not rigid lines)")
    if line_frequency is not None and not isinstance(line_frequency, str):
        if not (line_frequency > 0 and math.isfinite(line_frequency)):
            raise InputError("line_frequency", f"must be > 0, got {line_frequency!r}")
    m_p = base.m_p
    st: Stages = detect_stages(
        record.t, record.force, record.switch, source=source, payload_mass=m_p, g=base.g,
        field_name=f"file {record.source}",
    )  # fmt: skip
    t = np.asarray(record.t, float)
    f_data = np.asarray(record.force, float)
    if isinstance(line_frequency, str):
        if line_frequency != "auto":
            raise InputError(
                "line_frequency", f"must be auto, none or a frequency, got {line_frequency!r}"
            )
        from chute.riser.match import estimate_line_frequency

        f_est = estimate_line_frequency(t, f_data, st.trend, st.t_snatch, st.t_end)
        line_frequency = f_est if math.isfinite(f_est) else LINE_FREQUENCY_DEFAULT_HZ

    t_ls0, t_fill0 = _start_alignment(t, st, base, line_frequency, fit_fill_time)
    t_ep0 = st.t_sd_start - t_ls0
    sel = (t >= t_ls0 + LEAD_S) & (t <= st.t_end + TAIL_S)
    tw, yw = t[sel], f_data[sel]
    if tw.size < 10:
        raise InputError(f"file {record.source}", "fewer than 10 samples in the opening")
    names, x0, lo, hi = _free_parameters(
        base,
        t_ep0,
        t_fill0,
        line_frequency,
        fit_t_ep=fit_t_ep,
        fit_sigma0=fit_sigma0,
        fit_line_frequency=fit_line_frequency,
        fit_fill_time=fit_fill_time,
    )
    fixed = (t_ep0, line_frequency, t_fill0)
    res, x_fit, scale = _least_squares(base, names, fixed, x0, lo, hi, t_ls0, tw, yw)
    p, sol, t_ls, f_model = _model_force(base, names, fixed, x_fit, t_ls0, tw)
    r = res.fun
    n = r.size
    sd, tau = _standard_errors(res, len(names), scale)
    at_bound = _at_bound(names, x_fit, lo, hi, scale)

    def err(name, factor=1.0):
        if name not in names or name in at_bound:
            return math.nan
        return float(factor * sd[names.index(name)])

    k, t_ep, s0, freq, t_fill = _unpack(base, names, fixed, x_fit)
    if abs(x_fit[1]) > 0.99 * ALIGN_S:
        raise ModelError(
            f"the sequence fit could not align model and record: the time shift hit its bound "
            f"({ALIGN_S * 1e3:.0f} ms) about the overlay of the early force"
        )
    peaks = _peaks(st.trend[sel], f_model, tw, t_ls, sol, m_p * base.g)
    return SequenceFit(
        file=record.source,
        params=p,
        solution=sol,
        t_line_stretch=float(t_ls),
        k=k,
        k_stderr=err("log_k", k),
        t_ep_s=float(t_ep),
        t_ep_stderr_s=err("t_ep"),
        sigma0_m2=float(s0),
        sigma0_stderr_m2=err("log_sigma0", s0),
        line_frequency_hz=math.nan if freq is None else float(freq),
        line_frequency_stderr_hz=err("line_frequency"),
        fill_time_s=float(t_fill),
        fill_time_stderr_s=err("t_fill"),
        at_bound=at_bound,
        **peaks,
        rms_residual_g=float(np.sqrt(np.mean(r * r))),
        n_residuals=n,
        n_eff=n / tau,
        nfev=int(res.nfev),
        t=tw,
        force_data=yw,
        force_model=f_model,
    )


def _params_for(base: OpeningParameters, k, t_ep, s0, freq, t_fill) -> OpeningParameters:
    """The model inputs: ``base`` with K [-], t_ep [s], Sigma0 [m^2], t_fill [s] and the line
    stiffness of frequency ``freq`` [Hz] (None: rigid lines)."""
    kl = None
    if freq is not None:
        kl = stiffness_from_frequency(
            freq, base.m_p, base.m_c, base.apparent_mass_coeff, base.density, base.sigma_f
        )
    return dataclasses.replace(base, k=k, t_ep=t_ep, sigma0=s0, line_stiffness=kl, t_fill=t_fill)


def _start_alignment(
    t: np.ndarray, st: Stages, base: OpeningParameters, line_frequency, fit_fill_time: bool
) -> tuple[float, float]:
    """The start of the fit: the line-stretch time (and fill time, when fitted) that best
    overlays the model's early force on the record's (:func:`_align`).

    Returns
    -------
    t_ls0 : float  Record time of line stretch [s].
    t_fill0 : float  Drag-area fill time [s] (base's unless ``fit_fill_time``: the best of six
        from 0 to min(FILL_TIME_MAX_S, 0.8 t_ep)).
    """
    fills = (base.t_fill,)
    if fit_fill_time:
        top = min(FILL_TIME_MAX_S, 0.8 * base.t_ep, 0.8 * st.t_ep)
        fills = tuple(np.linspace(0.0, top, 6))
    starts = []
    for tf in fills:
        sol0 = solve_opening(_params_for(base, base.k, base.t_ep, base.sigma0, line_frequency, tf))
        starts.append((*_align(t, st, sol0), tf))
    _, t_ls0, t_fill0 = min(starts)
    return t_ls0, t_fill0


def _free_parameters(
    base: OpeningParameters,
    t_ep0: float,
    t_fill0: float,
    line_frequency,
    *,
    fit_t_ep: bool,
    fit_sigma0: bool,
    fit_line_frequency: bool,
    fit_fill_time: bool,
) -> tuple[list[str], list[float], list[float], list[float]]:
    """The fitted parameters with their start values and bounds.

    Returns ``(names, x0, lo, hi)``: always ``log_k`` and ``shift`` (the line-stretch time shift
    [s], within +/- ALIGN_S), then whichever of ``t_ep`` [s] (start ``t_ep0``, +/- T_EP_RANGE_S),
    ``log_sigma0`` (Sigma0 / 4 to min(4 Sigma0, 0.9 Sigma_f)), ``line_frequency`` [Hz]
    (LINE_FREQUENCY_RANGE_HZ) and ``t_fill`` [s] (start ``t_fill0``) are fitted.
    """
    names = ["log_k", "shift"]
    x0, lo, hi = [math.log(base.k), 0.0], [-math.inf, -ALIGN_S], [math.inf, ALIGN_S]
    if fit_t_ep:
        names.append("t_ep")
        a, b = max(0.02, t_ep0 - T_EP_RANGE_S), t_ep0 + T_EP_RANGE_S
        x0.append(min(max(t_ep0, a + 1e-9), b - 1e-9))
        lo.append(a)
        hi.append(b)
    if fit_sigma0:
        names.append("log_sigma0")
        x0.append(math.log(base.sigma0))
        lo.append(math.log(base.sigma0 / 4))
        hi.append(math.log(min(4 * base.sigma0, 0.9 * base.sigma_f)))
    if fit_line_frequency:
        names.append("line_frequency")
        a, b = LINE_FREQUENCY_RANGE_HZ
        x0.append(min(max(float(line_frequency), a + 1e-9), b - 1e-9))
        lo.append(a)
        hi.append(b)
    if fit_fill_time:
        names.append("t_fill")
        b = min(FILL_TIME_MAX_S, 0.9 * (lo[2] if fit_t_ep else t_ep0))
        x0.append(min(max(t_fill0, 0.05 * b), 0.99 * b))
        lo.append(0.0)
        hi.append(b)
    return names, x0, lo, hi


def _unpack(base: OpeningParameters, names: list[str], fixed: tuple, x: np.ndarray) -> tuple:
    """``(k [-], t_ep [s], sigma0 [m^2], line frequency [Hz] or None, t_fill [s])`` from the
    fitted vector ``x``; ``fixed`` = (t_ep, line frequency, t_fill) for those not fitted."""
    t_ep0, line_frequency, t_fill0 = fixed
    d = dict(zip(names, x, strict=True))
    return (
        math.exp(d["log_k"]),
        d.get("t_ep", t_ep0),
        math.exp(d["log_sigma0"]) if "log_sigma0" in d else base.sigma0,
        d.get("line_frequency", line_frequency),
        d.get("t_fill", t_fill0),
    )


def _model_force(
    base: OpeningParameters,
    names: list[str],
    fixed: tuple,
    x: np.ndarray,
    t_ls0: float,
    tw: np.ndarray,
) -> tuple[OpeningParameters, OpeningSolution, float, np.ndarray]:
    """Solve the model at the fitted vector ``x`` and sample its riser force at record times.

    Returns ``(params, solution, t_ls, force)``: the record time of line stretch ``t_ls0 +
    shift`` [s] and the riser force at ``tw`` [N] (0 outside the solved opening).
    """
    p = _params_for(base, *_unpack(base, names, fixed, x))
    sol = solve_opening(p)
    t_ls = t_ls0 + x[1]
    tm = tw - t_ls
    f = np.zeros(tw.size)
    inside = (tm >= 0.0) & (tm <= sol.stages[-1].t_end)
    f[inside] = sol.at(tm[inside])["riser_force"]
    return p, sol, t_ls, f


def _least_squares(
    base: OpeningParameters,
    names: list[str],
    fixed: tuple,
    x0: list[float],
    lo: list[float],
    hi: list[float],
    t_ls0: float,
    tw: np.ndarray,
    yw: np.ndarray,
):
    """Fit the model force to the record's ``yw`` [N] at ``tw`` [s], residuals in [g].

    Returns ``(res, x_fit, scale)``: scipy's result (in solver units), the fitted vector and
    the scale of each parameter.

    Raises
    ------
    ModelError  The fit does not converge.
    """
    from scipy.optimize import least_squares

    # least_squares works on z = 10 + (x - x0) / scale: O(10) values, so that its relative
    # difference step (1e-4) is 1e-3 scale whatever x0 (a relative step on x = 0 would vanish)
    x0 = np.array(x0)
    scale = np.array([_SCALES[n] for n in names])

    def to_x(z):
        return x0 + (np.asarray(z) - _OFFSET) * scale

    def resid(z):
        try:
            f = _model_force(base, names, fixed, to_x(z), t_ls0, tw)[3]
        except (ModelError, InputError):
            return np.full(yw.size, 1e3)
        return (f - yw) / (base.m_p * G0)

    z_lo = _OFFSET + (np.array(lo) - x0) / scale
    z_hi = _OFFSET + (np.array(hi) - x0) / scale
    z0 = np.full(x0.size, _OFFSET)
    res = least_squares(resid, z0, bounds=(z_lo, z_hi), diff_step=1e-4, x_scale="jac")
    x_fit = to_x(res.x)
    if not res.success:
        raise ModelError(f"the sequence fit did not converge: {res.message}")
    return res, x_fit, scale


def _standard_errors(res, npar: int, scale: np.ndarray) -> tuple[np.ndarray, float]:
    """Standard errors of the fitted parameters, in their own units (``scale`` x solver units),
    inflated by the square root of the residuals' integrated autocorrelation time.

    Returns ``(sd, tau)``: nan errors when the Jacobian is singular; tau in samples.
    """
    sd, _, tau = inflated_standard_errors(res, npar)
    return sd * scale, tau


def _at_bound(names: list[str], x_fit, lo, hi, scale: np.ndarray) -> tuple[str, ...]:
    """The fitted parameters that ended on a bound: they have no standard error (the constraint
    is active)."""
    tol = 1e-3 * scale
    return tuple(
        n for i, n in enumerate(names) if x_fit[i] - lo[i] < tol[i] or hi[i] - x_fit[i] < tol[i]
    )


def _peaks(
    trend: np.ndarray,
    f_model: np.ndarray,
    tw: np.ndarray,
    t_ls: float,
    sol: OpeningSolution,
    weight: float,
) -> dict:
    """The largest measured (low-passed ``trend``) and model force on ``tw`` [s], as a
    deceleration F / weight - 1 [g], with their times [s] and stages (SequenceFit fields)."""
    i_meas, i_mod = int(np.argmax(trend)), int(np.argmax(f_model))
    return {
        "peak_measured_g": float(trend[i_meas] / weight - 1.0),
        "t_peak_measured_s": float(tw[i_meas]),
        "peak_measured_stage": _stage_name(sol, float(tw[i_meas] - t_ls)),
        "peak_model_g": float(f_model[i_mod] / weight - 1.0),
        "t_peak_model_s": float(tw[i_mod]),
        "peak_model_stage": _stage_name(sol, float(tw[i_mod] - t_ls)),
    }
