"""The codec networks: the int8-friendly encoder, the float decoder, the rate model, the critic.

Structure after the source paper (two feature-extraction convs, three residual layers in the
encoder; the decoder crosses two transposed-conv upsamplings with three residual layers; LeakyReLU;
a DCGAN-like conv + dropout discriminator), with the changes the edge needs:

- Downsampling f = 8 in two steps: conv 4×4/4 (3 → 96) then conv 2×2/2 (96 → 64). Both start as
  an analytic KLT codec (klt.py): the first conv holds the 4×4 block KLT twice, as (+c, −c), so
  LeakyReLU(+c) − LeakyReLU(−c) = (1 + α)·c keeps the untrained path exactly linear; the second
  maps four 4×4 blocks onto the top 64 coefficients of the 8×8 block KLT.
- Residual branches end in zero-initialised convs, so training starts from the KLT codec.
- Encoder MACs at 320×240 (76 800 pixels, 4 800 positions at 1/4, 1 200 at 1/8):
  conv1 4 800·48·96 = 22.1 M; conv2 1 200·384·64 = 29.5 M; 3 residual layers of two 3×3 convs
  6·1 200·576·64 = 265.4 M; latent 1×1 1 200·64·64 = 4.9 M; total 321.9 M MAC (≤ 0.5 G budget).
- The decoder ends in clamp(0, 1) instead of tanh, so the KLT start is exact (ONNX: Clip, opset 10).
- Every encoder op maps 1:1 onto a FORMAT.md op; fake quantization reproduces its int8 rounding.
"""

from __future__ import annotations

import math

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from .fake_quant import ActQuant, fake_quant_bias, fake_quant_weight, ste_round, weight_scale

LEAKY_ALPHA = 0.125  # a power of two keeps the negative multipliers exact
INPUT_SCALE = 1.0 / 255.0
FACTOR = 8
LATENT_CHANNELS = 64
ENC_WIDTH = 64


class QConv(nn.Module):
    """One FORMAT.md CONV2D: fake-quant weights/bias, fused activation, int8 output quantization."""

    def __init__(self, cin, cout, k, stride, pad, activation: str, latent: bool = False):
        super().__init__()
        self.conv = nn.Conv2d(cin, cout, k, stride, 0)
        self.k, self.stride, self.pad = k, stride, pad  # pad = (top, bottom, left, right)
        self.activation = activation  # "none" or "leaky"
        self.latent = latent
        self.out_quant = None if latent else ActQuant()

    def forward(self, x: torch.Tensor, in_scale: float) -> torch.Tensor:
        w = fake_quant_weight(self.conv.weight)
        b = fake_quant_bias(self.conv.bias, in_scale, weight_scale(self.conv.weight))
        t, bo, l, r = self.pad
        # Padding holds the input zero point: real value 0.
        y = F.conv2d(F.pad(x, (l, r, t, bo)), w, b, self.stride)
        if self.activation == "leaky":
            y = F.leaky_relu(y, LEAKY_ALPHA)
        return y if self.latent else self.out_quant(y)

    def out_scale(self) -> float:
        return self.out_quant.qparams()[0]


class QResidual(nn.Module):
    """x + conv3x3(LeakyReLU(conv3x3(x))), then the ADD's own int8 output quantization."""

    def __init__(self, width: int):
        super().__init__()
        self.a = QConv(width, width, 3, 1, (1, 1, 1, 1), "leaky")
        self.b = QConv(width, width, 3, 1, (1, 1, 1, 1), "none")
        nn.init.zeros_(self.b.conv.weight)
        nn.init.zeros_(self.b.conv.bias)
        with torch.no_grad():
            self.a.conv.weight.mul_(0.5)
        self.add_quant = ActQuant()

    def forward(self, x: torch.Tensor, in_scale: float) -> torch.Tensor:
        h = self.a(x, in_scale)
        h = self.b(h, self.a.out_scale())
        return self.add_quant(x + h)

    def out_scale(self) -> float:
        return self.add_quant.qparams()[0]


class Encoder(nn.Module):
    def __init__(self, width: int = ENC_WIDTH, latent_channels: int = LATENT_CHANNELS):
        super().__init__()
        self.conv1 = QConv(3, 96, 4, 4, (0, 0, 0, 0), "leaky")
        self.conv2 = QConv(96, width, 2, 2, (0, 0, 0, 0), "none")
        self.res = nn.ModuleList([QResidual(width) for _ in range(3)])
        self.latent = QConv(width, latent_channels, 1, 1, (0, 0, 0, 0), "none", latent=True)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """x: [N, 3, H, W] in [0, 1], H and W multiples of 8 → real latent y (before Δ)."""
        x = ste_round(x * 255.0) / 255.0  # the uint8 input, exactly
        t = self.conv1(x, INPUT_SCALE)
        t = self.conv2(t, self.conv1.out_scale())
        s = self.conv2.out_scale()
        for block in self.res:
            t = block(t, s)
            s = block.out_scale()
        return self.latent(t, s)

    def last_scale(self) -> float:
        return self.res[-1].out_scale()


def quantize_latent(y: torch.Tensor, delta: float) -> torch.Tensor:
    """The int8 latent symbols (as float), rounded with a straight-through gradient."""
    return torch.clamp(ste_round(y / delta), -128, 127)


class Residual(nn.Module):
    def __init__(self, width: int, inner: int):
        super().__init__()
        self.a = nn.Conv2d(width, inner, 3, 1, 1)
        self.b = nn.Conv2d(inner, width, 3, 1, 1)
        with torch.no_grad():
            self.a.weight.mul_(0.5)
        nn.init.zeros_(self.b.weight)
        nn.init.zeros_(self.b.bias)

    def forward(self, x):
        return x + self.b(F.leaky_relu(self.a(x), LEAKY_ALPHA))


class Decoder(nn.Module):
    """Symbols q [N, C, h, w] (plain integers as float) → RGB [N, 3, 8h, 8w] in [0, 1]."""

    def __init__(self, latent_channels: int = LATENT_CHANNELS, width: int = 64):
        super().__init__()
        self.register_buffer("delta", torch.tensor(1.0))
        self.inp = nn.Conv2d(latent_channels, width, 1)
        # Widths keep each decoder file near 0.56 MB (≈ 140 k float32 parameters): the shipped set
        # holds 4 operating points × (TorchScript + ONNX), and OpenCV 4.6 cannot read fp16 ONNX.
        self.res1 = Residual(width, 32)
        self.up1 = nn.ConvTranspose2d(width, 48, 2, 2)
        self.res2 = Residual(48, 48)
        self.res3 = Residual(48, 48)
        self.up2 = nn.ConvTranspose2d(48, 3, 4, 4)
        self.post = Residual(3, 32)
        self.delta_folded = False

    def folded(self, delta: float) -> "Decoder":
        """A copy for export with Δ folded into the first conv (graph input: the plain symbols)."""
        import copy

        d = copy.deepcopy(self).eval()
        with torch.no_grad():
            d.inp.weight.mul_(delta)
            d.delta.fill_(delta)
        d.delta_folded = True
        return d

    def forward(self, q: torch.Tensor) -> torch.Tensor:
        t = self.inp(q) if self.delta_folded else self.inp(q * self.delta)
        t = self.res1(t)
        t = self.res2(self.up1(t))
        t = self.res3(t)
        t = self.post(self.up2(t))
        return torch.clamp(t, 0.0, 1.0)


class RateModel(nn.Module):
    """Per-channel factorized Laplace density of the real latent; bits of the quantized symbols."""

    def __init__(self, channels: int = LATENT_CHANNELS):
        super().__init__()
        self.mu = nn.Parameter(torch.zeros(channels))
        self.log_b = nn.Parameter(torch.zeros(channels))

    def bits(self, y_tilde: torch.Tensor, delta: float) -> torch.Tensor:
        """Total bits of y_tilde ([N, C, h, w], real units, noisy or rounded·Δ) at step Δ."""
        mu = self.mu.view(1, -1, 1, 1)
        b = self.log_b.exp().view(1, -1, 1, 1)
        return laplace_bits(y_tilde - mu, delta, b)


def laplace_bits(c: torch.Tensor, delta: float, b: torch.Tensor) -> torch.Tensor:
    """Total bits of centred values c under Laplace(0, b) over bins of width Δ (b broadcasts)."""
    # Evaluate on the lower side of the median so the difference never cancels: F(x) = 1 − F(−x).
    c = -c.abs()
    up = (c + delta / 2) / b
    lo = (c - delta / 2) / b
    # Lower-tail CDF G(d) = 0.5·exp(d) (d ≤ 0), 1 − 0.5·exp(−d) (d > 0).
    g_up = torch.where(up <= 0, 0.5 * torch.exp(up.clamp(max=0)), 1 - 0.5 * torch.exp(-up.clamp(min=0)))
    g_lo = 0.5 * torch.exp(lo.clamp(max=0))
    lik = (g_up - g_lo).clamp_min(1e-9)
    return -(torch.log2(lik)).sum()


class Discriminator(nn.Module):
    """DCGAN-like critic of conv + LeakyReLU + dropout layers; patch logits."""

    def __init__(self, width: int = 32, dropout: float = 0.3):
        super().__init__()
        layers = []
        cin = 3
        for i, cout in enumerate((width, 2 * width, 4 * width)):
            layers += [nn.Conv2d(cin, cout, 4, 2, 1), nn.LeakyReLU(0.2), nn.Dropout(dropout)]
            cin = cout
        layers.append(nn.Conv2d(cin, 1, 3, 1, 1))
        self.net = nn.Sequential(*layers)

    def forward(self, x):
        return self.net(x * 2 - 1)


def init_from_klt(enc: Encoder, dec: Decoder, rate: RateModel, train_images: list[np.ndarray],
                  seed: int = 0) -> dict:
    """Set encoder, decoder and rate model so that together they are the analytic KLT codec."""
    from . import klt

    u4, _, mean_rgb = klt.fit(train_images, 4, seed=seed)
    u8, var8, mean8 = klt.fit(train_images, 8, seed=seed)
    mean_rgb = (mean_rgb + mean8) / 2  # one mean for both levels keeps the chain exact
    width = enc.conv2.conv.out_channels
    c_lat = enc.latent.conv.out_channels
    assert c_lat == width == dec.inp.in_channels
    top = u8[:, :width]  # [192, width]
    # Channel gains so every int8 tensor's channels fill a similar range (99.99th percentile → 1).
    sample = np.concatenate([klt.blocks(im, 4) for im in train_images[:8]])
    c4 = (sample - np.repeat(mean_rgb, 16)[None, :]) @ u4
    g = 1.0 / np.maximum(np.quantile(np.abs(c4), 0.9999, axis=0), 1e-3)
    sample8 = np.concatenate([klt.blocks(im, 8) for im in train_images[:8]])
    c8 = (sample8 - np.repeat(mean_rgb, 64)[None, :]) @ top
    h = 1.0 / np.maximum(np.quantile(np.abs(c8), 0.9999, axis=0), 1e-3)
    m4 = np.repeat(mean_rgb, 16)
    a = LEAKY_ALPHA
    with torch.no_grad():
        w1 = (u4 * g[None, :]).T  # [48, 48] rows: g_i · u_i
        b1 = -w1 @ m4
        enc.conv1.conv.weight.copy_(torch.tensor(np.concatenate([w1, -w1]).reshape(96, 3, 4, 4)))
        enc.conv1.conv.bias.copy_(torch.tensor(np.concatenate([b1, -b1])))
        inv1 = u4 / g[None, :]  # pixels − mean = inv1 @ c
        top6 = top.reshape(3, 8, 8, width)
        w2 = np.zeros((width, 96, 2, 2))
        up1 = np.zeros((width, 48, 2, 2))
        for ky in range(2):
            for kx in range(2):
                sub = top6[:, 4 * ky:4 * ky + 4, 4 * kx:4 * kx + 4, :].reshape(48, width)
                gs = (h[:, None] * sub.T) @ inv1 / (1 + a)  # [width, 48]
                w2[:, :48, ky, kx] = gs
                w2[:, 48:, ky, kx] = -gs
                up1[:, :, ky, kx] = ((g[:, None] * (u4.T @ sub)) / h[None, :]).T
        enc.conv2.conv.weight.copy_(torch.tensor(w2))
        enc.conv2.conv.bias.zero_()
        enc.latent.conv.weight.copy_(torch.tensor(np.diag(1.0 / h)).view(c_lat, width, 1, 1))
        enc.latent.conv.bias.zero_()
        dec.inp.weight.copy_(torch.tensor(np.diag(h)).view(width, c_lat, 1, 1))
        dec.inp.bias.zero_()
        dec.up1.weight.copy_(torch.tensor(up1))
        dec.up1.bias.zero_()
        dec.up2.weight.copy_(torch.tensor((u4 / g[None, :]).T.reshape(48, 3, 4, 4)))
        dec.up2.bias.copy_(torch.tensor(mean_rgb))
        rate.mu.zero_()
        rate.log_b.copy_(torch.tensor(np.log(np.sqrt(np.maximum(var8[:width], 1e-8) / 2))))
    return {"mean_rgb": mean_rgb.tolist()}


def pad_to_factor(x: torch.Tensor, factor: int = FACTOR) -> torch.Tensor:
    """Edge-replicate bottom/right to multiples of the factor (FORMAT.md section 2)."""
    h, w = x.shape[-2:]
    ph, pw = -h % factor, -w % factor
    if ph or pw:
        x = F.pad(x, (0, pw, 0, ph), mode="replicate")
    return x


def mac_count(h: int, w: int, width: int = ENC_WIDTH, latent: int = LATENT_CHANNELS) -> int:
    p4 = math.ceil(h / 8) * 2 * math.ceil(w / 8) * 2
    p8 = math.ceil(h / 8) * math.ceil(w / 8)
    return p4 * 48 * 96 + p8 * 384 * width + 6 * p8 * 9 * width * width + p8 * width * latent
