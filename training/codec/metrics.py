"""Image quality metrics: PSNR, SSIM and MS-SSIM (Wang et al. 2003), one torch implementation.

Gaussian window 11, σ 1.5, K1 0.01, K2 0.03, data range 1. MS-SSIM uses the standard five weights;
images too small for five scales use as many as fit (smallest scale ≥ 11 px), weights renormalised.
MS-SSIM on luma (the usual convention of codec papers) is the same MS-SSIM on BT.601 Y' =
0.299 R + 0.587 G + 0.114 B, computed in floating point from the uint8 RGB values (not rounded).
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F

_WEIGHTS = (0.0448, 0.2856, 0.3001, 0.2363, 0.1333)


def _window(channels: int, dtype, device) -> torch.Tensor:
    x = torch.arange(11, dtype=dtype, device=device) - 5
    g = torch.exp(-(x**2) / (2 * 1.5**2))
    g = g / g.sum()
    return (g[:, None] * g[None, :]).expand(channels, 1, 11, 11).contiguous()


def _ssim_parts(x: torch.Tensor, y: torch.Tensor):
    c = x.shape[1]
    w = _window(c, x.dtype, x.device)
    mu_x = F.conv2d(x, w, groups=c)
    mu_y = F.conv2d(y, w, groups=c)
    sxx = F.conv2d(x * x, w, groups=c) - mu_x**2
    syy = F.conv2d(y * y, w, groups=c) - mu_y**2
    sxy = F.conv2d(x * y, w, groups=c) - mu_x * mu_y
    c1, c2 = 0.01**2, 0.03**2
    cs = (2 * sxy + c2) / (sxx + syy + c2)
    lum = (2 * mu_x * mu_y + c1) / (mu_x**2 + mu_y**2 + c1)
    return (lum * cs).flatten(1).mean(1), cs.flatten(1).mean(1)


def ssim(x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
    """Per-image SSIM of [N, C, H, W] tensors in [0, 1]."""
    return _ssim_parts(x, y)[0]


def ms_ssim(x: torch.Tensor, y: torch.Tensor, max_levels: int = 5) -> torch.Tensor:
    """Per-image MS-SSIM of [N, C, H, W] tensors in [0, 1] (H, W ≥ 11)."""
    side = min(x.shape[-2:])
    levels = max(1, min(max_levels, int(np.floor(np.log2(side / 11))) + 1))
    weights = torch.tensor(_WEIGHTS[:levels], dtype=x.dtype, device=x.device)
    weights = weights / weights.sum()
    values = []
    for level in range(levels):
        s, cs = _ssim_parts(x, y)
        if level == levels - 1:
            values.append(s.clamp_min(1e-6))
        else:
            values.append(cs.clamp_min(1e-6))
            x = F.avg_pool2d(x, 2)
            y = F.avg_pool2d(y, 2)
    return torch.prod(torch.stack(values, 1) ** weights[None, :], dim=1)


def psnr_u8(a: np.ndarray, b: np.ndarray) -> float:
    mse = float(((a.astype(np.float64) - b.astype(np.float64)) ** 2).mean())
    return float("inf") if mse == 0 else 10 * np.log10(255.0**2 / mse)


_BT601 = (0.299, 0.587, 0.114)


def luma(rgb: np.ndarray) -> np.ndarray:
    """BT.601 Y' of a uint8 RGB [H, W, 3] image: float64 [H, W] on the [0, 255] scale."""
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"rgb: expected [H, W, 3], got shape {rgb.shape}")
    return rgb.astype(np.float64) @ np.array(_BT601)


def to_tensor(rgb: np.ndarray) -> torch.Tensor:
    return torch.tensor(np.ascontiguousarray(rgb), dtype=torch.float64).permute(2, 0, 1)[None] / 255.0


def quality_u8(ref: np.ndarray, test: np.ndarray) -> dict:
    """PSNR, SSIM, MS-SSIM (RGB) and MS-SSIM on luma (BT.601 Y') of two uint8 RGB images."""
    if ref.shape != test.shape:
        raise ValueError(f"test: shape {test.shape} differs from ref's {ref.shape}")
    a, b = to_tensor(ref), to_tensor(test)
    ya = torch.from_numpy(luma(ref))[None, None] / 255.0
    yb = torch.from_numpy(luma(test))[None, None] / 255.0
    with torch.no_grad():
        return {"psnr": psnr_u8(ref, test), "ssim": float(ssim(a, b)[0]),
                "ms_ssim": float(ms_ssim(a, b)[0]), "ms_ssim_luma": float(ms_ssim(ya, yb)[0])}
