"""Turn a (calibrated) fake-quant Encoder into the edge model file's ops (FORMAT.md sections 1, 4);
codec v2's hyper-encoder and hyper-decoder likewise (format version 2: an int8 input, D2S)."""

from __future__ import annotations

import numpy as np
import torch

from . import model as M
from .fixed_point import quantize_multiplier
from .model_file import (ACT_LEAKY_RELU, ACT_NONE, INPUT_INT8, AddOp, ConvOp, DepthToSpaceOp,
                         EntropyTable, ModelFile, TensorInfo)
from .fake_quant import weight_scale

_M_FLOOR = 2.0 ** -31  # smallest factor we emit; section 1 allows down to 2^-32


def _f32(x: float) -> float:
    return float(np.float32(x))


class _Graph:
    def __init__(self, inp: TensorInfo | None = None):
        self.tensors = [inp or TensorInfo(3, -128, _f32(1.0 / 255.0))]
        self.ops: list[ConvOp | AddOp] = []

    def tensor(self, channels: int, scale: float, zp: int) -> int:
        self.tensors.append(TensorInfo(channels, zp, _f32(scale)))
        return len(self.tensors) - 1


def _conv(g: _Graph, q: M.QConv, in_t: int, out_scale: float | None = None,
          out_zp: int | None = None) -> int:
    s_in = g.tensors[in_t].scale
    if out_scale is None:
        out_scale, out_zp = q.out_quant.qparams()
    s_out = _f32(out_scale)
    w = q.conv.weight.detach().double()
    b = q.conv.bias.detach().double().numpy()
    ws = weight_scale(q.conv.weight).double().numpy()
    # Never emit a factor below 2^-31: widen the weight scale of such (near-zero) channels instead.
    ws = np.maximum(ws, _M_FLOOR * s_out / s_in)
    wq = torch.clamp(torch.round(w / torch.tensor(ws).view(-1, 1, 1, 1)), -127, 127)
    weights = wq.permute(0, 2, 3, 1).numpy().astype(np.int8)  # OIHW → OHWI
    bias = np.round(b / (s_in * ws))
    if np.abs(bias).max(initial=0) >= 2**31:
        raise ValueError("bias does not fit int32")
    leaky = q.activation == "leaky"
    mult, shift, nmult, nshift = [], [], [], []
    for oc in range(len(ws)):
        m = s_in * ws[oc] / s_out
        mi, si = quantize_multiplier(m)
        mult.append(mi)
        shift.append(si)
        if leaky:
            mi, si = quantize_multiplier(M.LEAKY_ALPHA * m)
            nmult.append(mi)
            nshift.append(si)
    out_t = g.tensor(weights.shape[0], s_out, out_zp)
    t, bo, l, r = q.pad
    g.ops.append(ConvOp(
        in_t, out_t, q.k, q.k, q.stride, q.stride, t, bo, l, r, weights.shape[3], weights.shape[0],
        ACT_LEAKY_RELU if leaky else ACT_NONE, -128, 127, _f32(M.LEAKY_ALPHA) if leaky else 0.0,
        weights, bias.astype(np.int32), np.asarray(mult, np.int32), np.asarray(shift, np.int32),
        np.asarray(nmult, np.int32) if leaky else None,
        np.asarray(nshift, np.int32) if leaky else None))
    return out_t


def _add(g: _Graph, aq, in1: int, in2: int) -> int:
    s1, s2 = g.tensors[in1].scale, g.tensors[in2].scale
    s_out, zp = aq.qparams()
    s_out = _f32(s_out)
    twice_max = 2.0 * max(s1, s2)
    m1, sh1 = quantize_multiplier(max(s1 / twice_max, _M_FLOOR))
    m2, sh2 = quantize_multiplier(max(s2 / twice_max, _M_FLOOR))
    mo, sho = quantize_multiplier(twice_max / ((1 << 20) * s_out))
    out_t = g.tensor(g.tensors[in1].channels, s_out, zp)
    g.ops.append(AddOp(in1, in2, out_t, ACT_NONE, -128, 127, 0.0, m1, sh1, m2, sh2, mo, sho))
    return out_t


def encoder_to_model(enc: M.Encoder, delta: float, tables: list[EntropyTable] | None,
                     nominal_hw: tuple[int, int] = (240, 320)) -> ModelFile:
    """The op list of `enc` at latent step Δ (tables: one per latent channel, or placeholders)."""
    g = _Graph()
    t = _conv(g, enc.conv1, 0)
    t = _conv(g, enc.conv2, t)
    for block in enc.res:
        a = _conv(g, block.a, t)
        b = _conv(g, block.b, a)
        t = _add(g, block.add_quant, t, b)
    _conv(g, enc.latent, t, out_scale=delta, out_zp=0)
    c = enc.latent.conv.out_channels
    if tables is None:
        from .entropy_tables import freqs_from_counts
        tables = [EntropyTable(0, freqs_from_counts([1, 1]))] * c
    return ModelFile(nominal_hw[0], nominal_hw[1], 3, M.FACTOR, 0, g.tensors, g.ops, tables)


def _depth_to_space(g: _Graph, in_t: int, block: int = 2) -> int:
    """DEPTH_TO_SPACE keeps the input's quantization (it moves values, no arithmetic)."""
    t = g.tensors[in_t]
    g.ops.append(DepthToSpaceOp(in_t, g.tensor(t.channels // (block * block), t.scale, t.zero_point),
                                block))
    return len(g.tensors) - 1


def _placeholder_tables(c: int) -> list[EntropyTable]:
    from .entropy_tables import freqs_from_counts
    return [EntropyTable(0, freqs_from_counts([1, 1]))] * c


def hyper_encoder_to_model(h_a, tables: list[EntropyTable] | None,
                           nominal_hw: tuple[int, int] = (30, 40)) -> ModelFile:
    """h_a (hyperprior.HyperEncoder) as a version 2 file: the int8 latent symbols q (scale 1,
    zero point 0) → ẑ = round(z) (scale 1, zero point 0); `tables`: z's factorized tables."""
    g = _Graph(TensorInfo(h_a.a.conv.in_channels, 0, 1.0))
    t = _conv(g, h_a.a, 0)
    t = _conv(g, h_a.b, t)
    _conv(g, h_a.c, t, out_scale=1.0, out_zp=0)
    c = h_a.c.conv.out_channels
    return ModelFile(nominal_hw[0], nominal_hw[1], g.tensors[0].channels, 4, 1, g.tensors, g.ops,
                     tables or _placeholder_tables(c), input_kind=INPUT_INT8)


def hyper_decoder_to_model(h_s, v_step: float, nominal_hw: tuple[int, int] = (8, 10)) -> ModelFile:
    """h_s (hyperprior.HyperDecoder) as a version 2 file: ẑ (scale 1, zero point 0) → the int8 codes
    v at scale `v_step` (zero point 0). For a latent smaller than 4·hz × 4·wz its user crops the last
    conv's input (int_reference.run_graph's crop_last_input; FORMAT.md section 4). Its ENTR tables
    are placeholders: v is not coded, it picks the scale tables."""
    g = _Graph(TensorInfo(h_s.a.conv.in_channels, 0, 1.0))
    t = _conv(g, h_s.a, 0)
    t = _depth_to_space(g, _conv(g, h_s.b, t))
    t = _depth_to_space(g, _conv(g, h_s.c, t))
    _conv(g, h_s.d, t, out_scale=v_step, out_zp=0)
    c = h_s.d.conv.out_channels
    return ModelFile(nominal_hw[0], nominal_hw[1], g.tensors[0].channels, 1, 1, g.tensors, g.ops,
                     _placeholder_tables(c), input_kind=INPUT_INT8)
