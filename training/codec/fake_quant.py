"""Quantization-aware training pieces: the int8 rounding of FORMAT.md section 1, simulated in float.

Weights: symmetric per output channel, [-127, 127]. Activations: per-tensor affine int8 with ranges
tracked by an exponential moving average of the batch min/max. Straight-through gradients.
`qparams()` is the single place that turns a range into (scale, zero point); the exporter calls it
too, so the int8 file and the float model use the same numbers.
"""

from __future__ import annotations

import torch
from torch import nn


def ste_round(x: torch.Tensor) -> torch.Tensor:
    return x + (torch.round(x) - x).detach()


def weight_scale(w: torch.Tensor) -> torch.Tensor:
    """Per-output-channel scale max|w|/127 (floored so an all-zero channel stays representable)."""
    return (w.detach().abs().flatten(1).amax(dim=1) / 127.0).clamp_min(1e-8)


def fake_quant_weight(w: torch.Tensor) -> torch.Tensor:
    s = weight_scale(w).view(-1, *([1] * (w.dim() - 1)))
    return torch.clamp(ste_round(w / s), -127, 127) * s


def fake_quant_bias(b: torch.Tensor, in_scale: float, w_scale: torch.Tensor) -> torch.Tensor:
    s = in_scale * w_scale
    return ste_round(b / s) * s


class ActQuant(nn.Module):
    """Per-tensor int8 fake quantization with an EMA range (always containing 0)."""

    def __init__(self, momentum: float = 0.99, min_range: float = 1e-2):
        super().__init__()
        self.momentum = momentum
        self.min_range = min_range
        self.register_buffer("lo", torch.zeros(()))
        self.register_buffer("hi", torch.zeros(()))
        self.register_buffer("seen", torch.zeros((), dtype=torch.bool))
        self.enabled = True

    def qparams(self) -> tuple[float, int]:
        lo = min(float(self.lo), 0.0)
        hi = max(float(self.hi), 0.0)
        if hi - lo < self.min_range:
            hi = lo + self.min_range
        # Round the scale through float32: the file stores f32 and the integer path reads it back.
        scale = float(torch.tensor((hi - lo) / 255.0, dtype=torch.float32))
        zp = int(round(-128.0 - lo / scale))
        return scale, max(-128, min(127, zp))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.training:
            lo, hi = x.detach().min(), x.detach().max()
            if not bool(self.seen):
                self.lo.copy_(lo)
                self.hi.copy_(hi)
                self.seen.fill_(True)
            else:
                self.lo.mul_(self.momentum).add_((1 - self.momentum) * lo)
                self.hi.mul_(self.momentum).add_((1 - self.momentum) * hi)
        if not self.enabled:
            return x
        scale, zp = self.qparams()
        q = torch.clamp(ste_round(x / scale) + zp, -128, 127)
        return (q - zp) * scale
