"""The IMU's part of FlySight opening detection: onset and decay of the opening, peak, clock lag.

:func:`imu_onset` refines the deployment from the step of |f| at line stretch and
:func:`imu_decay` the end of the opening from the decay of the smoothed |f| (both used by
:func:`chute.flysight.detect.detect_opening`); :func:`imu_peak_g` is the raw sensor peak of a
detected opening and :func:`imu_gnss_lag` the lag of the IMU behind the GNSS over it.
:func:`imu_snatch` finds line stretch of a short delay among the spikes between exit and the
main rise (:func:`imu_main_rise`).
"""

from __future__ import annotations

import math

import numpy as np

from chute.errors import InputError
from chute.flysight.signals import gnss_specific_force_g, moving_mean, quality_filter
from chute.flysight.types import HALF_WIDTH, DetectionSettings, Opening
from chute.io.flysight_records import GnssTrack, ImuRecord


def imu_decay(imu: ImuRecord, t0: float, t1: float, half_width: float) -> float:
    """First time after the IMU's main peak in [t0, t1] that the smoothed |f| has decayed to
    1 g + 30 % of the peak's excess [s] (t0 when the IMU has no samples there)."""
    sel = (imu.t >= t0) & (imu.t <= t1)
    if np.count_nonzero(sel) < 3:
        return t0
    ts = imu.t[sel]
    fs = moving_mean(ts, imu.specific_force_g[sel], half_width)
    j = int(np.argmax(fs))
    level = 1.0 + 0.3 * (fs[j] - 1.0)
    below = np.flatnonzero(fs[j:] <= level)
    return float(ts[j + below[0]]) if below.size else float(ts[-1])


def imu_peak_g(imu: ImuRecord, opening: Opening) -> float:
    """Raw sensor peak: max |f| over [t_deploy - 0.5 s, t_end] [g] (no smoothing, 1 g included)."""
    sel = (imu.t >= opening.t_deploy - 0.5) & (imu.t <= opening.t_end)
    if not np.any(sel):
        raise InputError("sensor", "the IMU has no samples inside the opening window")
    return float(np.max(imu.specific_force_g[sel]))


def imu_gnss_lag(
    track: GnssTrack,
    imu: ImuRecord,
    opening: Opening,
    half_width: float = HALF_WIDTH,
    max_lag: float = 1.0,
    min_corr: float = 0.5,
) -> float:
    """Lag of the IMU specific force behind the GNSS one over the opening [s], or nan.

    Both sides are the same physical quantity, ``|f|`` in g (the GNSS one from ``|dV/dt - g|``,
    the IMU one averaged over the same +/- half_width); the lag maximises their correlation over
    ``[t_deploy - 3 s, t_end + 3 s]``, refined by a parabola. nan ("not determined") when the
    maximum is on the search limit or the correlation there is below ``min_corr``.
    """
    track, _ = quality_filter(track)
    t = track.t
    sel = (t >= opening.t_deploy - 3.0) & (t <= opening.t_end + 3.0)
    if np.count_nonzero(sel) < 10:
        return math.nan
    f_gnss = gnss_specific_force_g(track, half_width)[sel]
    f_imu = moving_mean(imu.t, imu.specific_force_g, half_width)
    lags = np.arange(-max_lag, max_lag + 1e-9, 0.01)
    # every lag at once: row j is the IMU |f| at the GNSS times + lags[j]; Pearson's r per row
    g = f_gnss - f_gnss.mean()
    m = np.interp((t[sel][None, :] + lags[:, None]).ravel(), imu.t, f_imu).reshape(lags.size, -1)
    m = m - m.mean(axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        cc = (m @ g) / np.sqrt(np.sum(m * m, axis=1) * np.dot(g, g))
    if not np.any(np.isfinite(cc)):
        return math.nan
    i = int(np.nanargmax(cc))
    if i == 0 or i == lags.size - 1 or cc[i] < min_corr:
        return math.nan
    den = cc[i - 1] - 2 * cc[i] + cc[i + 1]
    shift = 0.5 * (cc[i - 1] - cc[i + 1]) / den if den != 0 else 0.0
    return float(lags[i] + shift * 0.01)


def imu_onset(
    imu: ImuRecord,
    t,
    s,
    ratio: float,
    t_gnss: float,
    t_from: float,
    *,
    cfg: DetectionSettings,
    t_to: float | None = None,
    earliest: float | None = None,
) -> float:
    """Refine the deployment with the IMU: the largest rise of |f| near the GNSS estimate [s].

    Line stretch is where the canopy's drag appears on the jumper: |f| steps up (and the snatch
    spike sits on the step); the GNSS velocity, filtered by the receiver, blurs that over a few
    tenths of a second. The rise of a sample is the mean |f| of it and the next two samples minus
    the mean of the three before (about 0.23 s each at 13 Hz). The pilot chute and the bag lift
    before line stretch jerk the jumper too, but by less. Searched from ``t_from`` (up to 2.5 s
    before the GNSS estimate, never before exit) to 0.8 s after it (or ``t_to``); the rise must
    exceed the jumper's own drag by ``deploy_rel`` (and ``deploy_g``), else ``t_gnss`` is kept.
    With ``earliest``, the earliest rise of at least that fraction of the largest is taken.
    """
    sel = np.flatnonzero((imu.t >= t_from - 0.3) & (imu.t <= t_gnss + 1.1))
    if sel.size < 8:
        return t_gnss
    ti = imu.t[sel]
    fi = imu.specific_force_g[sel]
    c = np.concatenate([[0.0], np.cumsum(fi)])
    idx = np.arange(3, fi.size - 2)
    rise = (c[idx + 3] - c[idx]) / 3.0 - (c[idx] - c[idx - 3]) / 3.0
    ok = (ti[idx] >= t_from) & (ti[idx] <= (t_gnss + 0.8 if t_to is None else t_to))
    base = ratio * np.interp(ti[idx], t, s) ** 2
    need = np.maximum(base * cfg.deploy_rel, cfg.deploy_g)
    score = np.where(ok & (rise > need), rise, -np.inf)
    k = int(np.argmax(score))
    if not np.isfinite(score[k]):
        return t_gnss
    if earliest is not None:
        # the earliest rise of at least this fraction of the largest: line stretch, before the
        # (often larger) rise of slider descent
        k = int(np.flatnonzero(score >= earliest * score[k])[0])
    i = idx[k]
    return float(0.5 * (ti[i - 1] + ti[i]))


#: Spikes of at least this fraction of the largest are line-stretch candidates; the last is
#: taken (the pilot-chute and bag jerks come before the snatch) [-].
SNATCH_FRACTION = 0.5
#: The main rise is read on |f| averaged over +/- this [s]: the snatch spike (1-3 samples at
#: 13 Hz) averages out, the main peak (0.5-1 s wide) does not.
MAIN_RISE_HALF_WIDTH = 0.4


def imu_main_rise(imu: ImuRecord, t_from: float, t_to: float) -> float:
    """Start of the opening's main rise [s]: the first time after ``t_from`` that the IMU |f|
    (mean over +/- MAIN_RISE_HALF_WIDTH) is half way from 1 g to its largest value in
    [t_from, t_to] (``t_to`` when the IMU has too few samples there)."""
    sel = (imu.t >= t_from) & (imu.t <= t_to)
    if np.count_nonzero(sel) < 3:
        return t_to
    ti = imu.t[sel]
    fs = moving_mean(ti, imu.specific_force_g[sel], MAIN_RISE_HALF_WIDTH)
    half = 1.0 + 0.5 * (float(np.max(fs)) - 1.0)
    return float(ti[np.flatnonzero(fs >= half)[0]])


def imu_snatch(
    imu: ImuRecord, t_from: float, t_to: float, *, cfg: DetectionSettings
) -> float | None:
    """Line stretch of a jump without a steady fall: the snatch spike of the IMU |f| [s], or None.

    Between exit and the main rise the IMU sees spikes of three kinds: the pilot-chute and bag
    jerks, the snatch at line stretch, and the line oscillation and slider's bumps of the
    opening. A spike is a local maximum of |f| standing ``deploy_g`` above both the median of
    the 0.7 s before it (from 0.8 s to 0.1 s before) and that of the 0.25 s after it (from
    0.1 s to 0.35 s after): a step onto the main rise is not a spike. Among the spikes of at
    least SNATCH_FRACTION of the largest, the last one is the snatch: the pilot chute's jerks
    and an exit blip precede it, and ``t_to`` is the start of the main rise (or just after:
    after a short early pressurization the snatch itself starts it). Searched over
    [``t_from``, ``t_to``] [s]; the result is half a sample before the spike's first sample
    half way up from the level before it (a snatch can last 2-3 samples). None when there is
    no spike.
    """
    ti, fi = imu.t, imu.specific_force_g
    cand = np.flatnonzero((ti >= t_from) & (ti <= t_to))
    cand = cand[(cand > 0) & (cand < ti.size - 1)]
    best: list[tuple[int, float, float]] = []
    for k in cand:
        if fi[k] < fi[k - 1] or fi[k] < fi[k + 1]:
            continue
        tk = ti[k]
        before = fi[(ti >= tk - 0.8) & (ti <= tk - 0.1)]
        after = fi[(ti >= tk + 0.1) & (ti <= tk + 0.35)]
        if before.size < 2 or after.size < 2:
            continue
        b = float(np.median(before))
        spike = float(fi[k]) - max(b, float(np.median(after)))
        if spike >= cfg.deploy_g:
            best.append((int(k), spike, b))
    if not best:
        return None
    top = max(sp for _, sp, _ in best)
    k, _, b = [c for c in best if c[1] >= SNATCH_FRACTION * top][-1]
    # a snatch longer than the sample period: it starts at its first sample half way up
    half = 0.5 * (b + float(fi[k]))
    while k > 1 and fi[k - 1] >= half:
        k -= 1
    return float(0.5 * (ti[k - 1] + ti[k]))
