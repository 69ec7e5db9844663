"""Writes the model-loader fuzzer's seeds: the shipped models shrunk to a few channels.

The full models are 266 KB; every fuzz input that size costs a SHA-256 + CRC over it (twice when
resealed), a weight repack and a frame through 64-wide layers — about 17 ms under ASan, so a 60 s
run reached only ~3 500 inputs. Shrinking keeps everything the loader checks (same op list, kernel
sizes, strides, paddings, activations, the trained multipliers/shifts/zero points, the real entropy
tables of the kept latent channels) and cuts the file to a few KB.

Run from the repository root with Debian's python3:
  /usr/bin/python3 tests/fuzz/edge_fw/make_seed_models.py
"""

from __future__ import annotations

import copy
import os
import sys

sys.path.insert(0, os.getcwd())

from training.codec.model_file import (ACT_LEAKY_RELU, ConvOp, read_model,  # noqa: E402
                                       write_model)

SEEDS = "tests/data/fuzz_model_loader"
SOURCES = {  # source model → shrunk seed name
    "models/golden/random_model.egm": "random_model_c8.egm",
    "models/codec/encoder_0.egm": "shipped_encoder_c8.egm",
}
HIDDEN = 8
LATENT = 4


def shrink(data: bytes) -> bytes:
    m = copy.deepcopy(read_model(data))
    latent_tensor = m.ops[-1].out_tensor
    keep = [LATENT if i == latent_tensor else min(t.channels, HIDDEN) for i, t in enumerate(m.tensors)]
    for i, t in enumerate(m.tensors):
        t.channels = keep[i]
    for op in m.ops:
        if not isinstance(op, ConvOp):
            continue
        co, ci = keep[op.out_tensor], keep[op.in_tensor]
        op.in_ch, op.out_ch = ci, co
        op.weights = op.weights[:co, :, :, :ci].copy()
        op.bias, op.multiplier, op.shift = op.bias[:co], op.multiplier[:co], op.shift[:co]
        if op.activation == ACT_LEAKY_RELU:
            op.neg_multiplier, op.neg_shift = op.neg_multiplier[:co], op.neg_shift[:co]
    m.tables = m.tables[:LATENT]
    return write_model(m)


def main() -> int:
    for src, name in SOURCES.items():
        if not os.path.exists(src):
            print(f"skip {src}: not found", file=sys.stderr)
            continue
        out = shrink(open(src, "rb").read())
        with open(os.path.join(SEEDS, name), "wb") as f:
            f.write(out)
        print(f"{name}: {len(out)} bytes from {src}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
