"""chute.signal.lowpass without scipy.signal: the same coefficients and output as
``scipy.signal.butter(2, ..., output="sos")`` + ``sosfiltfilt`` (padlen as lowpass sets it)."""

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

from chute.signal import _butter2, _sosfiltfilt, lowpass


@pytest.mark.parametrize(("fs", "fc"), [(13.0, 2.0), (1000.0, 10.0), (5.0, 0.9), (100.0, 19.9)])
def test_lowpass_equals_scipy_signal(fs, fc):
    rng = np.random.default_rng(int(fs))
    ref = butter(2, fc, btype="low", fs=fs, output="sos")
    np.testing.assert_allclose(_butter2(fc, fs), ref[0], rtol=1e-13, atol=1e-16)
    for n in (3, 5, 50, 4000, 60_000):
        x = np.cumsum(rng.normal(size=n))
        pad = min(n - 1, int(3 * fs / fc))
        np.testing.assert_allclose(
            _sosfiltfilt(_butter2(fc, fs), x, pad), sosfiltfilt(ref, x, padlen=pad), rtol=1e-12,
            atol=1e-12 * np.abs(x).max(),
        )  # fmt: skip
    t = np.arange(200) / fs
    y = np.sin(2 * np.pi * 0.1 * t) + rng.normal(0, 0.1, t.size)
    pad = min(y.size - 1, int(3 * fs / fc))
    want = sosfiltfilt(ref, y, padlen=pad) if fc < 0.2 * fs else y
    np.testing.assert_allclose(lowpass(t, y, fc), want, rtol=1e-12, atol=1e-12)
