"""Photometric augmentation for generalisation: what a robot's camera changes from scene to scene
(exposure, white balance, saturation, gamma, sensor noise, defocus), applied to an image tensor
[3, H, W] in [0, 1]. Geometry is left alone (flips live in datasets.flip_sample), so grasp labels
are untouched. Every draw comes from the caller's torch.Generator: a seed gives the same images.
"""
from __future__ import annotations

import dataclasses

import torch
import torch.nn.functional as F


@dataclasses.dataclass(frozen=True)
class Photometric:
    brightness: float = 0.35   # multiplicative, 1 +- this
    contrast: float = 0.35     # around the image mean, 1 +- this
    saturation: float = 0.5    # blend with grey, 1 +- this
    channel_gain: float = 0.12  # per-channel gain, 1 +- this (white balance, tinted light)
    gamma: float = 0.3         # exponent in [1 - g, 1 + g]
    noise_max: float = 0.03    # Gaussian noise sigma, uniform in [0, noise_max]
    blur_p: float = 0.3        # probability of a Gaussian blur
    blur_sigma_max: float = 1.2
    grey_p: float = 0.05       # probability of a greyscale image (a mono camera)


def _uniform(gen: torch.Generator, lo: float, hi: float, shape=()) -> torch.Tensor:
    return lo + (hi - lo) * torch.rand(shape, generator=gen)


def _blur(img: torch.Tensor, sigma: float) -> torch.Tensor:
    radius = max(1, int(round(2.5 * sigma)))
    x = torch.arange(-radius, radius + 1, dtype=img.dtype)
    k = torch.exp(-(x * x) / (2 * sigma * sigma))
    k = k / k.sum()
    c = img.shape[0]
    out = F.conv2d(F.pad(img.unsqueeze(0), (radius, radius, 0, 0), mode="replicate"),
                   k.view(1, 1, 1, -1).repeat(c, 1, 1, 1), groups=c)
    out = F.conv2d(F.pad(out, (0, 0, radius, radius), mode="replicate"),
                   k.view(1, 1, -1, 1).repeat(c, 1, 1, 1), groups=c)
    return out.squeeze(0)


def photometric(img: torch.Tensor, gen: torch.Generator, p: Photometric = Photometric()) -> torch.Tensor:
    """A new tensor; `img` is not modified."""
    out = img * _uniform(gen, 1 - p.brightness, 1 + p.brightness)
    out = out * _uniform(gen, 1 - p.channel_gain, 1 + p.channel_gain, (3, 1, 1))
    mean = out.mean()
    out = (out - mean) * _uniform(gen, 1 - p.contrast, 1 + p.contrast) + mean
    grey = (0.299 * out[0] + 0.587 * out[1] + 0.114 * out[2]).unsqueeze(0)
    if float(torch.rand((), generator=gen)) < p.grey_p:
        out = grey.expand(3, -1, -1).clone()
    else:
        out = grey + (out - grey) * _uniform(gen, 1 - p.saturation, 1 + p.saturation)
    out = out.clamp(0, 1) ** _uniform(gen, 1 - p.gamma, 1 + p.gamma)
    if float(torch.rand((), generator=gen)) < p.blur_p:
        out = _blur(out, float(_uniform(gen, 0.3, p.blur_sigma_max)))
    sigma = float(_uniform(gen, 0.0, p.noise_max))
    if sigma > 0:
        out = out + sigma * torch.randn(out.shape, generator=gen)
    return out.clamp(0, 1)
