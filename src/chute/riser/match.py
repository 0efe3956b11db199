"""Agreement of an IPM curve with a measured jump, and the "good match" criterion.

The model and the data are low-passed alike (the trend
filter of :mod:`chute.riser.stages`) and compared over the fit window. ``good_match`` holds
when all of

- the whole-curve normalised rms error ``nrmse = rms(model - data) / a_max_measured`` is at most
  ``NRMSE_MAX``;
- the peak decelerations agree within ``A_MAX_TOL`` (relative);
- the peak times agree within ``T_MAX_TOL_S``;
- the model lies inside the local oscillation envelope of the data (running min/max of the
  30 Hz trace over ``ENVELOPE_WINDOW_S``) for at least ``ENVELOPE_MIN`` of the window.

The thresholds were calibrated on synthetic jumps (all generated with the true K must pass; the
same jumps predicted with K off by 2x must fail); see ``docs/riser_loads.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from chute.core.solve import IPMSolution
from chute.signal import lowpass

NRMSE_MAX = 0.15
A_MAX_TOL = 0.12
T_MAX_TOL_S = 0.12
ENVELOPE_MIN = 0.75
ENVELOPE_WINDOW_S = 0.25
PEAK_TO_MEDIAN = 2.0


@dataclass(frozen=True)
class MatchMetrics:
    """Agreement of model and data over the slider-descent window.

    Attributes
    ----------
    a_max_g_measured : float  Peak of the low-passed data deceleration [g].
    a_max_g_model : float  The IPM's a_max [g].
    a_max_g_model_lp : float  Peak of the low-passed model [g] (compared with the data).
    t_max_s_measured : float  Time of the data peak since the model's start of slider descent [s].
    t_max_s_model : float  The IPM's t_max [s].
    t_max_s_model_lp : float  Time of the low-passed model's peak, same origin [s].
    a_max_error : float  (a_max_g_model_lp - a_max_g_measured) / a_max_g_measured [-].
    t_max_error_s : float  t_max_s_model_lp - t_max_s_measured [s].
    nrmse : float  rms(model_lp - data_lp) / a_max_g_measured over the window [-].
    bias_g : float  Mean of model_lp - data_lp over the window [g].
    envelope_fraction : float  Fraction of the window with the model inside the envelope [-].
    good_match : bool  All four criteria hold.
    notes : tuple of str  Which criteria failed.
    """

    a_max_g_measured: float
    a_max_g_model: float
    a_max_g_model_lp: float
    t_max_s_measured: float
    t_max_s_model: float
    t_max_s_model_lp: float
    a_max_error: float
    t_max_error_s: float
    nrmse: float
    bias_g: float
    envelope_fraction: float
    good_match: bool
    notes: tuple[str, ...]


def match_metrics(
    t: np.ndarray,
    model_g: np.ndarray,
    trend_g: np.ndarray,
    light_g: np.ndarray,
    sel: np.ndarray,
    t_sd: float,
    sol: IPMSolution,
    cutoff: float,
) -> MatchMetrics:
    """Compute the agreement measures and ``good_match`` (criterion in the module docstring).

    ``model_g`` may be nan before the snatch; the model is low-passed from its first value on,
    at the data's trend ``cutoff`` [Hz] (nan: not filtered, as the data).
    """
    from scipy.ndimage import maximum_filter1d, minimum_filter1d

    ok = np.isfinite(model_g)
    model_lp = np.full_like(model_g, np.nan)
    model_lp[ok] = lowpass(t[ok], model_g[ok], cutoff) if math.isfinite(cutoff) else model_g[ok]
    d = model_lp[sel] - trend_g[sel]
    i_data = int(np.argmax(trend_g[sel]))
    i_model = int(np.argmax(model_lp[sel]))
    tw = t[sel]
    a_meas = float(trend_g[sel][i_data])
    a_lp = float(model_lp[sel][i_model])
    fs = 1.0 / float(np.median(np.diff(t)))
    size = max(3, int(round(ENVELOPE_WINDOW_S * fs)) | 1)
    hi = maximum_filter1d(light_g, size, mode="nearest")[sel]
    lo = minimum_filter1d(light_g, size, mode="nearest")[sel]
    m = model_g[sel]
    env = float(np.mean((m >= lo) & (m <= hi)))
    nrmse = float(np.sqrt(np.mean(d * d)) / abs(a_meas)) if a_meas != 0 else math.inf
    da = (a_lp - a_meas) / a_meas if a_meas != 0 else math.inf
    dt = float(tw[i_model] - tw[i_data])
    notes = []
    if not nrmse <= NRMSE_MAX:
        notes.append(f"nrmse {nrmse:.3f} > {NRMSE_MAX}")
    if not abs(da) <= A_MAX_TOL:
        notes.append(f"a_max off by {100 * da:+.1f}% (limit {100 * A_MAX_TOL:.0f}%)")
    if not abs(dt) <= T_MAX_TOL_S:
        notes.append(f"t_max off by {dt:+.3f} s (limit {T_MAX_TOL_S} s)")
    if not env >= ENVELOPE_MIN:
        notes.append(f"inside envelope {100 * env:.0f}% < {100 * ENVELOPE_MIN:.0f}%")
    return MatchMetrics(
        a_max_g_measured=a_meas,
        a_max_g_model=sol.a_max_g,
        a_max_g_model_lp=a_lp,
        t_max_s_measured=float(tw[i_data] - t_sd),
        t_max_s_model=sol.t_max_s,
        t_max_s_model_lp=float(tw[i_model] - t_sd),
        a_max_error=float(da),
        t_max_error_s=dt,
        nrmse=nrmse,
        bias_g=float(np.mean(d)),
        envelope_fraction=env,
        good_match=not notes,
        notes=tuple(notes),
    )


def estimate_line_frequency(
    t: np.ndarray,
    force: np.ndarray,
    trend: np.ndarray,
    t0: float,
    t1: float,
    band: tuple[float, float] = (3.0, 10.0),
) -> float:
    """Natural frequency of the line/riser oscillation from the spectrum of force - trend [Hz].

    Welch periodogram (1 s segments, 8x zero padding) of the detrended force over [t0, t1];
    the peak within ``band`` refined by a parabola. nan when the record is too slow or short, or
    when no peak stands out (at a band edge, or below ``PEAK_TO_MEDIAN`` x the band median).
    """
    from scipy.signal import welch

    fs = 1.0 / float(np.median(np.diff(t)))
    seg = (t >= t0) & (t <= t1)
    if fs < 3.0 * band[1] or seg.sum() < int(fs):
        return math.nan
    x = (force - trend)[seg]
    nper = min(x.size, int(fs))
    f, p = welch(x - x.mean(), fs=fs, nperseg=nper, nfft=8 * nper)
    inb = np.flatnonzero((f >= band[0]) & (f <= band[1]))
    if inb.size < 3:
        return math.nan
    j = int(np.argmax(p[inb]))
    i = int(inb[j])
    edge = 0.5 / (f[1] - f[0])
    if j < edge or j > inb.size - 1 - edge or p[i] < PEAK_TO_MEDIAN * np.median(p[inb]):
        return math.nan  # no resolved oscillation peak inside the band
    la, lb, lc = np.log(p[i - 1 : i + 2])
    den = la - 2 * lb + lc
    shift = 0.5 * (la - lc) / den if den != 0 else 0.0
    return float(f[i] + shift * (f[1] - f[0]))


def line_filter(t: np.ndarray, force: np.ndarray, f_n: float, zeta: float) -> np.ndarray:
    """The load-cell reading of a line spring-damper driven by ``force``, from steady state [N].

    ``H(s) = (2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2)``, ``w = 2 pi f_n``, discretised by the
    bilinear transform at the (uniform) rate of ``t``; the initial state is the steady state
    of the first value (no start-up transient).
    """
    from scipy.signal import bilinear, lfilter, lfilter_zi

    fs = 1.0 / float(t[1] - t[0])
    w = 2.0 * math.pi * f_n
    b, a = bilinear([2.0 * zeta * w, w * w], [1.0, 2.0 * zeta * w, w * w], fs=fs)
    y, _ = lfilter(b, a, force, zi=lfilter_zi(b, a) * force[0])
    return y
