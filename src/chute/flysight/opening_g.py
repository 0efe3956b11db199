"""Opening g on a basis that does not depend on the IMU's sample rate, and its sampling error.

The basis (``opening_g_basis`` :data:`LOWPASS_BASIS`): the largest value of the **moving mean
of |f| over a fixed window** :data:`LOWPASS_WINDOW` (0.25 s), centred anywhere from the end of
the line-stretch spike window to the end of the opening, computed **exactly on the linear
interpolant of the samples** (:func:`window_mean_max`). The definition names a continuous
function of time, so 13 Hz and 416 Hz logs of one opening estimate the same quantity; a raw
sampled maximum does not (at 13 Hz it under-reads a 0.2-0.6 s wide main peak by where the
samples fall; at 416 Hz it reads line and body vibration).

Why 0.25 s: the window must pass the main peak (0.2-0.6 s wide on real openings, issue 21) and
stop what a 13 Hz log cannot resolve. A 0.25 s box's transfer function is zero at 4 and 8 Hz
and below 0.22 in magnitude above 4 Hz: the 4-8 Hz line oscillation and everything above the
13 Hz log's Nyquist frequency (6.5 Hz) is cut, vibration at 20-30 Hz to below 4 %; the window
holds 3.25 samples of a 13 Hz log, so the interpolant's integral is close to the signal's. A
narrow peak (0.2 s full width at half maximum) keeps about 80 % of its height above the
plateau, a 0.4 s one about 93 %.

The sampling error (:func:`sampling_error`): the model's continuous |f| (the fit's) sampled at
the log's own IMU times shifted by many random phases, with the log's measured free-fall
scatter added as AR(1) noise (:func:`free_fall_noise`), through the estimator, against the same
low-pass of the continuous model; and the raw sampled maximum against the continuous maximum,
the error the old basis (``imu_raw_main_peak``) carried. Seeded (:data:`SEED`): reproducible.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from chute.flysight.signals import moving_mean
from chute.flysight.types import Record

#: The low-pass window [s] (module docstring: why 0.25 s).
LOWPASS_WINDOW = 0.25
#: The opening-g basis with an IMU.
LOWPASS_BASIS = f"imu_lowpass_{LOWPASS_WINDOW:g}s"
#: The basis the raw sampled maximum was reported on before (``opening_g_raw`` now).
RAW_BASIS = "imu_raw_main_peak"
#: Random phases drawn for the sampling error, and the Generator's seed.
N_DRAWS = 200
SEED = 30
#: The free fall whose |f| scatter is the noise: this long before deployment to FREE_FALL_END [s]
#: (the pilot chute is thrown up to 1 s before line stretch), from EXIT_SETTLE after exit. 5 s:
#: a straight line fitted over L seconds removes about 4 tau / L of the variance of motion
#: correlated over tau (the body's, ~0.2 s), 16 % here (over 2 s, 40 %: the sd 1.7x too small
#: on the synthetic validation).
FREE_FALL_START = 6.0
FREE_FALL_END = 1.0
EXIT_SETTLE = 2.0
#: Without such a free fall (a hop and pop), the canopy's flight from this long after the end
#: of the opening [s] (the surge to glide settled).
CANOPY_START = 1.0
#: The model's continuous |f| is evaluated on this grid [s] (its linear interpolant is the truth:
#: an 8 Hz oscillation's interpolant is within 1e-3 of it).
MODEL_STEP = 2e-3
#: The sampling error is drawn within this long of the model's low-pass peak [s].
MC_SPAN = 1.0


def window_mean_max(
    t: np.ndarray, y: np.ndarray, window: float, lo: float, hi: float
) -> tuple[float, float]:
    """Largest moving mean of the linear interpolant of ``(t, y)`` over ``window``, exactly.

    The mean over ``[c - window/2, c + window/2]`` of a piecewise linear function is piecewise
    quadratic in the centre ``c``, with breakpoints where an edge meets a sample time; on each
    piece its slope ``(y(c + window/2) - y(c - window/2)) / window`` is linear in ``c``, so its
    maxima are at breakpoints, at the ends or where that slope crosses zero, all evaluated.

    Parameters
    ----------
    t : ndarray  Increasing sample times [s].
    y : ndarray  Values [any unit, g here].
    window : float  Window length [s].
    lo, hi : float  Range of the window's centre [s] (clipped to where the window lies within
        the samples).

    Returns
    -------
    (float, float)  The largest mean [unit of y] and its centre [s]; (nan, nan) when no window
    fits.
    """
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    h = 0.5 * window
    lo, hi = max(lo, t[0] + h) if t.size else lo, min(hi, t[-1] - h) if t.size else hi
    if t.size < 2 or not hi >= lo:
        return math.nan, math.nan
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))])

    def interp(x):
        return np.interp(x, t, y)

    def integral(x):
        k = np.clip(np.searchsorted(t, x, side="right") - 1, 0, t.size - 2)
        return cum[k] + 0.5 * (x - t[k]) * (y[k] + interp(x))

    edges = np.concatenate([[lo, hi], t - h, t + h])
    b = np.unique(edges[(edges >= lo) & (edges <= hi)])
    slope = interp(b + h) - interp(b - h)
    up, down = slope[:-1], slope[1:]
    cross = (up > 0.0) & (down < 0.0)
    roots = b[:-1][cross] + up[cross] / (up[cross] - down[cross]) * np.diff(b)[cross]
    c = np.concatenate([b, roots])
    m = (integral(c + h) - integral(c - h)) / window
    i = int(np.argmax(m))
    return float(m[i]), float(c[i])


@dataclass(frozen=True)
class Scatter(Record):
    """What the IMU |f| carries that the model has not, as noise for :func:`sampling_error`
    (:func:`free_fall_noise`).

    Attributes
    ----------
    sd_g : float  Standard deviation of the residuals [g] (0: not measured).
    n : int  Samples used.
    source : str  ``"free_fall"`` or ``"canopy_flight"``.
    residuals : ndarray  The residuals [g], at the log's IMU rate (their periodogram is the
        noise's spectrum); not in the JSON.
    """

    sd_g: float
    n: int
    source: str
    residuals: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))


def free_fall_noise(
    t: np.ndarray,
    f: np.ndarray,
    t_deploy: float,
    t_exit: float = -math.inf,
    t_end: float | None = None,
) -> Scatter:
    """The IMU |f| scatter from FREE_FALL_START to FREE_FALL_END s before deployment ``t_deploy``
    and from EXIT_SETTLE s after exit ``t_exit`` [s]: the sensor's noise and the jumper's own
    motion (the residuals about a straight line). Fewer than 8 samples there (a hop and pop)
    and ``t_end`` given: the canopy's steady flight from CANOPY_START to CANOPY_START +
    FREE_FALL_START - FREE_FALL_END s after the end of the opening ``t_end`` instead (``source``
    ``"canopy_flight"``). Fewer than 8 samples still: zero noise (``n`` says how many)."""
    start = max(t_deploy - FREE_FALL_START, t_exit + EXIT_SETTLE)
    sel = (t >= start) & (t <= t_deploy - FREE_FALL_END)
    source = "free_fall"
    if np.count_nonzero(sel) < 8 and t_end is not None:
        a = t_end + CANOPY_START
        sel = (t >= a) & (t <= a + FREE_FALL_START - FREE_FALL_END)
        source = "canopy_flight"
    n = int(np.count_nonzero(sel))
    if n < 8:
        return Scatter(0.0, n, source)
    ts, fs = t[sel], f[sel]
    r = fs - np.polyval(np.polyfit(ts - ts[0], fs, 1), ts - ts[0])
    return Scatter(float(np.std(r, ddof=2)), n, source, r)


#: The line and riser oscillation's band [Hz] (the canopy's drag modulated at 4-8 Hz from line
#: stretch on, as the synthetic generator models real openings).
OSC_BAND = (4.0, 8.0)


def _high_pass(t: np.ndarray, r: np.ndarray) -> np.ndarray:
    """``r`` less its moving mean over the low-pass window: what the low-pass stops [g]."""
    return r - moving_mean(t, r, 0.5 * LOWPASS_WINDOW)


def oscillation_rel(
    t: np.ndarray,
    f: np.ndarray,
    model: np.ndarray,
    lo: float,
    hi: float,
    noise: Scatter,
    seed: int = SEED,
) -> float:
    """Relative amplitude [-] of the line oscillation the model has not, from the IMU |f| less
    the model's (``model`` at the samples ``t``) from ``lo`` to ``hi`` [s]: the part the
    low-pass stops (:func:`_high_pass`; the model's misfit is slower and passes), its mean
    square in excess of the free fall's alike (``noise``), divided by the same mean square of
    ``model`` times a unit sinusoid of the band (frequency and phase drawn, N_DRAWS draws), so
    that the high pass's gain and the aliasing at the log's rate are those of the samples. 0
    with fewer than 8 samples."""
    sel = (t >= lo) & (t <= hi)
    if np.count_nonzero(sel) < 8:
        return 0.0
    ts, ms = t[sel], model[sel]
    hp = _high_pass(ts, f[sel] - ms)
    var_ff = 0.0
    if noise.residuals.size >= 8:
        dt = float(np.median(np.diff(t)))
        var_ff = float(np.mean(_high_pass(np.arange(noise.residuals.size) * dt,
                                          noise.residuals) ** 2))  # fmt: skip
    excess = max(0.0, float(np.mean(hp**2)) - var_ff)
    rng = np.random.default_rng(seed)
    fr = rng.uniform(*OSC_BAND, N_DRAWS)[:, None]
    ph = rng.uniform(0.0, 2.0 * math.pi, N_DRAWS)[:, None]
    unit = ms[None, :] * np.sin(2.0 * math.pi * fr * ts[None, :] + ph)
    h = 0.5 * LOWPASS_WINDOW
    a = np.searchsorted(ts, ts - h, side="left")
    b = np.searchsorted(ts, ts + h, side="right")
    c = np.concatenate([np.zeros((N_DRAWS, 1)), np.cumsum(unit, axis=1)], axis=1)
    unit_hp = unit - (c[:, b] - c[:, a]) / (b - a)
    return math.sqrt(excess / float(np.mean(unit_hp**2)))


def surrogate_noise(scatter: Scatter, n: int, draws: int, rng: np.random.Generator) -> np.ndarray:
    """``draws`` series of ``n`` samples [g] with the residuals' periodogram (Hann-tapered) and
    their standard deviation, random phases: drawn on the residuals' own frequency grid and cut
    to ``n`` (a coarser grid would sample a narrow vibration line off its share of the power),
    on a finer one (interpolated) when ``n`` is the longer."""
    r = scatter.residuals
    if r.size < 8 or scatter.sd_g <= 0.0:
        return np.zeros((draws, n))
    m = max(n, r.size)
    w = np.hanning(r.size)
    p = np.abs(np.fft.rfft((r - r.mean()) * w)) ** 2
    amp = np.sqrt(np.interp(np.fft.rfftfreq(m), np.fft.rfftfreq(r.size), p))
    amp[0] = 0.0
    z = rng.standard_normal((draws, amp.size)) + 1j * rng.standard_normal((draws, amp.size))
    x = np.fft.irfft(amp * z, m, axis=1)[:, :n]
    sd = float(np.std(x))
    return x * (scatter.sd_g / sd) if sd > 0.0 else x


@dataclass(frozen=True)
class SamplingError(Record):
    """Opening g's sampling error at a log's IMU rate, from the model's peak shape
    (:func:`sampling_error`). Errors are estimate minus the continuous value [g].

    Attributes
    ----------
    imu_period_s : float  The log's median IMU period [s].
    n_draws : int  Random phases drawn.
    seed : int  The Generator's seed.
    noise_sd_g : float  The scatter added as noise (:class:`Scatter`) [g].
    noise_source : str  Where it was measured (``"free_fall"``, ``"canopy_flight"``).
    osc_rel : float  The line oscillation's relative amplitude in the draws [-].
    model_lowpass_g : float  The model's continuous |f| through the low-pass, its largest [g].
    bias_g, sd_g : float  The low-pass estimator's mean error and its standard deviation [g].
    sampling_sd_g : float  The same draws' sd without the noise: the sample times' (and the
        oscillation's) part alone [g].
    raw_model_g : float  The model's continuous largest |f| in the same range [g].
    raw_bias_g, raw_sd_g : float  The raw sampled maximum's mean error and sd [g].
    raw_q05_g, raw_q50_g, raw_q95_g : float  Its 5, 50 and 95 % quantiles [g].
    """

    imu_period_s: float
    n_draws: int
    seed: int
    noise_sd_g: float
    noise_source: str
    osc_rel: float
    model_lowpass_g: float
    bias_g: float
    sd_g: float
    sampling_sd_g: float
    raw_model_g: float
    raw_bias_g: float
    raw_sd_g: float
    raw_q05_g: float
    raw_q50_g: float
    raw_q95_g: float


def model_lowpass(
    model_f: Callable[[np.ndarray], np.ndarray], lo: float, hi: float
) -> tuple[float, float, np.ndarray, np.ndarray]:
    """The model's continuous |f| through the low-pass: (largest [g], its centre [s], and the
    MODEL_STEP grid [s] and values [g] it was computed on)."""
    h = 0.5 * LOWPASS_WINDOW
    tf = np.arange(lo - h - 0.2, hi + h + 0.2 + MODEL_STEP, MODEL_STEP)
    ff = np.asarray(model_f(tf), float)
    g, tc = window_mean_max(tf, ff, LOWPASS_WINDOW, lo, hi)
    return g, tc, tf, ff


def window_mean_max_shifted(
    pat: np.ndarray, phases: np.ndarray, y: np.ndarray, lo: float, hi: float
) -> np.ndarray:
    """:func:`window_mean_max` of many series at once: row ``d`` of ``y`` sampled at the times
    ``pat + phases[d]`` [s] (one pattern, shifted), the window's centre within [lo, hi] [s].
    Returns the largest mean of each row [unit of y] (nan where no window fits)."""
    h = 0.5 * LOWPASS_WINDOW
    ph = np.asarray(phases, float)[:, None]
    lo_d = np.maximum(lo, pat[0] + ph + h)
    hi_d = np.minimum(hi, pat[-1] + ph - h)
    base = np.sort(np.concatenate([pat - h, pat + h]))[None, :] + ph
    b = np.concatenate([lo_d, np.clip(base, lo_d, hi_d), hi_d], axis=1)
    dt = np.diff(pat)
    cum = np.concatenate(
        [np.zeros((y.shape[0], 1)), np.cumsum(0.5 * (y[:, 1:] + y[:, :-1]) * dt, axis=1)], axis=1
    )

    def at(x):  # (value, integral from the first sample) of each row's interpolant at x [s]
        u = x - ph
        k = np.clip(np.searchsorted(pat, u, side="right") - 1, 0, pat.size - 2)
        t0 = pat[k]
        y0 = np.take_along_axis(y, k, axis=1)
        y1 = np.take_along_axis(y, k + 1, axis=1)
        v = y0 + np.clip((u - t0) / (pat[k + 1] - t0), 0.0, 1.0) * (y1 - y0)
        return v, np.take_along_axis(cum, k, axis=1) + 0.5 * (u - t0) * (y0 + v)

    slope = at(b + h)[0] - at(b - h)[0]
    up, down = slope[:, :-1], slope[:, 1:]
    cross = (up > 0.0) & (down < 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = b[:, :-1] + np.where(cross, up / (up - down), 0.0) * np.diff(b, axis=1)
    c = np.concatenate([b, r], axis=1)
    m = (at(c + h)[1] - at(c - h)[1]) / LOWPASS_WINDOW
    return np.where((hi_d >= lo_d)[:, 0], np.max(m, axis=1), np.nan)


def _grid_window_max(tf: np.ndarray, fds: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Per row of ``fds`` (values on the uniform grid ``tf`` [s]), the largest LOWPASS_WINDOW
    mean of its linear interpolant over the windows that start at a grid point and are centred
    within [lo, hi] [s]: :func:`window_mean_max` on a grid of centres one step apart (the
    maximum between them differs by below 1e-4 g on a 2 ms grid)."""
    step = float(tf[1] - tf[0])
    n = int(round(LOWPASS_WINDOW / step))
    trap = 0.5 * (fds[:, 1:] + fds[:, :-1]) * step
    c = np.concatenate([np.zeros((fds.shape[0], 1)), np.cumsum(trap, axis=1)], axis=1)
    means = (c[:, n:] - c[:, :-n]) / (n * step)
    centre = tf[: means.shape[1]] + 0.5 * n * step
    ok = (centre >= lo) & (centre <= hi)
    return np.max(means[:, ok], axis=1)


def _no_draws(period: float, seed: int, noise: Scatter, osc_rel: float, g_lp: float):
    """A :class:`SamplingError` without draws (too few samples, or no model peak): nan."""
    nan = math.nan
    return SamplingError(
        imu_period_s=period, n_draws=0, seed=seed, noise_sd_g=noise.sd_g,
        noise_source=noise.source, osc_rel=osc_rel, model_lowpass_g=g_lp, bias_g=nan, sd_g=nan,
        sampling_sd_g=nan, raw_model_g=nan, raw_bias_g=nan, raw_sd_g=nan, raw_q05_g=nan,
        raw_q50_g=nan, raw_q95_g=nan,
    )  # fmt: skip


def sampling_error(
    model_f: Callable[[np.ndarray], np.ndarray],
    t_imu: np.ndarray,
    window: tuple[float, float],
    noise: Scatter,
    *,
    osc_rel: float = 0.0,
    n_draws: int = N_DRAWS,
    seed: int = SEED,
) -> SamplingError:
    """The low-pass estimator's and the raw maximum's sampling error at the log's IMU times.

    Each draw: the continuous signal is the model's |f| times ``1 + osc_rel sin(2 pi f t +
    phi)`` (f uniform over :data:`OSC_BAND`, phi uniform), sampled at the log's IMU times
    shifted by a phase uniform over one median period, with noise of the free fall's spectrum
    added (:func:`surrogate_noise`); the error is the estimator's on the samples minus the
    low-pass of that draw's continuous signal (the raw maximum's: minus its largest value).
    Within MC_SPAN s of the model's low-pass peak (where the estimator's maximum is).

    Parameters
    ----------
    model_f : callable  The model's continuous |f| at UTC times [s] -> [g].
    t_imu : ndarray  The log's IMU sample times [s] (their pattern, jitter included, is shifted).
    window : (float, float)  Range (lo, hi) of the low-pass window's centre and of the raw
        maximum [s].
    noise : Scatter  The noise's spectrum and sd.
    osc_rel : float  The line oscillation's relative amplitude (:func:`oscillation_rel`) [-].
    n_draws : int  Draws.
    seed : int  Seed of the ``numpy.random.Generator``.
    """
    lo, hi = window
    t_imu = np.asarray(t_imu, float)
    period = float(np.median(np.diff(t_imu))) if t_imu.size > 1 else math.nan
    g_lp, tc, _, _ = model_lowpass(model_f, lo, hi)
    nan = math.nan
    if not math.isfinite(g_lp):
        return _no_draws(period, seed, noise, osc_rel, g_lp)
    lo, hi = max(lo, tc - MC_SPAN), min(hi, tc + MC_SPAN)
    _, _, tf, ff = model_lowpass(model_f, lo, hi)
    in_range = (tf >= lo) & (tf <= hi)
    h = 0.5 * LOWPASS_WINDOW
    pat = t_imu[(t_imu >= lo - h - 2.0 * period) & (t_imu <= hi + h + period)]
    if pat.size < 3:
        return _no_draws(period, seed, noise, osc_rel, g_lp)
    rng = np.random.default_rng(seed)
    phases = rng.uniform(0.0, period, n_draws)
    freq = rng.uniform(*OSC_BAND, n_draws)
    phi = rng.uniform(0.0, 2.0 * math.pi, n_draws)
    e = surrogate_noise(noise, pat.size, n_draws, rng)
    fds = ff[None, :] * (1.0 + osc_rel * np.sin(2.0 * math.pi * freq[:, None] * tf[None, :]
                                                 + phi[:, None]))  # fmt: skip
    truths = _grid_window_max(tf, fds, lo, hi)
    y0 = np.empty((n_draws, pat.size))
    for d in range(n_draws):
        y0[d] = np.interp(pat + phases[d], tf, fds[d])
    ys = y0 + e
    err = window_mean_max_shifted(pat, phases, ys, lo, hi) - truths
    clean = window_mean_max_shifted(pat, phases, y0, lo, hi) - truths
    ts = pat[None, :] + phases[:, None]
    sel = (ts >= lo) & (ts <= hi)
    raw_err = np.where(sel, ys, -np.inf).max(axis=1) - np.max(fds[:, in_range], axis=1)
    raw_err[~sel.any(axis=1)] = nan
    ok = np.isfinite(err)
    rq = np.nanquantile(raw_err, [0.05, 0.5, 0.95])
    return SamplingError(
        imu_period_s=period, n_draws=n_draws, seed=seed, noise_sd_g=noise.sd_g,
        noise_source=noise.source, osc_rel=osc_rel, model_lowpass_g=g_lp,
        bias_g=float(np.mean(err[ok])), sd_g=float(np.std(err[ok], ddof=1)),
        sampling_sd_g=float(np.nanstd(clean, ddof=1)),
        raw_model_g=float(np.max(ff[in_range])), raw_bias_g=float(np.nanmean(raw_err)),
        raw_sd_g=float(np.nanstd(raw_err, ddof=1)), raw_q05_g=float(rq[0]),
        raw_q50_g=float(rq[1]), raw_q95_g=float(rq[2]),
    )  # fmt: skip
