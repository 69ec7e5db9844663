"""Anchors and box coding, written out so that detect/ can reproduce them exactly."""
from __future__ import annotations

import math

import torch

from .config import DetectorConfig


def cell_anchors(cfg: DetectorConfig) -> torch.Tensor:
    """[A, 4] anchors around (0, 0): for size in sizes, for ratio in ratios."""
    rows = []
    for size in cfg.anchor_sizes:
        for ratio in cfg.anchor_ratios:
            w = size * math.sqrt(ratio)
            h = size / math.sqrt(ratio)
            rows.append([-w / 2, -h / 2, w / 2, h / 2])
    return torch.tensor(rows, dtype=torch.float32)


def grid_anchors(cfg: DetectorConfig, feat_h: int, feat_w: int) -> torch.Tensor:
    """[feat_h * feat_w * A, 4], ordered (y, x, a) to match the permuted RPN outputs."""
    s = cfg.feature_stride
    ys = (torch.arange(feat_h, dtype=torch.float32) + 0.5) * s
    xs = (torch.arange(feat_w, dtype=torch.float32) + 0.5) * s
    cy, cx = torch.meshgrid(ys, xs, indexing="ij")
    shifts = torch.stack([cx, cy, cx, cy], dim=-1).reshape(-1, 1, 4)
    return (shifts + cell_anchors(cfg).reshape(1, -1, 4)).reshape(-1, 4)


def encode(boxes: torch.Tensor, anchors: torch.Tensor, weights) -> torch.Tensor:
    wx, wy, ww, wh = weights
    aw = anchors[:, 2] - anchors[:, 0]
    ah = anchors[:, 3] - anchors[:, 1]
    ax = anchors[:, 0] + 0.5 * aw
    ay = anchors[:, 1] + 0.5 * ah
    bw = boxes[:, 2] - boxes[:, 0]
    bh = boxes[:, 3] - boxes[:, 1]
    bx = boxes[:, 0] + 0.5 * bw
    by = boxes[:, 1] + 0.5 * bh
    return torch.stack([wx * (bx - ax) / aw, wy * (by - ay) / ah,
                        ww * torch.log(bw / aw), wh * torch.log(bh / ah)], dim=1)


def decode(deltas: torch.Tensor, anchors: torch.Tensor, weights, clip: float) -> torch.Tensor:
    wx, wy, ww, wh = weights
    aw = anchors[:, 2] - anchors[:, 0]
    ah = anchors[:, 3] - anchors[:, 1]
    ax = anchors[:, 0] + 0.5 * aw
    ay = anchors[:, 1] + 0.5 * ah
    dx = deltas[:, 0] / wx
    dy = deltas[:, 1] / wy
    dw = (deltas[:, 2] / ww).clamp(max=clip)
    dh = (deltas[:, 3] / wh).clamp(max=clip)
    cx = dx * aw + ax
    cy = dy * ah + ay
    w = torch.exp(dw) * aw
    h = torch.exp(dh) * ah
    return torch.stack([cx - 0.5 * w, cy - 0.5 * h, cx + 0.5 * w, cy + 0.5 * h], dim=1)


def clip_to_image(boxes: torch.Tensor, height: int, width: int) -> torch.Tensor:
    x = boxes[:, 0::2].clamp(0, width)
    y = boxes[:, 1::2].clamp(0, height)
    return torch.stack([x[:, 0], y[:, 0], x[:, 1], y[:, 1]], dim=1)
