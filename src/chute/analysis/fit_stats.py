"""Residual statistics of the least-squares fits: the integrated autocorrelation time.

Residuals sampled at 1000 Hz (riser loads) or 13 Hz (FlySight IMU) are strongly correlated, so
the naive standard error of a fitted parameter is too small by ``sqrt(tau_int)``; the fits of
:mod:`chute.analysis.fit`, :mod:`chute.analysis.fit_sequence` and
:mod:`chute.analysis.flysight_fit` inflate it by this factor.
"""

from __future__ import annotations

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
