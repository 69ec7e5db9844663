"""Writer and reference reader of the edge model file (FORMAT.md section 4, versions 1 and 2).

`read_model` refuses every file section 4 refuses, raising ModelFormatError that names the field.
"""

from __future__ import annotations

import hashlib
import math
import struct
from dataclasses import dataclass, field

import numpy as np

from ..common.crc32c import crc32c

MAGIC = b"EGMODEL\x00"
FORMAT_VERSION = 1
FORMAT_VERSION_2 = 2  # version 1 plus input_kind 1 (an int8 tensor input) and the D2S op
INPUT_RGB = 0
INPUT_INT8 = 1
MAX_BLOCK = 8
HEADER_SIZE = 48
MAX_TOTAL_SIZE = 16 * 1024 * 1024
MAX_OPS = 64
MAX_TENSORS = 256
MAX_CHANNELS = 1024
MAX_KERNEL = 16
MAX_TAPS = 65536

ACT_NONE = 0
ACT_RELU = 1
ACT_LEAKY_RELU = 2

TAG_TENSORS = b"TNSR"
TAG_CONV = b"CONV"
TAG_ADD = b"ADD "
TAG_D2S = b"D2S "
TAG_ENTROPY = b"ENTR"

_HEADER = struct.Struct("<8sIIII8sHHHHBBHHH")
_SECTION = struct.Struct("<4sI")
_TENSOR = struct.Struct("<IifI")
_CONV_FIXED = struct.Struct("<II4B4BHHB3siifI")
_ADD = struct.Struct("<IIIB3siif8i")
_D2S = struct.Struct("<IIB3s")
assert _HEADER.size == HEADER_SIZE and _CONV_FIXED.size == 40 and _ADD.size == 60
assert _D2S.size == 12


class ModelFormatError(ValueError):
    """A model file that section 4 refuses; the message names the offending field."""


@dataclass
class TensorInfo:
    channels: int
    zero_point: int
    scale: float


@dataclass
class ConvOp:
    in_tensor: int
    out_tensor: int
    k_h: int
    k_w: int
    stride_h: int
    stride_w: int
    pad_top: int
    pad_bottom: int
    pad_left: int
    pad_right: int
    in_ch: int
    out_ch: int
    activation: int
    act_min: int
    act_max: int
    leaky_alpha: float
    weights: np.ndarray  # int8 [out_ch, k_h, k_w, in_ch]
    bias: np.ndarray  # int32 [out_ch]
    multiplier: np.ndarray  # int32 [out_ch]
    shift: np.ndarray  # int32 [out_ch]
    neg_multiplier: np.ndarray | None = None  # LEAKY_RELU only
    neg_shift: np.ndarray | None = None


@dataclass
class AddOp:
    in1_tensor: int
    in2_tensor: int
    out_tensor: int
    activation: int
    act_min: int
    act_max: int
    leaky_alpha: float
    m1: int
    s1: int
    m2: int
    s2: int
    m_out: int
    s_out: int
    neg_m_out: int = 0
    neg_s_out: int = 0


@dataclass
class DepthToSpaceOp:
    """DEPTH_TO_SPACE (FORMAT.md section 1; version 2): [H, W, C·b²] → [H·b, W·b, C]."""

    in_tensor: int
    out_tensor: int
    block: int


@dataclass
class EntropyTable:
    """Section 3: values min_c … min_c + n_c − 1 and the escape (the last frequency)."""

    min_value: int
    freqs: np.ndarray  # uint16 [n_c + 1], ≥ 1 each, sum 65536

    @property
    def n(self) -> int:
        return int(len(self.freqs)) - 1


@dataclass
class ModelFile:
    nominal_h: int
    nominal_w: int
    in_channels: int
    downsample: int
    pad_rule: int
    tensors: list[TensorInfo]
    ops: list[ConvOp | AddOp | DepthToSpaceOp]
    tables: list[EntropyTable]
    model_id: bytes = field(default=b"")  # filled by read_model / write_model
    input_kind: int = INPUT_RGB  # INPUT_INT8: tensor 0 is an int8 tensor taken as is (version 2)

    @property
    def format_version(self) -> int:
        """2 exactly when the file needs it (an int8 input or a D2S op), else 1."""
        v2 = self.input_kind != INPUT_RGB or any(isinstance(op, DepthToSpaceOp) for op in self.ops)
        return FORMAT_VERSION_2 if v2 else FORMAT_VERSION

    @property
    def latent_channels(self) -> int:
        return self.tensors[self.ops[-1].out_tensor].channels

    @property
    def delta(self) -> float:
        return self.tensors[self.ops[-1].out_tensor].scale


def _pad4(n: int) -> int:
    return (n + 3) & ~3


def _section(tag: bytes, payload: bytes) -> bytes:
    assert len(payload) % 4 == 0
    return _SECTION.pack(tag, len(payload)) + payload


def _i32_array(a: np.ndarray) -> bytes:
    return np.asarray(a, dtype="<i4").tobytes()


def _f32(x: float) -> float:
    return struct.unpack("<f", struct.pack("<f", x))[0]


def write_model(model: ModelFile, validate: bool = True) -> bytes:
    """Serialise `model`; sets model.model_id. With validate, the bytes are read back and checked."""
    body = bytearray()
    body += _section(TAG_TENSORS, b"".join(
        _TENSOR.pack(t.channels, t.zero_point, t.scale, 0) for t in model.tensors))
    for op in model.ops:
        if isinstance(op, ConvOp):
            w = np.ascontiguousarray(op.weights, dtype=np.int8).tobytes()
            w += bytes(_pad4(len(w)) - len(w))
            payload = _CONV_FIXED.pack(op.in_tensor, op.out_tensor, op.k_h, op.k_w, op.stride_h,
                                       op.stride_w, op.pad_top, op.pad_bottom, op.pad_left,
                                       op.pad_right, op.in_ch, op.out_ch, op.activation,
                                       bytes(3), op.act_min, op.act_max, op.leaky_alpha, 0)
            payload += w + _i32_array(op.bias) + _i32_array(op.multiplier) + _i32_array(op.shift)
            if op.activation == ACT_LEAKY_RELU:
                payload += _i32_array(op.neg_multiplier) + _i32_array(op.neg_shift)
            body += _section(TAG_CONV, payload)
        elif isinstance(op, DepthToSpaceOp):
            body += _section(TAG_D2S, _D2S.pack(op.in_tensor, op.out_tensor, op.block, bytes(3)))
        else:
            body += _section(TAG_ADD, _ADD.pack(
                op.in1_tensor, op.in2_tensor, op.out_tensor, op.activation, bytes(3), op.act_min,
                op.act_max, op.leaky_alpha, op.m1, op.s1, op.m2, op.s2, op.m_out, op.s_out,
                op.neg_m_out, op.neg_s_out))
    ent = bytearray()
    for t in model.tables:
        f = np.asarray(t.freqs, dtype="<u2").tobytes()
        ent += struct.pack("<iI", t.min_value, t.n) + f + bytes(_pad4(len(f)) - len(f))
    body += _section(TAG_ENTROPY, bytes(ent))

    total = HEADER_SIZE + len(body)
    tail = struct.pack("<HHHHBBHHH", model.nominal_h, model.nominal_w, model.in_channels,
                       model.downsample, model.pad_rule, len(model.ops), len(model.tensors),
                       model.latent_channels, model.input_kind) + bytes(body)
    model_id = hashlib.sha256(tail).digest()[:8]
    after_crc = model_id + tail
    header_start = MAGIC + struct.pack("<III", model.format_version, HEADER_SIZE, total)
    data = header_start + struct.pack("<I", crc32c(after_crc)) + after_crc
    assert len(data) == total
    model.model_id = model_id
    if validate:
        read_model(data)
    return data


class _Reader:
    def __init__(self, data: bytes, offset: int, end: int, where: str):
        self.data, self.pos, self.end, self.where = data, offset, end, where

    def take(self, n: int, what: str) -> bytes:
        if self.pos + n > self.end:
            raise ModelFormatError(f"{self.where}: truncated reading {what}")
        b = self.data[self.pos:self.pos + n]
        self.pos += n
        return b

    def array(self, dtype: str, count: int, what: str) -> np.ndarray:
        size = np.dtype(dtype).itemsize * count
        a = np.frombuffer(self.take(size, what), dtype=dtype).copy()
        pad = _pad4(size) - size
        if pad and any(self.take(pad, what + " padding")):
            raise ModelFormatError(f"{self.where}: non-zero padding after {what}")
        return a


def _check(cond: bool, where: str, msg: str) -> None:
    if not cond:
        raise ModelFormatError(f"{where}: {msg}")


def _check_mult(m: int, s: int, where: str, name: str) -> None:
    _check((1 << 30) <= m <= (1 << 31) - 1, where, f"{name} multiplier {m} outside [2^30, 2^31)")
    _check(-31 <= s <= 0, where, f"{name} shift {s} outside [-31, 0]")


def _check_act(activation, act_min, act_max, alpha, out_zp, where) -> None:
    _check(activation in (ACT_NONE, ACT_RELU, ACT_LEAKY_RELU), where,
           f"activation {activation} unknown")
    _check(-128 <= act_min <= act_max <= 127, where, f"act_min/act_max {act_min}/{act_max} invalid")
    if activation == ACT_RELU:
        _check(act_min == out_zp, where, "RELU act_min must equal the output zero point")
    if activation == ACT_LEAKY_RELU:
        _check(math.isfinite(alpha) and 0.0 < alpha < 1.0, where, f"leaky_alpha {alpha} not in (0,1)")
    else:
        _check(alpha == 0.0, where, "leaky_alpha must be 0 unless LEAKY_RELU")


def read_model(data: bytes) -> ModelFile:
    """Parse and validate a model file; raises ModelFormatError naming the first bad field."""
    data = bytes(data)
    _check(len(data) >= HEADER_SIZE, "header", f"file of {len(data)} bytes is shorter than 48")
    (magic, version, header_size, total, crc, model_id, nominal_h, nominal_w, in_channels,
     downsample, pad_rule, op_count, tensor_count, latent_channels, input_kind) = _HEADER.unpack_from(data)
    _check(magic == MAGIC, "header", "bad magic")
    _check(version in (FORMAT_VERSION, FORMAT_VERSION_2), "header",
           f"format_version {version} unsupported")
    _check(header_size == HEADER_SIZE, "header", f"header_size {header_size} != 48")
    _check(total == len(data), "header", f"total_size {total} != file length {len(data)}")
    _check(total % 4 == 0 and HEADER_SIZE < total <= MAX_TOTAL_SIZE, "header",
           f"total_size {total} out of range")
    _check(crc32c(data[24:]) == crc, "header", "crc32c mismatch (corrupted file)")
    _check(hashlib.sha256(data[32:]).digest()[:8] == model_id, "header", "model_id mismatch")
    _check(1 <= nominal_h <= 4096 and 1 <= nominal_w <= 4096, "header", "nominal size out of range")
    if version == FORMAT_VERSION:
        _check(input_kind == INPUT_RGB, "header", "reserved field not 0")
    _check(input_kind in (INPUT_RGB, INPUT_INT8), "header", f"input_kind {input_kind} unknown")
    if input_kind == INPUT_RGB:
        _check(in_channels == 3, "header", f"in_channels {in_channels} != 3")
    else:
        _check(1 <= in_channels <= MAX_CHANNELS, "header", f"in_channels {in_channels} out of range")
    _check(1 <= downsample <= 64, "header", f"downsample {downsample} out of range")
    _check(pad_rule in (0, 1), "header", f"pad_rule {pad_rule} unknown")
    _check(input_kind == INPUT_RGB or pad_rule == 1, "header", "input_kind 1 needs pad_rule 1")
    _check(1 <= op_count <= MAX_OPS, "header", f"op_count {op_count} out of range")
    _check(2 <= tensor_count <= MAX_TENSORS, "header", f"tensor_count {tensor_count} out of range")
    _check(1 <= latent_channels <= MAX_CHANNELS, "header", "latent_channels out of range")

    pos = HEADER_SIZE

    def section(expected: tuple[bytes, ...], index: int) -> tuple[bytes, _Reader]:
        nonlocal pos
        where = f"section {index}"
        _check(pos + 8 <= total, where, "missing")
        tag, size = _SECTION.unpack_from(data, pos)
        _check(tag in expected, where, f"tag {tag!r}, expected one of {expected}")
        _check(size % 4 == 0 and pos + 8 + size <= total, where, f"payload_size {size} invalid")
        r = _Reader(data, pos + 8, pos + 8 + size, f"{where} ({tag.decode()})")
        pos += 8 + size
        return tag, r

    _, r = section((TAG_TENSORS,), 0)
    _check(r.end - r.pos == 16 * tensor_count, r.where, "payload_size != 16 * tensor_count")
    tensors = []
    for t in range(tensor_count):
        ch, zp, scale, res = _TENSOR.unpack(r.take(16, f"tensor {t}"))
        w = f"{r.where} tensor {t}"
        _check(1 <= ch <= MAX_CHANNELS, w, f"channels {ch} out of range")
        _check(-128 <= zp <= 127, w, f"zero_point {zp} out of range")
        _check(math.isfinite(scale) and scale > 0, w, f"scale {scale} invalid")
        _check(res == 0, w, "reserved not 0")
        tensors.append(TensorInfo(ch, zp, scale))
    if input_kind == INPUT_RGB:
        _check(tensors[0].channels == in_channels and tensors[0].zero_point == -128
               and tensors[0].scale == _f32(1.0 / 255.0), "tensor 0",
               "input tensor must be 3 channels, zero point -128, scale 1/255")
    else:
        _check(tensors[0].channels == in_channels, "tensor 0", "channels != in_channels")

    written = {0}
    read_ids: set[int] = set()

    def use(tid: int, where: str, name: str) -> TensorInfo:
        _check(tid < tensor_count and tid in written, where, f"{name} {tid} not yet written")
        read_ids.add(tid)
        return tensors[tid]

    def produce(tid: int, where: str) -> TensorInfo:
        _check(0 < tid < tensor_count and tid not in written, where,
               f"out_tensor {tid} invalid or written twice")
        written.add(tid)
        return tensors[tid]

    ops: list[ConvOp | AddOp | DepthToSpaceOp] = []
    op_tags = (TAG_CONV, TAG_ADD) + ((TAG_D2S,) if version == FORMAT_VERSION_2 else ())
    for i in range(op_count):
        tag, r = section(op_tags, 1 + i)
        w = f"op {i} ({tag.decode().strip()})"
        if tag == TAG_CONV:
            (in_t, out_t, k_h, k_w, s_h, s_w, pt, pb, pl, pr, in_ch, out_ch, act, res3, amin, amax,
             alpha, res) = _CONV_FIXED.unpack(r.take(40, "conv fields"))
            _check(res3 == bytes(3), w, "reserved bytes after activation not 0")
            tin = use(in_t, w, "in_tensor")
            tout = produce(out_t, w)
            _check(1 <= k_h <= MAX_KERNEL and 1 <= k_w <= MAX_KERNEL, w, "kernel size out of range")
            _check(1 <= s_h <= k_h and 1 <= s_w <= k_w, w, "stride out of range")
            _check(pt < k_h and pb < k_h and pl < k_w and pr < k_w, w, "padding >= kernel")
            _check(in_ch == tin.channels and out_ch == tout.channels, w,
                   "in_ch/out_ch disagree with the tensor table")
            _check(k_h * k_w * in_ch <= MAX_TAPS, w, "filter has more than 65536 taps")
            _check_act(act, amin, amax, alpha, tout.zero_point, w)
            _check(res == 0, w, "reserved not 0")
            n_out = 3 + (2 if act == ACT_LEAKY_RELU else 0)
            expected = 40 + _pad4(out_ch * k_h * k_w * in_ch) + 4 * out_ch * n_out
            _check(r.end - r.pos + 40 == expected, w, f"payload_size != {expected}")
            weights = r.array("i1", out_ch * k_h * k_w * in_ch, "weights")
            _check(int(weights.min(initial=0)) >= -127, w, "weight -128 present")
            bias = r.array("<i4", out_ch, "bias")
            mult = r.array("<i4", out_ch, "multiplier")
            shift = r.array("<i4", out_ch, "shift")
            for c in range(out_ch):
                _check_mult(int(mult[c]), int(shift[c]), w, f"channel {c}")
            neg_mult = neg_shift = None
            if act == ACT_LEAKY_RELU:
                neg_mult = r.array("<i4", out_ch, "neg_multiplier")
                neg_shift = r.array("<i4", out_ch, "neg_shift")
                for c in range(out_ch):
                    _check_mult(int(neg_mult[c]), int(neg_shift[c]), w, f"channel {c} negative")
            ops.append(ConvOp(in_t, out_t, k_h, k_w, s_h, s_w, pt, pb, pl, pr, in_ch, out_ch, act,
                              amin, amax, alpha, weights.reshape(out_ch, k_h, k_w, in_ch),
                              bias.astype(np.int32), mult.astype(np.int32),
                              shift.astype(np.int32),
                              None if neg_mult is None else neg_mult.astype(np.int32),
                              None if neg_shift is None else neg_shift.astype(np.int32)))
        elif tag == TAG_ADD:
            _check(r.end - r.pos == 60, w, "payload_size != 60")
            (in1, in2, out_t, act, res3, amin, amax, alpha, m1, s1, m2, s2, mo, so, nmo,
             nso) = _ADD.unpack(r.take(60, "add fields"))
            _check(res3 == bytes(3), w, "reserved bytes after activation not 0")
            t1 = use(in1, w, "in1_tensor")
            t2 = use(in2, w, "in2_tensor")
            tout = produce(out_t, w)
            _check(t1.channels == t2.channels == tout.channels, w, "channel counts differ")
            _check_act(act, amin, amax, alpha, tout.zero_point, w)
            _check_mult(m1, s1, w, "m1/s1")
            _check_mult(m2, s2, w, "m2/s2")
            _check_mult(mo, so, w, "m_out/s_out")
            if act == ACT_LEAKY_RELU:
                _check_mult(nmo, nso, w, "neg_m_out/neg_s_out")
            else:
                _check(nmo == 0 and nso == 0, w, "negative pair must be 0 unless LEAKY_RELU")
            ops.append(AddOp(in1, in2, out_t, act, amin, amax, alpha, m1, s1, m2, s2, mo, so,
                             nmo, nso))
        elif tag == TAG_D2S:
            _check(r.end - r.pos == 12, w, "payload_size != 12")
            in_t, out_t, block, res3 = _D2S.unpack(r.take(12, "d2s fields"))
            _check(res3 == bytes(3), w, "reserved bytes after block not 0")
            tin = use(in_t, w, "in_tensor")
            tout = produce(out_t, w)
            _check(2 <= block <= MAX_BLOCK, w, f"block {block} outside [2, {MAX_BLOCK}]")
            _check(tin.channels % (block * block) == 0, w,
                   f"in channels {tin.channels} not a multiple of block² = {block * block}")
            _check(tout.channels * block * block == tin.channels, w,
                   f"out channels {tout.channels} != in channels / block²")
            _check(tout.zero_point == tin.zero_point and tout.scale == tin.scale, w,
                   "output zero point and scale must equal the input's")
            ops.append(DepthToSpaceOp(in_t, out_t, block))
        r_left = r.end - r.pos
        _check(r_left == 0, w, f"{r_left} bytes left in the section")

    last = ops[-1]
    _check(isinstance(last, ConvOp) and last.activation == ACT_NONE and last.act_min == -128
           and last.act_max == 127, "last op", "must be a CONV, activation NONE, clamp [-128, 127]")
    lat = tensors[last.out_tensor]
    _check(lat.zero_point == 0, "last op", "latent zero point must be 0")
    _check(lat.channels == latent_channels, "header", "latent_channels != last op's out channels")
    unread = (written - read_ids) - {last.out_tensor}
    _check(not unread and len(written) == tensor_count, "tensor table",
           f"tensors written but never read or never written: {sorted(unread)}")

    _, r = section((TAG_ENTROPY,), 1 + op_count)
    tables = []
    for c in range(latent_channels):
        w = f"entropy table {c}"
        min_c, n_c = struct.unpack("<iI", r.take(8, w))
        _check(-128 <= min_c <= 127, w, f"min_c {min_c} out of range")
        _check(1 <= n_c <= 128 - min_c, w, f"n_c {n_c} out of range")
        freqs = r.array("<u2", n_c + 1, w + " freqs")
        _check(int(freqs.min()) >= 1, w, "a frequency is 0")
        _check(int(freqs.astype(np.int64).sum()) == 65536, w, "frequencies do not sum to 65536")
        tables.append(EntropyTable(min_c, freqs.astype(np.uint16)))
    _check(r.pos == r.end, "ENTR", "bytes left after the last table")
    uses_v2 = input_kind != INPUT_RGB or any(isinstance(op, DepthToSpaceOp) for op in ops)
    _check(uses_v2 == (version == FORMAT_VERSION_2), "header",
           f"format_version {version} but the file {'needs' if uses_v2 else 'does not need'} 2")
    _check(pos == total, "file", f"{total - pos} bytes after the last section")
    return ModelFile(nominal_h, nominal_w, in_channels, downsample, pad_rule, tensors, ops, tables,
                     model_id, input_kind)
