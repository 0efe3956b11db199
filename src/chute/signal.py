"""Signal tools shared by the riser-load, FlySight and human-factors code: a zero-phase
low-pass, a robust noise estimate, and the integrated autocorrelation time of fit residuals
with the standard errors of a least-squares fit it inflates.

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


def inflated_standard_errors(res, n_par: int) -> tuple[np.ndarray, np.ndarray, float]:
    """Standard errors of the ``n_par`` parameters of a ``scipy.optimize.least_squares`` result
    ``res``, in the solver's units of the parameters.

    Returns ``(sd, sd_naive, tau)``: the errors of independent residuals ``sd_naive`` (from
    ``s^2 (J^T J)^-1``; nan when the Jacobian is singular), those inflated by the square root of
    the residuals' integrated autocorrelation time, ``sd``, and ``tau`` [samples].
    """
    r = res.fun
    s2 = float(r @ r) / max(r.size - n_par, 1)
    tau = integrated_autocorrelation_time(r)
    try:
        cov = np.linalg.inv(res.jac.T @ res.jac) * s2
    except np.linalg.LinAlgError:
        cov = np.full((n_par, n_par), np.nan)
    sd_naive = np.sqrt(np.abs(np.diag(cov)))
    return sd_naive * math.sqrt(tau), sd_naive, tau


def lowpass(t: np.ndarray, y: np.ndarray, cutoff: float) -> np.ndarray:
    """Zero-phase 2nd-order Butterworth low-pass at ``cutoff`` [Hz] (sosfiltfilt).

    Uses the median sample rate; returns ``y`` unchanged when the cutoff is above 0.4 x Nyquist.
    """
    fs = 1.0 / float(np.median(np.diff(t)))
    if cutoff >= 0.4 * 0.5 * fs:
        return np.asarray(y, dtype=float).copy()
    return _sosfiltfilt(_butter2(cutoff, fs), y, padlen=min(y.size - 1, int(3 * fs / cutoff)))


def _butter2(cutoff: float, fs: float) -> np.ndarray:
    """``scipy.signal.butter(2, cutoff, fs=fs, output="sos")``: the same steps (analog
    prototype, pre-warped low-pass, bilinear transform, DC gain) without importing scipy.signal.
    Returns ``[b0, b1, b2, 1, a1, a2]``."""
    wn = 2.0 * cutoff / fs
    p = -np.exp(1j * np.pi * np.arange(-1, 2, 2) / 4.0)  # buttap(2)
    warped = 4.0 * math.tan(math.pi * wn / 2.0)  # 2 fs tan(pi wn / fs) with fs = 2
    p = warped * p
    k = warped**2
    pz = (4.0 + p) / (4.0 - p)
    k = k * np.real(1.0 / np.prod(4.0 - p))
    b = k * np.array([1.0, 2.0, 1.0])
    a = np.real(np.poly(pz))
    return np.concatenate([b, a])


#: Longest trace filtered by the plain-Python section below; longer ones go to scipy.signal,
#: whose import (about a second) is then small beside the work.
_PY_FILTER_MAX = 50_000


def _sosfiltfilt(sos: np.ndarray, x: np.ndarray, padlen: int) -> np.ndarray:
    """``scipy.signal.sosfiltfilt`` of one section with odd padding of ``padlen`` samples.

    Short traces (the FlySight and model traces of the human-factors metrics) are filtered
    here, by the same direct-form-II-transposed arithmetic in the same order as scipy's
    ``sosfilt`` (identical results), so that a command that filters one short trace does not
    import scipy.signal; long records are handed to scipy.signal.
    """
    x = np.asarray(x, dtype=float)
    if x.size > _PY_FILTER_MAX:
        from scipy.signal import sosfiltfilt

        return sosfiltfilt(np.asarray(sos, float)[None, :], x, padlen=padlen)
    if x.size <= padlen:
        raise ValueError(
            f"The length of the input vector x must be greater than padlen, which is {padlen}."
        )
    b0, b1, b2, _, a1, a2 = (float(c) for c in sos)
    if padlen > 0:
        ext = np.concatenate([2 * x[0] - x[padlen:0:-1], x, 2 * x[-1] - x[-2 : -(padlen + 2) : -1]])
    else:
        ext = x
    # lfilter_zi: zi = (I - companion(a).T)^-1 (b[1:] - a[1:] b0)
    zi = np.linalg.solve(
        np.array([[1.0 + a1, -1.0], [a2, 1.0]]), np.array([b1 - a1 * b0, b2 - a2 * b0])
    )

    def section(u: list, z0: float, z1: float) -> list:
        out = []
        for xi in u:
            yi = b0 * xi + z0
            z0 = b1 * xi - a1 * yi + z1
            z1 = b2 * xi - a2 * yi
            out.append(yi)
        return out

    e = ext.tolist()
    y = section(e, float(zi[0] * ext[0]), float(zi[1] * ext[0]))
    y = section(y[::-1], float(zi[0] * y[-1]), float(zi[1] * y[-1]))[::-1]
    y = np.asarray(y)
    return y[padlen:-padlen] if padlen > 0 else y


def noise_sigma(y: np.ndarray) -> float:
    """Robust sensor-noise estimate [units of y]: MAD of first differences / (0.6745 sqrt 2)."""
    d = np.diff(y)
    return float(np.median(np.abs(d - np.median(d))) / (0.6745 * math.sqrt(2.0)))
