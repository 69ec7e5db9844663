"""Pinhole camera in the OpenCV convention: camera x right, y down, z forward (depth).

Pixel coordinates are continuous: pixel (i, j) covers [i, i + 1) x [j, j + 1), its centre is
(i + 0.5, j + 0.5); the same convention as training/detector (a flip maps x to W - x).
"""
from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass
class Camera:
    K: np.ndarray             # [3, 3] intrinsics at (width, height)
    world_to_cam: np.ndarray  # [4, 4] rigid
    width: int
    height: int

    def __post_init__(self):
        self.K = np.asarray(self.K, dtype=np.float64)
        self.world_to_cam = np.asarray(self.world_to_cam, dtype=np.float64)

    @property
    def rotation(self) -> np.ndarray:
        return self.world_to_cam[:3, :3]

    @property
    def position(self) -> np.ndarray:
        """Camera centre in world coordinates."""
        return -self.rotation.T @ self.world_to_cam[:3, 3]

    def to_camera(self, points_world) -> np.ndarray:
        p = np.asarray(points_world, dtype=np.float64).reshape(-1, 3)
        return p @ self.rotation.T + self.world_to_cam[:3, 3]

    def project(self, points_world) -> tuple[np.ndarray, np.ndarray]:
        """-> (uv [N, 2] continuous pixels, z [N] depth along the optical axis)."""
        pc = self.to_camera(points_world)
        z = pc[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = (pc[:, :2] / z[:, None]) * self.K[[0, 1], [0, 1]] + self.K[:2, 2]
        return uv, z

    def pixel_rays(self) -> tuple[np.ndarray, np.ndarray]:
        """World rays through every pixel centre, row-major; a direction's camera z is 1, so a
        hit's ray parameter t is its depth."""
        j, i = np.mgrid[0:self.height, 0:self.width]
        pix = np.stack([i.ravel() + 0.5, j.ravel() + 0.5, np.ones(i.size)], axis=1)
        d_cam = pix @ np.linalg.inv(self.K).T
        d_world = d_cam @ self.rotation  # R^T d for each row
        return np.broadcast_to(self.position, d_world.shape), d_world

    def scaled(self, factor: float) -> "Camera":
        """The same camera at factor x the resolution (continuous coordinates scale exactly)."""
        K = self.K.copy()
        K[:2] *= factor
        return Camera(K, self.world_to_cam.copy(), round(self.width * factor),
                      round(self.height * factor))


def look_at(eye, target, roll: float = 0.0) -> np.ndarray:
    """world->camera 4x4 for a camera at `eye` looking at `target`, rolled by `roll` radians about
    its optical axis; at roll 0 image x follows the world x axis as closely as it can."""
    eye = np.asarray(eye, dtype=np.float64)
    z = np.asarray(target, dtype=np.float64) - eye
    z /= np.linalg.norm(z)
    ref = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = ref - z * (ref @ z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    c, s = np.cos(roll), np.sin(roll)
    x, y = c * x + s * y, -s * x + c * y
    m = np.eye(4)
    m[:3, :3] = np.stack([x, y, z])
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def intrinsics(fx: float, fy: float, cx: float, cy: float) -> np.ndarray:
    return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])


def depth_and_labels(camera: Camera, caster) -> tuple[np.ndarray, np.ndarray]:
    """Per-pixel depth (mm, inf where nothing is hit) and label from a SceneCaster-like caster."""
    o, d = camera.pixel_rays()
    t, label = caster.cast(o, d)
    shape = (camera.height, camera.width)
    return t.reshape(shape), label.reshape(shape)
