"""Grasp rectangles: Cornell corners <-> (cx, cy, w, h, angle), angle bins, boxes.

Conventions (the same as sim/ and detect/):
- image axes x right, y down; angle in radians in [-pi/2, pi/2) is the direction of the opening;
- Cornell corners p0..p3: p0->p1 runs along the opening (length w), p1->p2 along a plate (h);
- the detector's box for a grasp is the unrotated rectangle (cx -+ w/2, cy -+ h/2); its class is
  1 + the angle bin, bin k covering [-90 + k*180/R, -90 + (k+1)*180/R) degrees.
"""
from __future__ import annotations

import math

import numpy as np


def wrap_half_turn(angle):
    return (np.asarray(angle) + math.pi / 2) % math.pi - math.pi / 2


def corners_to_grasps(corners: np.ndarray) -> np.ndarray:
    """[N, 4, 2] corners -> [N, 5] (cx, cy, w, h, angle)."""
    corners = np.asarray(corners, dtype=np.float64).reshape(-1, 4, 2)
    centre = corners.mean(axis=1)
    along = corners[:, 1] - corners[:, 0]
    across = corners[:, 2] - corners[:, 1]
    w = np.hypot(along[:, 0], along[:, 1])
    h = np.hypot(across[:, 0], across[:, 1])
    angle = wrap_half_turn(np.arctan2(along[:, 1], along[:, 0]))
    return np.stack([centre[:, 0], centre[:, 1], w, h, angle], axis=1)


def grasps_to_corners(grasps: np.ndarray) -> np.ndarray:
    """[N, 5] -> [N, 4, 2] in the Cornell order."""
    g = np.asarray(grasps, dtype=np.float64).reshape(-1, 5)
    c = g[:, :2]
    u = np.stack([np.cos(g[:, 4]), np.sin(g[:, 4])], axis=1)
    v = np.stack([-u[:, 1], u[:, 0]], axis=1)
    hu = 0.5 * g[:, 2:3] * u
    hv = 0.5 * g[:, 3:4] * v
    return np.stack([c - hu - hv, c + hu - hv, c + hu + hv, c - hu + hv], axis=1)


def angle_to_bin(angle, num_bins: int):
    a = wrap_half_turn(angle)
    k = np.floor((a + math.pi / 2) / (math.pi / num_bins)).astype(np.int64)
    return np.clip(k, 0, num_bins - 1)


def bin_to_angle(k, num_bins: int):
    return -math.pi / 2 + (np.asarray(k, dtype=np.float64) + 0.5) * math.pi / num_bins


def grasps_to_boxes(grasps: np.ndarray) -> np.ndarray:
    g = np.asarray(grasps, dtype=np.float64).reshape(-1, 5)
    return np.stack([g[:, 0] - g[:, 2] / 2, g[:, 1] - g[:, 3] / 2,
                     g[:, 0] + g[:, 2] / 2, g[:, 1] + g[:, 3] / 2], axis=1)


def parse_cornell_text(text: str) -> np.ndarray:
    """Cornell cpos text -> [N, 4, 2]; rectangles with a NaN coordinate are dropped."""
    rows = []
    for line_no, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        parts = line.split()
        if len(parts) != 2:
            raise ValueError(f"cornell rectangles: line {line_no} is not two numbers: {line!r}")
        try:
            rows.append((float(parts[0]), float(parts[1])))
        except ValueError as e:
            raise ValueError(f"cornell rectangles: line {line_no} malformed: {line!r}") from e
    if len(rows) % 4:
        raise ValueError(f"cornell rectangles: {len(rows)} points is not a multiple of 4")
    pts = np.asarray(rows, dtype=np.float64).reshape(-1, 4, 2)
    keep = ~np.isnan(pts).any(axis=(1, 2))
    return pts[keep]


def format_cornell_text(corners: np.ndarray) -> str:
    return "".join(f"{x:.3f} {y:.3f}\n" for x, y in np.asarray(corners).reshape(-1, 2))
