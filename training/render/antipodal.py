"""Antipodal parallel-jaw grasps of one closed mesh, found by casting rays through the solid.

A surface point p with outward normal n is one contact; a ray from just inside p along a direction
d inside p's friction cone (around -n) leaves the solid at q, the other contact. The pair is a
force-closure grasp when d also lies in q's friction cone (q's outward normal within atan(mu) of
d) and the span |pq| fits the jaws. Points on a surface buried inside another part of the same
mesh (a handle's root inside a mug's wall) are discarded: a ray leaving such a point exits a solid
before it enters one.

The caster is anything with cast(origins, dirs) -> (t, face) over this mesh's faces:
raycast.TriangleCaster in numpy or the BVH caster inside Blender.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .gripper import Gripper
from .mesh import Mesh

_EPS_MM = 0.05  # start rays this far inside the surface so they cannot hit their own face


@dataclasses.dataclass
class Grasps3D:
    centre: np.ndarray   # [N, 3] mm, midpoint of the contacts
    axis: np.ndarray     # [N, 3] unit, from contact p to contact q
    width: np.ndarray    # [N] contact span, mm
    quality: np.ndarray  # [N] min over both contacts of cos(axis, contact normal); 1 is ideal

    def __len__(self):
        return len(self.width)

    @staticmethod
    def empty() -> "Grasps3D":
        return Grasps3D(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), np.zeros(0))

    def subset(self, keep) -> "Grasps3D":
        return Grasps3D(self.centre[keep], self.axis[keep], self.width[keep], self.quality[keep])


def _cone_directions(axis: np.ndarray, half_angle: float, rng: np.random.Generator) -> np.ndarray:
    """Directions uniform over the spherical cap of `half_angle` around each unit `axis` row."""
    n = len(axis)
    cos_t = 1.0 - rng.random(n) * (1.0 - np.cos(half_angle))
    sin_t = np.sqrt(np.maximum(0.0, 1.0 - cos_t ** 2))
    phi = rng.random(n) * 2 * np.pi
    ref = np.where(np.abs(axis[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    u = np.cross(axis, ref)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(axis, u)
    return (cos_t[:, None] * axis + sin_t[:, None] * (np.cos(phi)[:, None] * u
                                                      + np.sin(phi)[:, None] * v))


def _exterior(caster, normals, points, dirs) -> np.ndarray:
    """True where a ray leaving `points` along `dirs` does not exit a solid first."""
    _, face = caster.cast(points + _EPS_MM * dirs, dirs)
    exits = (face >= 0) & (np.einsum("ij,ij->i", normals[np.maximum(face, 0)], dirs) > 0)
    return ~exits


def antipodal_grasps(mesh: Mesh, caster, gripper: Gripper, rng: np.random.Generator,
                     samples: int = 1500) -> Grasps3D:
    if len(mesh.faces) == 0:
        return Grasps3D.empty()
    normals = mesh.face_normals()
    p, n = mesh.sample_surface(samples, rng)
    # A quarter of the cone: p's own cone test keeps a wide margin, q's test decides, and grasps
    # across parallel faces stay within 6 deg of the faces' normal.
    d = _cone_directions(-n, 0.25 * np.arctan(gripper.friction), rng)
    t, face = caster.cast(p - _EPS_MM * n, d)
    hit = face >= 0
    p, n, d, t, face = p[hit], n[hit], d[hit], t[hit], face[hit]
    q = p - _EPS_MM * n + t[:, None] * d
    n_q = normals[face]
    cos_p = -np.einsum("ij,ij->i", n, d)
    cos_q = np.einsum("ij,ij->i", n_q, d)
    width = np.linalg.norm(q - p, axis=1)
    ok = ((cos_q >= gripper.cone_cos) & (width >= gripper.min_contact_mm)
          & (width <= gripper.max_contact_mm))
    idx = np.flatnonzero(ok)
    if len(idx):
        outside = (_exterior(caster, normals, p[idx], n[idx])
                   & _exterior(caster, normals, q[idx], d[idx]))
        idx = idx[outside]
    axis = (q[idx] - p[idx]) / width[idx, None]
    return Grasps3D(centre=0.5 * (p[idx] + q[idx]), axis=axis, width=width[idx],
                    quality=np.minimum(cos_p[idx], cos_q[idx]))
