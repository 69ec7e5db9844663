"""The rANS latent coder of FORMAT.md section 3 (reference; the C++ coder matches it byte for byte).

32-bit state, 16-bit renormalisation words, 16-bit probability precision, escape symbol per channel
followed by the raw byte as two uniform 4-bit symbols.
"""

from __future__ import annotations

import bisect

import numpy as np

from .model_file import EntropyTable

PREC = 16
TOTAL = 1 << PREC
RANS_L = 1 << 16
NIBBLE_FREQ = 1 << 12


class RansError(ValueError):
    """A bitstream that section 3 calls corrupt."""


def _cum(table: EntropyTable) -> list[int]:
    cum = [0]
    for f in table.freqs.tolist():
        cum.append(cum[-1] + int(f))
    if cum[-1] != TOTAL or min(table.freqs.tolist()) < 1:
        raise ValueError("entropy table frequencies must be >= 1 and sum to 65536")
    return cum


def symbol_list(latent: np.ndarray, tables: list[EntropyTable]) -> list[tuple[int, int]]:
    """The forward (cum, f) list of an int8 latent [h, w, C] in NHWC raster order."""
    h, w, c = latent.shape
    if c != len(tables):
        raise ValueError(f"latent has {c} channels, {len(tables)} tables given")
    cums = [_cum(t) for t in tables]
    freqs = [t.freqs.tolist() for t in tables]
    out: list[tuple[int, int]] = []
    for v, ch in zip(latent.reshape(-1).tolist(), list(range(c)) * (h * w)):
        t = tables[ch]
        i = v - t.min_value
        if 0 <= i < t.n:
            out.append((cums[ch][i], freqs[ch][i]))
        else:
            out.append((cums[ch][t.n], freqs[ch][t.n]))
            u = v & 0xFF
            out.append(((u >> 4) << 12, NIBBLE_FREQ))
            out.append(((u & 0xF) << 12, NIBBLE_FREQ))
    return out


def encode_symbols(symbols: list[tuple[int, int]]) -> bytes:
    words: list[int] = []
    x = RANS_L
    for cum, f in reversed(symbols):
        x_max = f << 16
        while x >= x_max:
            words.append(x & 0xFFFF)
            x >>= 16
        x = ((x // f) << 16) + (x % f) + cum
    words.append(x & 0xFFFF)
    words.append(x >> 16)
    words.reverse()
    return np.asarray(words, dtype="<u2").tobytes()


def encode(latent: np.ndarray, tables: list[EntropyTable]) -> bytes:
    """int8 latent [h, w, C] → bitstream bytes (even length)."""
    return encode_symbols(symbol_list(np.asarray(latent, dtype=np.int64), tables))


class _WordReader:
    def __init__(self, data: bytes):
        if len(data) % 2 or len(data) < 4:
            raise RansError(f"bitstream of {len(data)} bytes: must be even and at least 4")
        self.words = np.frombuffer(data, dtype="<u2").tolist()
        self.pos = 0

    def read(self) -> int:
        if self.pos >= len(self.words):
            raise RansError("bitstream ends early (read past its end)")
        w = self.words[self.pos]
        self.pos += 1
        return w


def decode(data: bytes, shape: tuple[int, int], tables: list[EntropyTable]) -> np.ndarray:
    """Bitstream → int8 latent [h, w, C]; raises RansError for a corrupt stream."""
    h, w = shape
    c = len(tables)
    cums = [_cum(t) for t in tables]
    freqs = [t.freqs.tolist() for t in tables]
    r = _WordReader(data)
    x = (r.read() << 16) | r.read()

    def step(cum: list[int] | None, fr: list[int] | None) -> int:
        nonlocal x
        slot = x & 0xFFFF
        if cum is None:  # the uniform 4-bit table
            i = slot >> 12
            start, f = i << 12, NIBBLE_FREQ
        else:
            i = bisect.bisect_right(cum, slot) - 1
            start, f = cum[i], fr[i]
        x = f * (x >> 16) + slot - start
        while x < RANS_L:
            x = (x << 16) | r.read()
        return i

    out = np.empty(h * w * c, dtype=np.int64)
    for k in range(h * w * c):
        ch = k % c
        i = step(cums[ch], freqs[ch])
        if i < tables[ch].n:
            out[k] = tables[ch].min_value + i
        else:
            u = (step(None, None) << 4) | step(None, None)
            out[k] = u - 256 if u >= 128 else u
    if r.pos != len(r.words):
        raise RansError(f"{2 * (len(r.words) - r.pos)} bytes left over after the last symbol")
    if x != RANS_L:
        raise RansError("final state is not 2^16 (corrupt stream)")
    return out.reshape(h, w, c).astype(np.int8)


# Indexed coding (codec v2, the scale hyperprior): value i is coded with tables[index[i]] instead of
# the table of its channel. Values and indices are flat and in the same order (the caller's, NHWC
# raster order for a latent); value i's one or three symbols come i-th in the forward list, so the
# state machine, the escape and the byte layout are exactly section 3's. With index[i] = i mod C
# it is the v1 stream of the same values bit for bit.


def symbol_list_indexed(values, indices, tables: list[EntropyTable]) -> list[tuple[int, int]]:
    """The forward (cum, f) list of int8 `values`, value i coded with tables[indices[i]]."""
    vals = np.asarray(values, dtype=np.int64).reshape(-1).tolist()
    idx = np.asarray(indices, dtype=np.int64).reshape(-1).tolist()
    if len(vals) != len(idx):
        raise ValueError(f"{len(vals)} values but {len(idx)} table indices")
    if idx and not 0 <= min(idx) <= max(idx) < len(tables):
        raise ValueError(f"table index outside 0 … {len(tables) - 1}")
    cums = [_cum(t) for t in tables]
    freqs = [t.freqs.tolist() for t in tables]
    out: list[tuple[int, int]] = []
    for v, k in zip(vals, idx):
        if not -128 <= v <= 127:
            raise ValueError(f"value {v} is not int8")
        t = tables[k]
        i = v - t.min_value
        if 0 <= i < t.n:
            out.append((cums[k][i], freqs[k][i]))
        else:
            out.append((cums[k][t.n], freqs[k][t.n]))
            u = v & 0xFF
            out.append(((u >> 4) << 12, NIBBLE_FREQ))
            out.append(((u & 0xF) << 12, NIBBLE_FREQ))
    return out


def encode_indexed(values, indices, tables: list[EntropyTable]) -> bytes:
    """int8 values (any shape, flattened) and their table indices → bitstream bytes (even length)."""
    return encode_symbols(symbol_list_indexed(values, indices, tables))


def decode_indexed(data: bytes, indices, tables: list[EntropyTable]) -> np.ndarray:
    """Bitstream → int8 values [len(indices)], value i decoded with tables[indices[i]]; raises
    RansError for a corrupt stream and ValueError for an index outside the table set."""
    idx = np.asarray(indices, dtype=np.int64).reshape(-1).tolist()
    if idx and not 0 <= min(idx) <= max(idx) < len(tables):
        raise ValueError(f"table index outside 0 … {len(tables) - 1}")
    cums = [_cum(t) for t in tables]
    freqs = [t.freqs.tolist() for t in tables]
    r = _WordReader(data)
    x = (r.read() << 16) | r.read()

    def step(start: int, f: int) -> None:
        nonlocal x
        x = f * (x >> 16) + (x & 0xFFFF) - start
        while x < RANS_L:
            x = (x << 16) | r.read()

    out = np.empty(len(idx), dtype=np.int64)
    for j, k in enumerate(idx):
        t, cum = tables[k], cums[k]
        i = bisect.bisect_right(cum, x & 0xFFFF) - 1
        step(cum[i], freqs[k][i])
        if i < t.n:
            out[j] = t.min_value + i
            continue
        u = 0
        for _ in range(2):
            nib = (x & 0xFFFF) >> 12
            step(nib << 12, NIBBLE_FREQ)
            u = (u << 4) | nib
        out[j] = u - 256 if u >= 128 else u
    if r.pos != len(r.words):
        raise RansError(f"{2 * (len(r.words) - r.pos)} bytes left over after the last symbol")
    if x != RANS_L:
        raise RansError("final state is not 2^16 (corrupt stream)")
    return out.astype(np.int8)
