"""Integer arithmetic of FORMAT.md section 1, exactly: SRDHM, RDBPOT, requantize (numpy, int64).

Every function takes and returns int64 arrays holding int32 values; the int64 width only keeps the
intermediate products exact (|a·b| < 2^62), it never widens a result beyond what int32 C++ holds.
"""

from __future__ import annotations

import math

import numpy as np

INT32_MIN = -(1 << 31)
INT32_MAX = (1 << 31) - 1
Q31_MIN = 1 << 30  # multipliers are Q31 in [2^30, 2^31)


def srdhm(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Saturating rounding doubling high multiply: round(a·b / 2^31), ties away from zero."""
    a = np.asarray(a, dtype=np.int64)
    b = np.asarray(b, dtype=np.int64)
    ab = a * b
    nudge = np.where(ab >= 0, np.int64(1 << 30), np.int64(1 - (1 << 30)))
    s = ab + nudge
    # Division by 2^31 truncating toward zero (C++ integer division), not numpy's floor.
    q = np.where(s >= 0, s >> 31, -((-s) >> 31))
    overflow = (a == INT32_MIN) & (b == INT32_MIN)
    return np.where(overflow, np.int64(INT32_MAX), q)


def rdbpot(x: np.ndarray, exponent: np.ndarray | int) -> np.ndarray:
    """Rounding divide by 2^exponent, ties away from zero; exponent in [0, 31]."""
    x = np.asarray(x, dtype=np.int64)
    e = np.asarray(exponent, dtype=np.int64)
    mask = (np.int64(1) << e) - 1
    remainder = x & mask
    threshold = (mask >> 1) + (x < 0).astype(np.int64)
    return (x >> e) + (remainder > threshold).astype(np.int64)


def requantize(x: np.ndarray, multiplier: np.ndarray | int, shift: np.ndarray | int) -> np.ndarray:
    """requantize(x, m, s) = RDBPOT(SRDHM(x, m), -s): x · m · 2^(s-31), rounded."""
    return rdbpot(srdhm(x, multiplier), -np.asarray(shift, dtype=np.int64))


def quantize_multiplier(real: float) -> tuple[int, int]:
    """(multiplier, shift) with multiplier in [2^30, 2^31), shift in [-31, 0], ≈ real in (0, 1).

    Raises ValueError when real is outside what section 1 can encode (m ≥ 1, or m < 2^-32).
    """
    if not math.isfinite(real) or real <= 0.0 or real >= 1.0:
        raise ValueError(f"requantization factor {real!r} is outside (0, 1)")
    mantissa, exponent = math.frexp(real)  # real = mantissa · 2^exponent, mantissa in [0.5, 1)
    q = round(mantissa * (1 << 31))
    if q == (1 << 31):  # the mantissa rounded up to 1.0
        q //= 2
        exponent += 1
    if exponent > 0:
        raise ValueError(f"requantization factor {real!r} rounds to 1 or more")
    if exponent < -31:
        raise ValueError(f"requantization factor {real!r} is below 2^-32")
    return int(q), int(exponent)


def multiplier_to_real(multiplier: int, shift: int) -> float:
    return multiplier * 2.0 ** (shift - 31)
