"""Codec v2: a scale hyperprior whose entropy model is computed by int8 networks.

The v1 encoder (model.Encoder, int8 on the edge) makes the latent symbols q = round(y / Δ). v2 adds:

- a hyper-encoder h_a (int8, on the edge only): q → z, two stride-2 steps down (1/32 of the image);
  its symbols ẑ = round(z) are coded with a factorized per-channel model (model.RateModel, Δ = 1);
- a hyper-decoder h_s (int8, on the edge *and* the server): ẑ → one int8 code v per element of q,
  then a scale index k = (v + 128) >> 2 into a fixed table of SCALE_LEVELS Laplace scales; q is
  coded with the rANS table of its k (one table per level, tables fixed by the scale table alone).

Why integer: a floating-point hyper-decoder can round differently on two machines, pick another
probability table, and make the bitstream undecodable (CompressAI issue #309); Ballé et al.,
"Integer networks for data compression with latent-variable models" (ICLR 2019). Here h_s uses
only FORMAT.md's integer ops (CONV2D with fused LeakyReLU and requantisation) plus DEPTH_TO_SPACE
(a pure permutation), and the index is a shift of its int8 output: the same bits on x86, aarch64
and armhf by construction. Training simulates exactly that arithmetic with fake quantization
(fake_quant.py), so the float model and the exported integer one agree.

MACs at 320×240 (`mac_count`; latent 30 × 40, 15 × 20 at 1/16, 8 × 10 at 1/32; h_s upsamples to
the padded 32 × 40 grid and crops before its last conv): h_a 56.8 M, h_s 80.5 M; with the v1
encoder's 321.9 M the edge runs 459.2 M = 1.43× v1 (the budget for v2's edge side: ≤ 1.5×).
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import nn

from . import model as M
from .fake_quant import ste_round

Z_CHANNELS = 32
HYPER_WIDTH = 64
HS_LAST_WIDTH = 48  # h_s's width at 1/8 (the MAC budget: see mac_count)
SCALE_LEVELS = 64
SCALE_MIN = 0.11  # in symbol units: below, a symbol is 0 with probability > 99.99 %
SCALE_MAX = 64.0  # above, the int8 symbol range is flat enough for any table
# h_s's last conv is requantised to int8 codes at this fixed step (like the encoder's latent at Δ):
# v = clamp(round(t / V_STEP), -128, 127); k = (v + 128) >> 2.
V_STEP = 1.0 / 16.0


def scale_table() -> torch.Tensor:
    """The SCALE_LEVELS Laplace scales b_k, log-spaced from SCALE_MIN to SCALE_MAX (float32)."""
    k = torch.arange(SCALE_LEVELS, dtype=torch.float64)
    b = SCALE_MIN * (SCALE_MAX / SCALE_MIN) ** (k / (SCALE_LEVELS - 1))
    return b.float()


def scale_tables() -> list:
    """The SCALE_LEVELS rANS tables of section 3, table k for Laplace(0, b_k) of `scale_table()`
    (entropy_tables.laplace_table on the float32 b_k): integers, built once offline and shipped
    (tests/data/entropy/indexed/ holds them; training/codec/golden_indexed.py writes them)."""
    from .entropy_tables import laplace_tables

    return laplace_tables(scale_table().tolist())


def scale_index(v: torch.Tensor) -> torch.Tensor:
    """int8 codes v (as float or int) → table indices k = (v + 128) >> 2, in [0, SCALE_LEVELS)."""
    return torch.div(v.round().clamp(-128, 127) + 128, 4, rounding_mode="floor").long()


def depth_to_space(x: torch.Tensor, block: int = 2) -> torch.Tensor:
    """DEPTH_TO_SPACE: [N, C·b², h, w] → [N, C, h·b, w·b], channel order (c, dy, dx) (pixel shuffle)."""
    return F.pixel_shuffle(x, block)


class HyperEncoder(nn.Module):
    """q (int8 symbols, scale 1) → real z [N, Z, ceil(h/4), ceil(w/4)]; the last conv unquantised."""

    def __init__(self, latent: int = M.LATENT_CHANNELS, width: int = HYPER_WIDTH, z: int = Z_CHANNELS):
        super().__init__()
        self.a = M.QConv(latent, width, 3, 1, (1, 1, 1, 1), "leaky")
        self.b = M.QConv(width, width, 3, 2, (1, 1, 1, 1), "leaky")
        self.c = M.QConv(width, z, 3, 2, (1, 1, 1, 1), "none", latent=True)

    def forward(self, q: torch.Tensor) -> torch.Tensor:
        t = self.a(q, 1.0)
        t = self.b(t, self.a.out_scale())
        return self.c(t, self.b.out_scale())


class HyperDecoder(nn.Module):
    """ẑ (integers, scale 1) → int8 codes v [N, C, h, w] (as float, straight-through) for a latent
    of h × w (≤ 4·hz × 4·wz: the 1/8 grid is cropped before the last conv)."""

    def __init__(self, latent: int = M.LATENT_CHANNELS, width: int = HYPER_WIDTH, z: int = Z_CHANNELS):
        super().__init__()
        self.a = M.QConv(z, width, 1, 1, (0, 0, 0, 0), "leaky")
        self.b = M.QConv(width, 4 * width, 3, 1, (1, 1, 1, 1), "leaky")
        self.c = M.QConv(width, 4 * HS_LAST_WIDTH, 3, 1, (1, 1, 1, 1), "leaky")
        self.d = M.QConv(HS_LAST_WIDTH, latent, 3, 1, (1, 1, 1, 1), "none", latent=True)
        # Start in the middle of the scale table (v ≈ 0: b ≈ 2.7 symbols), not at an edge.
        with torch.no_grad():
            self.d.conv.weight.mul_(0.1)
            self.d.conv.bias.zero_()

    def forward(self, z_hat: torch.Tensor, h: int, w: int) -> torch.Tensor:
        t = self.a(z_hat, 1.0)
        # DEPTH_TO_SPACE moves int8 values without arithmetic: the scale stays the conv's.
        t = depth_to_space(self.b(t, self.a.out_scale()))  # 1/32 → 1/16
        t = depth_to_space(self.c(t, self.b.out_scale()))  # 1/16 → 1/8 (padded grid)
        t = self.d(t[..., :h, :w], self.c.out_scale())     # cropped to the latent's h × w
        return torch.clamp(ste_round(t / V_STEP), -128, 127)


class HyperCodec(nn.Module):
    """v1's encoder and decoder plus h_a, h_s, the factorized model of z and the scale table."""

    def __init__(self):
        super().__init__()
        self.enc = M.Encoder()
        self.dec = M.Decoder()
        self.h_a = HyperEncoder()
        self.h_s = HyperDecoder()
        self.z_rate = M.RateModel(Z_CHANNELS)
        self.register_buffer("scales", scale_table())

    def forward(self, x: torch.Tensor, delta: float, noise: bool = True):
        """(reconstruction, bpp of y and z, symbols q, scale indices) for x in [0, 1] (×32 sizes)."""
        y = self.enc(x)
        q = M.quantize_latent(y, delta)
        z = self.h_a(q)
        z_hat = torch.clamp(ste_round(z), -128, 127)
        z_tilde = z + torch.rand_like(z) - 0.5 if noise else z_hat
        bits_z = self.z_rate.bits(z_tilde, 1.0)
        v = self.h_s(z_hat, q.shape[2], q.shape[3])
        k = scale_index(v)
        # The table's scale for each symbol; gradients reach h_s through a straight-through step
        # from the continuous log-scale the int8 code stands for.
        log_min, log_max = math.log(SCALE_MIN), math.log(SCALE_MAX)
        log_b_cont = log_min + (v + 128.0) / 256.0 * (log_max - log_min)
        b_q = self.scales[k]
        b = b_q + (torch.exp(log_b_cont) - torch.exp(log_b_cont).detach())
        q_tilde = y / delta + torch.rand_like(y) - 0.5 if noise else q
        bits_y = M.laplace_bits(q_tilde, 1.0, b)
        self.dec.delta.fill_(delta)
        x_hat = self.dec(q)
        pixels = x.shape[0] * x.shape[2] * x.shape[3]
        return x_hat, bits_y / pixels, bits_z / pixels, q, k


def mac_count(h: int, w: int) -> dict:
    """Edge MACs of v2's parts for an h × w image (the edge runs all three; the server h_s)."""
    lh, lw = math.ceil(h / 8), math.ceil(w / 8)
    p8 = lh * lw
    p16 = math.ceil(lh / 2) * math.ceil(lw / 2)
    p32 = math.ceil(lh / 4) * math.ceil(lw / 4)
    c, width, z = M.LATENT_CHANNELS, HYPER_WIDTH, Z_CHANNELS
    h_a = p8 * 9 * c * width + p16 * 9 * width * width + p32 * 9 * width * z
    h_s = (p32 * z * width + p32 * 9 * width * 4 * width + 4 * p32 * 9 * width * 4 * HS_LAST_WIDTH
           + p8 * 9 * HS_LAST_WIDTH * c)
    enc = M.mac_count(h, w)
    return {"encoder": enc, "hyper_encoder": h_a, "hyper_decoder": h_s, "edge_total": enc + h_a + h_s}
