"""The integer reference of the edge encoder (FORMAT.md section 1): CONV2D, ADD, fused activations,
DEPTH_TO_SPACE (codec v2's hyper networks, which take an int8 tensor instead of the image).

This is the ground truth the C++ kernels reproduce bit for bit (golden vectors). Pure numpy;
accumulators are exact: every product is an integer ≤ 255·127 and a filter has ≤ 65 536 taps, so
sums stay below 2^31 < 2^53 and the float64 matrix product used for speed is exact too (checked).
"""

from __future__ import annotations

import numpy as np

from .fixed_point import requantize
from .model_file import ACT_LEAKY_RELU, INPUT_RGB, AddOp, ConvOp, DepthToSpaceOp, ModelFile

_EXACT_LIMIT = float(1 << 53)


def conv2d(x: np.ndarray, in_zp: int, out_zp: int, op: ConvOp) -> np.ndarray:
    """x: int8-valued array [H, W, in_ch] → int8-valued [out_h, out_w, out_ch] (NHWC, batch 1)."""
    in_h, in_w, in_ch = x.shape
    if in_ch != op.in_ch:
        raise ValueError(f"conv input has {in_ch} channels, op expects {op.in_ch}")
    k_h, k_w = op.k_h, op.k_w
    s_h, s_w = op.stride_h, op.stride_w
    out_h = (in_h + op.pad_top + op.pad_bottom - k_h) // s_h + 1
    out_w = (in_w + op.pad_left + op.pad_right - k_w) // s_w + 1
    if out_h < 1 or out_w < 1:
        raise ValueError(f"input {in_h}x{in_w} too small for a {k_h}x{k_w} conv")
    # Padding holds the input zero point, so (in - in_zp) is 0 there.
    centred = np.zeros((in_h + op.pad_top + op.pad_bottom, in_w + op.pad_left + op.pad_right, in_ch),
                       dtype=np.float64)
    centred[op.pad_top:op.pad_top + in_h, op.pad_left:op.pad_left + in_w] = (
        x.astype(np.int64) - in_zp)
    # im2col: [out_h, out_w, k_h, k_w, in_ch], the OHWI tap order.
    sh, sw, sc = centred.strides
    patches = np.lib.stride_tricks.as_strided(
        centred, shape=(out_h, out_w, k_h, k_w, in_ch),
        strides=(sh * s_h, sw * s_w, sh, sw, sc), writeable=False)
    cols = patches.reshape(out_h * out_w, k_h * k_w * in_ch)
    w = op.weights.reshape(op.out_ch, -1).astype(np.float64)
    acc_f = cols @ w.T
    if np.abs(acc_f).max(initial=0.0) * 2 >= _EXACT_LIMIT:
        raise AssertionError("accumulator left the exact float64 range")
    acc = acc_f.astype(np.int64) + op.bias.astype(np.int64)[None, :]
    v = _activate(acc, op.activation, op.multiplier, op.shift, op.neg_multiplier, op.neg_shift)
    out = np.clip(out_zp + v, op.act_min, op.act_max)
    return out.reshape(out_h, out_w, op.out_ch).astype(np.int8)


def add(x1: np.ndarray, zp1: int, x2: np.ndarray, zp2: int, out_zp: int, op: AddOp) -> np.ndarray:
    """Residual add with rescale (TFLite's scheme), left shift 20."""
    if x1.shape != x2.shape:
        raise ValueError(f"add inputs differ in shape: {x1.shape} vs {x2.shape}")
    a = requantize((x1.astype(np.int64) - zp1) << 20, op.m1, op.s1)
    b = requantize((x2.astype(np.int64) - zp2) << 20, op.m2, op.s2)
    total = a + b
    v = _activate(total, op.activation, op.m_out, op.s_out, op.neg_m_out, op.neg_s_out)
    return np.clip(out_zp + v, op.act_min, op.act_max).astype(np.int8)


def depth_to_space(x: np.ndarray, block: int) -> np.ndarray:
    """[H, W, C·b²] → [H·b, W·b, C]: out[y·b + dy, x·b + dx, c] = in[y, x, (c·b + dy)·b + dx]
    (pixel_shuffle's channel order, in NHWC); values unchanged."""
    h, w, cb = x.shape
    if cb % (block * block):
        raise ValueError(f"{cb} channels are not a multiple of block² = {block * block}")
    c = cb // (block * block)
    t = x.reshape(h, w, c, block, block).transpose(0, 3, 1, 4, 2)  # [y, dy, x, dx, c]
    return np.ascontiguousarray(t.reshape(h * block, w * block, c))


def _activate(acc, activation, mult, shift, neg_mult, neg_shift):
    pos = requantize(acc, mult, shift)
    if activation != ACT_LEAKY_RELU:
        return pos  # NONE and RELU differ only in act_min
    neg = requantize(acc, neg_mult, neg_shift)
    return np.where(acc >= 0, pos, neg)


def pad_input(rgb: np.ndarray, factor: int) -> np.ndarray:
    """Edge-replicate bottom/right to multiples of `factor` (FORMAT.md section 2, pad_rule 0)."""
    h, w, _ = rgb.shape
    ph = -h % factor
    pw = -w % factor
    if ph == 0 and pw == 0:
        return rgb
    return np.pad(rgb, ((0, ph), (0, pw), (0, 0)), mode="edge")


def run_encoder(model: ModelFile, rgb: np.ndarray, return_all: bool = False):
    """uint8 RGB [H, W, 3] → int8 latent [h, w, C] (NHWC) through the model's op list."""
    if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != model.in_channels:
        raise ValueError("input must be uint8 [H, W, in_channels]")
    if model.input_kind != INPUT_RGB:
        raise ValueError("the model's input is an int8 tensor: use run_graph")
    if model.pad_rule == 0:
        rgb = pad_input(rgb, model.downsample)
    return run_graph(model, (rgb.astype(np.int16) - 128).astype(np.int8), return_all)


def run_graph(model: ModelFile, x: np.ndarray, return_all: bool = False,
              crop_last_input: tuple[int, int] | None = None):
    """int8 tensor 0 [H, W, C] (the preprocessed image, or a hyper network's int8 input) → the last
    op's output through the model's op list (and, with return_all, every tensor by id, each as its
    op wrote it).

    crop_last_input = (h, w): the last op reads its input cropped bottom/right to h × w — codec
    v2's hyper-decoder for a latent of h × w (FORMAT.md section 4, "Hyper-decoder files"); the
    file holds no crop op, since h × w is the latent's, known only at run time."""
    if x.dtype != np.int8 or x.ndim != 3 or x.shape[2] != model.tensors[0].channels:
        raise ValueError(f"input must be int8 [H, W, {model.tensors[0].channels}]")
    tensors: dict[int, np.ndarray] = {0: x}
    zps = [t.zero_point for t in model.tensors]
    for i, op in enumerate(model.ops):
        if crop_last_input is not None and i == len(model.ops) - 1:
            h, w = crop_last_input
            src = tensors[op.in_tensor]
            if not isinstance(op, ConvOp) or h > src.shape[0] or w > src.shape[1]:
                raise ValueError(f"cannot crop the last op's input {src.shape} to {h}x{w}")
            tensors = dict(tensors)
            out = conv2d(np.ascontiguousarray(src[:h, :w]), zps[op.in_tensor],
                         zps[op.out_tensor], op)
            tensors[op.out_tensor] = out
            break
        if isinstance(op, DepthToSpaceOp):
            tensors[op.out_tensor] = depth_to_space(tensors[op.in_tensor], op.block)
        elif isinstance(op, ConvOp):
            tensors[op.out_tensor] = conv2d(tensors[op.in_tensor], zps[op.in_tensor],
                                            zps[op.out_tensor], op)
        else:
            tensors[op.out_tensor] = add(tensors[op.in1_tensor], zps[op.in1_tensor],
                                         tensors[op.in2_tensor], zps[op.in2_tensor],
                                         zps[op.out_tensor], op)
    latent = tensors[model.ops[-1].out_tensor]
    return (latent, tensors) if return_all else latent
