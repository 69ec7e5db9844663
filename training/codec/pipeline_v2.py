"""Codec v2's full path as it runs in use (FORMAT.md section 5): the bundle's int8 encoder → y,
h_a → ẑ, h_s → v → scale index k (all integer, int_reference), ẑ and y coded with rANS (ẑ per
channel with h_a's tables, y indexed by k with the bundle's scale tables), and the 8-byte header:

    0  u8   stream_version (2)
    1  u8[3] reserved (0)
    4  u32  z_bytes (even, ≥ 4, ≤ len(data) − 12)
    8  ẑ stream (z_bytes), then the y stream (even, ≥ 4) to the end of data

`encode` is what the edge firmware sends as FRAME LATENT `data`; `decode_symbols` is the server's
side up to the symbols and refuses (StreamError, a ValueError naming the field) every stream
section 5 refuses.
"""

from __future__ import annotations

import struct

import numpy as np

from . import int_reference, pipeline, rans
from .bundle import Bundle
from .model_file import AddOp, ConvOp, DepthToSpaceOp, ModelFile

STREAM_VERSION = 2
HEADER = struct.Struct("<B3sI")


class StreamError(ValueError):
    """A v2 latent stream that section 5 refuses; the message names the field."""


def scale_index(v: np.ndarray) -> np.ndarray:
    """k = (v + 128) >> 2 of h_s's int8 codes (hyperprior.scale_index), in [0, 64)."""
    return (v.astype(np.int32) + 128) >> 2


def output_hw(model: ModelFile, h: int, w: int) -> tuple[int, int]:
    """The last op's output height and width for an input of h × w (FORMAT.md section 4's shape
    propagation: CONV's out_h/out_w, ADD keeps the shape, D2S multiplies by its block)."""
    hw = {0: (h, w)}
    for op in model.ops:
        if isinstance(op, ConvOp):
            ih, iw = hw[op.in_tensor]
            oh = (ih + op.pad_top + op.pad_bottom - op.k_h) // op.stride_h + 1
            ow = (iw + op.pad_left + op.pad_right - op.k_w) // op.stride_w + 1
            if oh < 1 or ow < 1:
                raise ValueError(f"input {h}x{w} leaves an empty tensor {op.out_tensor}")
            hw[op.out_tensor] = (oh, ow)
        elif isinstance(op, DepthToSpaceOp):
            ih, iw = hw[op.in_tensor]
            hw[op.out_tensor] = (ih * op.block, iw * op.block)
        else:
            assert isinstance(op, AddOp)
            hw[op.out_tensor] = hw[op.in1_tensor]
    return hw[model.ops[-1].out_tensor]


def hyper_path(b: Bundle, z: np.ndarray, latent_hw: tuple[int, int]) -> np.ndarray:
    """ẑ [hz, wz, Z] → the scale index k [h, w, C] of every element of y (h_s with its crop)."""
    v = int_reference.run_graph(b.hyper_decoder, z, crop_last_input=tuple(latent_hw))
    return scale_index(v)


def encode(b: Bundle, rgb: np.ndarray) -> tuple[bytes, tuple[int, int]]:
    """uint8 RGB → (the whole v2 FRAME data, latent h×w) exactly as the edge firmware sends them."""
    y = int_reference.run_encoder(b.encoder, rgb)
    z = int_reference.run_graph(b.hyper_encoder, y)
    k = hyper_path(b, z, y.shape[:2])
    z_stream = rans.encode(z, b.hyper_encoder.tables)
    y_stream = rans.encode_indexed(y.reshape(-1), k.reshape(-1), b.scale_tables)
    return HEADER.pack(STREAM_VERSION, bytes(3), len(z_stream)) + z_stream + y_stream, y.shape[:2]


def decode_symbols(b: Bundle, data: bytes, latent_hw: tuple[int, int]) -> np.ndarray:
    """v2 FRAME data → int8 y [h, w, C]; raises StreamError naming the field for a bad stream."""
    data = bytes(data)
    h, w = (int(s) for s in latent_hw)
    if h < 1 or w < 1:
        raise StreamError(f"latent_hw: {h}x{w} is empty")
    if len(data) < HEADER.size:
        raise StreamError(f"data: {len(data)} bytes is shorter than the {HEADER.size}-byte header")
    version, reserved, z_bytes = HEADER.unpack_from(data)
    if version != STREAM_VERSION:
        raise StreamError(f"stream_version: {version} != {STREAM_VERSION}")
    if reserved != bytes(3):
        raise StreamError("reserved: not 0")
    if z_bytes % 2 or z_bytes < 4 or z_bytes > len(data) - 12:
        raise StreamError(f"z_bytes: {z_bytes} must be even, ≥ 4 and ≤ {len(data) - 12} "
                          f"(data length {len(data)} − 12)")
    hz, wz = output_hw(b.hyper_encoder, h, w)
    try:
        z = rans.decode(data[8:8 + z_bytes], (hz, wz), b.hyper_encoder.tables)
    except rans.RansError as e:
        raise StreamError(f"z stream: {e}") from e
    k = hyper_path(b, z, (h, w))
    try:
        y = rans.decode_indexed(data[8 + z_bytes:], k.reshape(-1), b.scale_tables)
    except rans.RansError as e:
        raise StreamError(f"y stream: {e}") from e
    return y.reshape(h, w, b.latent_channels)


def decode(b: Bundle, decoder, data: bytes, latent_hw: tuple[int, int],
           out_hw: tuple[int, int]) -> np.ndarray:
    """v2 FRAME data → uint8 RGB of out_hw, with a decoder taking FORMAT.md section 2's I/O."""
    return pipeline.reconstruct(decoder, decode_symbols(b, data, latent_hw), out_hw)
