"""exp and log for numba loops that must vectorize (SIMD across values).

numba calls the C library's scalar ``exp`` and ``log`` (about 5 ns each), which stops a loop
from vectorizing; NumPy's own are vectorized but work on whole arrays, one operation per pass.
These two are branch-free polynomials with a bit-level range reduction, so a loop that uses
them vectorizes (about 2 ns a value with AVX-512 against 5 ns for the C library's, over 10⁶
values on the 2-core development machine; outside a vectorized loop they are slower than the C
library's, so they are used only in such loops):

- :func:`exp_v`: ``x = k ln 2 + r``, ``|r| <= ln(2)/2`` (Cody-Waite, ln 2 in two parts), the
  Taylor polynomial of ``e^r`` to degree 13 (truncation below 2e-16), times ``2^k`` built from
  its bits. Within 1 ulp of ``numpy.exp``; below ``-708.39`` it flushes to 0 (``numpy.exp``
  returns a subnormal there, smaller than 2.3e-308); above ``709.78``, inf; NaN stays NaN.
- :func:`log_v`: ``x = m 2^e`` with ``m`` in ``[sqrt(1/2), sqrt(2))`` from the bits,
  ``ln m = 2 atanh(s)``, ``s = (m - 1) / (m + 1)``, ``|s| < 0.172``, the odd series to ``s^23``
  (truncation below 1e-19), plus ``e ln 2`` (two parts). Within 2 ulp of ``numpy.log``;
  subnormals are scaled first; 0 gives -inf, negative numbers and NaN give NaN, inf gives inf.

The tests (tests/validation/test_vmath.py) compare both with NumPy over the whole double range.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import types
from numba.extending import intrinsic

_LOG2E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01  # ln 2 to 32 bits: k * _LN2_HI is exact for |k| < 2^21
_LN2_LO = 1.90821492927058770002e-10
_SQRT2 = 1.4142135623730951
_TINY = 2.2250738585072014e-308  # smallest normal double
_EXP_MAX = 709.782712893384  # ln(max double)
_EXP_MIN = -708.3964185322641  # ln(smallest normal double)


def _bitcast(name: str, src, dst):
    """An intrinsic that reinterprets a ``src`` value's bits as a ``dst`` (an LLVM bitcast, no
    memory)."""

    def cast(typingctx, value):
        def codegen(context, builder, signature, args):
            return builder.bitcast(args[0], context.get_value_type(dst))

        return dst(src), codegen

    cast.__name__ = cast.__qualname__ = name
    return intrinsic(cast)


_bits_to_float = _bitcast("_bits_to_float", types.int64, types.float64)
_float_to_bits = _bitcast("_float_to_bits", types.float64, types.int64)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def exp_v(x):
    """e**x (see the module docstring), branch-free."""
    xc = min(max(x, _EXP_MIN), _EXP_MAX)  # also keeps NaN out of the integer conversion
    xc = 0.0 if x != x else xc
    k = math.floor(xc * _LOG2E + 0.5)
    r = (xc - k * _LN2_HI) - k * _LN2_LO
    p = 1.0 / 6227020800.0  # 1/13!
    p = p * r + 1.0 / 479001600.0
    p = p * r + 1.0 / 39916800.0
    p = p * r + 1.0 / 3628800.0
    p = p * r + 1.0 / 362880.0
    p = p * r + 1.0 / 40320.0
    p = p * r + 1.0 / 5040.0
    p = p * r + 1.0 / 720.0
    p = p * r + 1.0 / 120.0
    p = p * r + 1.0 / 24.0
    p = p * r + 1.0 / 6.0
    p = p * r + 0.5
    p = p * r + 1.0
    p = p * r + 1.0
    ki = np.int64(k)
    # 2^k for k in -1022..1024 in two factors, each a normal double
    half = ki >> 1
    y = p * _bits_to_float((half + 1023) << 52) * _bits_to_float((ki - half + 1023) << 52)
    y = math.inf if x > _EXP_MAX else y
    y = 0.0 if x < _EXP_MIN else y
    return math.nan if x != x else y


@numba.njit(cache=True, nogil=True, error_model="numpy")
def log_v(x):
    """Natural logarithm of x (see the module docstring), branch-free."""
    sub = x < _TINY
    xs = x * 18014398509481984.0 if sub else x  # 2^54: subnormals become normal
    b = _float_to_bits(xs)
    e = (b >> 52) - (1023 + 54 if sub else 1023)
    m = _bits_to_float((b & 0x000FFFFFFFFFFFFF) | 0x3FF0000000000000)  # [1, 2)
    big = m > _SQRT2
    m = m * 0.5 if big else m
    fe = float(e + 1 if big else e)
    s = (m - 1.0) / (m + 1.0)
    z = s * s
    q = 1.0 / 23.0
    q = q * z + 1.0 / 21.0
    q = q * z + 1.0 / 19.0
    q = q * z + 1.0 / 17.0
    q = q * z + 1.0 / 15.0
    q = q * z + 1.0 / 13.0
    q = q * z + 1.0 / 11.0
    q = q * z + 1.0 / 9.0
    q = q * z + 1.0 / 7.0
    q = q * z + 1.0 / 5.0
    q = q * z + 1.0 / 3.0
    y = fe * _LN2_HI + (2.0 * s + (2.0 * s * z * q + fe * _LN2_LO))
    y = math.inf if x == math.inf else y
    y = -math.inf if x == 0.0 else y
    return math.nan if not x >= 0.0 else y
