"""Golden vectors of the indexed rANS coder (codec v2's scale hyperprior) for the C++ coder.

Writes into tests/data/entropy/indexed/ (deterministic: fixed seed, integer tables):
- tables.bin   the SCALE_LEVELS tables of hyperprior.scale_tables(), table 0 first, each an ENTR
               record of FORMAT.md section 4 (i32 min_c, u32 n_c, u16[n_c + 1] freq, pad to 4);
- values.bin   int8[COUNT] symbols (Laplace(0, b_k) draws clamped to int8, plus forced escapes);
- indices.bin  uint8[COUNT] table index of each symbol (every k in [0, SCALE_LEVELS) occurs);
- stream.bin   rans.encode_indexed(values, indices, tables).

    /usr/bin/python3 -m training.codec.golden_indexed [--out tests/data/entropy/indexed]
"""

from __future__ import annotations

import argparse
import os

import numpy as np

from . import rans
from .bundle import tables_bytes
from .hyperprior import SCALE_LEVELS, scale_table, scale_tables

COUNT = 4096
SEED = 16
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT_OUT = os.path.join(ROOT, "tests", "data", "entropy", "indexed")


def vectors() -> dict[str, bytes]:
    """File name → contents."""
    tables = scale_tables()
    b = scale_table().double().numpy()
    rng = np.random.default_rng(SEED)
    idx = rng.integers(0, SCALE_LEVELS, COUNT)
    idx[:SCALE_LEVELS] = np.arange(SCALE_LEVELS)
    vals = np.clip(np.round(rng.laplace(0.0, b[idx])), -128, 127).astype(np.int64)
    # Escapes on both sides of small and full-width tables, the int8 extremes included.
    forced = [(0, 127), (1, -128), (5, 40), (20, -90), (63, -128), (63, 127), (40, 100), (10, -7)]
    for j, (k, v) in enumerate(forced):
        idx[SCALE_LEVELS + j], vals[SCALE_LEVELS + j] = k, v
    stream = rans.encode_indexed(vals, idx, tables)
    assert np.array_equal(rans.decode_indexed(stream, idx, tables), vals)
    return {
        "tables.bin": tables_bytes(tables),
        "values.bin": vals.astype(np.int8).tobytes(),
        "indices.bin": idx.astype(np.uint8).tobytes(),
        "stream.bin": stream,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=DEFAULT_OUT)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for name, data in vectors().items():
        with open(os.path.join(args.out, name), "wb") as f:
            f.write(data)
        print(f"{name}: {len(data)} bytes")


if __name__ == "__main__":
    main()
