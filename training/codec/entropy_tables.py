"""Build section 3's per-channel frequency tables from measured latents (deterministic, integer)."""

from __future__ import annotations

import math

import numpy as np

from .model_file import EntropyTable

TOTAL = 1 << 16


def freqs_from_counts(counts: list[int] | np.ndarray) -> np.ndarray:
    """Integer counts (≥ 0, any scale) → uint16 frequencies, each ≥ 1, summing to exactly 65536.

    Each symbol gets 1 plus its floor share of the remaining 65536 − n; the leftover (< n) goes one
    each to the largest fractional parts, ties to the lower index. Pure integer arithmetic, so
    every platform builds the same table.
    """
    counts = [int(c) for c in counts]
    n = len(counts)
    if not 2 <= n <= TOTAL or min(counts) < 0:  # ≥ 2: one value plus the escape; f ≤ 65535
        raise ValueError("need 2..65536 non-negative counts")
    total = sum(counts)
    spare = TOTAL - n
    if total == 0:
        counts = [1] * n
        total = n
    freqs = [1 + c * spare // total for c in counts]
    leftover = TOTAL - sum(freqs)
    order = sorted(range(n), key=lambda i: (-((counts[i] * spare) % total), i))
    for i in order[:leftover]:
        freqs[i] += 1
    assert sum(freqs) == TOTAL and min(freqs) >= 1 and max(freqs) <= 0xFFFF
    return np.asarray(freqs, dtype=np.uint16)


def table_from_values(values: np.ndarray, max_symbols: int = 64, tail: float = 1e-5,
                      escape_weight: float = 1e-5) -> EntropyTable:
    """A table for one channel from its observed int8 values.

    The in-range interval is the smallest one that holds all but a `tail` fraction of the values
    (at most `max_symbols` wide, always holding the mode); values outside it are escapes. Each
    in-range value gets a pseudo-count so unseen values stay codable cheaply.
    """
    v = np.asarray(values, dtype=np.int64).reshape(-1)
    if v.size == 0:
        return EntropyTable(0, freqs_from_counts([1, 0]))
    hist = np.bincount(v + 128, minlength=256)
    cdf = np.cumsum(hist)
    n_total = int(cdf[-1])
    drop = int(tail * n_total)
    lo = int(np.searchsorted(cdf, drop // 2 + 1))  # first bin whose cdf exceeds drop/2
    hi = int(np.searchsorted(cdf, n_total - drop // 2))
    mode = int(np.argmax(hist))
    while hi - lo + 1 > max_symbols:  # shrink from the lighter side, never past the mode
        if (hist[lo] <= hist[hi] and lo < mode) or hi == mode:
            lo += 1
        else:
            hi -= 1
    scale = 1 << 20  # counts × 2^20 keep the pseudo-counts integral
    in_range = hist[lo:hi + 1].astype(np.int64) * scale + max(1, int(scale * 1e-3))
    escapes = int(hist[:lo].sum() + hist[hi + 1:].sum()) * scale
    escapes += max(1, int(escape_weight * n_total * scale))
    counts = np.concatenate([in_range, [escapes]])
    return EntropyTable(lo - 128, freqs_from_counts(counts))


def tables_from_latents(latents: list[np.ndarray], **kw) -> list[EntropyTable]:
    """Latents [h, w, C] (any sizes) → one table per channel."""
    c = latents[0].shape[-1]
    flat = np.concatenate([lt.reshape(-1, c) for lt in latents], axis=0)
    return [table_from_values(flat[:, ch], **kw) for ch in range(c)]


# Codec v2 (hyperprior): one fixed table per Laplace scale, indexed per symbol (rans.encode_indexed).
LAPLACE_TAIL = 2.0 ** -12  # a table's in-range interval leaves at most this mass to its escape
_MASS_SCALE = 1 << 48  # masses → integer counts for freqs_from_counts (float maths only up to here)


def laplace_range(b: float, tail: float = LAPLACE_TAIL) -> int:
    """The half-width R of Laplace(0, b)'s table: the smallest R ≥ 1 whose mass beyond the bins of
    −R … R, exp(−(R + 0.5) / b), is ≤ `tail`, capped at 127 (so the table is −R … R within int8)."""
    if not b > 0:
        raise ValueError(f"Laplace scale must be > 0, got {b}")
    r = max(1, math.ceil(b * math.log(1.0 / tail) - 0.5))
    while r > 1 and math.exp(-(r - 0.5) / b) <= tail:  # ceil may overshoot by rounding
        r -= 1
    return min(r, 127)


def laplace_table(b: float, tail: float = LAPLACE_TAIL) -> EntropyTable:
    """The section 3 table of Laplace(0, b) over integer bins [v − 0.5, v + 0.5] for v = −R … R
    (`laplace_range`); the escape gets the mass outside, exp(−(R + 0.5) / b). The masses are
    rounded to integer counts (× 2^48) and quantised by `freqs_from_counts` (every f ≥ 1), so the
    table is integers once built; build it once offline and ship it, never rebuild it at run time.
    """
    r = laplace_range(b, tail)
    mass = []
    for v in range(-r, r + 1):
        a = abs(v)
        if a == 0:
            m = -math.expm1(-0.5 / b)
        else:  # 0.5·(e^{−(a−0.5)/b} − e^{−(a+0.5)/b}) without cancellation
            m = 0.5 * math.exp(-(a - 0.5) / b) * -math.expm1(-1.0 / b)
        mass.append(m)
    mass.append(math.exp(-(r + 0.5) / b))  # both tails: 2 · 0.5 · e^{−(R+0.5)/b}
    counts = [int(round(m * _MASS_SCALE)) for m in mass]
    return EntropyTable(-r, freqs_from_counts(counts))


def laplace_tables(scales) -> list[EntropyTable]:
    """One `laplace_table` per scale, in order: table k codes the symbols whose scale index is k."""
    return [laplace_table(float(b)) for b in scales]
