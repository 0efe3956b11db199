"""Signal tools shared by the riser-load, FlySight and human-factors code: a zero-phase
low-pass, a robust noise estimate, and the integrated autocorrelation time of fit residuals.

Residuals sampled at 1000 Hz (riser loads) or 13 Hz (FlySight IMU) are strongly correlated, so
the naive standard error of a fitted parameter is too small by ``sqrt(tau_int)``; the fits of
:mod:`chute.riser.fit`, :mod:`chute.riser.fit_sequence` and
:mod:`chute.flysight.fit` inflate it by this factor.
"""

from __future__ import annotations

import math

import numpy as np


def integrated_autocorrelation_time(r: np.ndarray) -> float:
    """``tau_int = 1 + 2 sum_k rho_k`` over the initial positive sequence of lags [samples]."""
    r = np.asarray(r, dtype=float) - np.mean(r)
    n = r.size
    if n < 4 or not np.any(r):
        return 1.0
    f = np.fft.rfft(r, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n]
    acf /= acf[0]
    neg = np.flatnonzero(acf[1:] <= 0.0)
    last = int(neg[0]) if neg.size else n - 1
    return float(max(1.0, 1.0 + 2.0 * acf[1 : last + 1].sum()))


def lowpass(t: np.ndarray, y: np.ndarray, cutoff: float) -> np.ndarray:
    """Zero-phase 2nd-order Butterworth low-pass at ``cutoff`` [Hz] (sosfiltfilt).

    Uses the median sample rate; returns ``y`` unchanged when the cutoff is above 0.4 x Nyquist.
    """
    from scipy.signal import butter, sosfiltfilt

    fs = 1.0 / float(np.median(np.diff(t)))
    if cutoff >= 0.4 * 0.5 * fs:
        return np.asarray(y, dtype=float).copy()
    sos = butter(2, cutoff, btype="low", fs=fs, output="sos")
    return sosfiltfilt(sos, y, padlen=min(y.size - 1, int(3 * fs / cutoff)))


def noise_sigma(y: np.ndarray) -> float:
    """Robust sensor-noise estimate [units of y]: MAD of first differences / (0.6745 sqrt 2)."""
    d = np.diff(y)
    return float(np.median(np.abs(d - np.median(d))) / (0.6745 * math.sqrt(2.0)))
