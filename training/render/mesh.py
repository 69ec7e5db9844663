"""Closed triangle meshes in millimetres and the primitives the object families are built from.

Faces wind counter-clockwise seen from outside, so the right-hand normal points out of the solid;
the antipodal sampler relies on that to tell the surface a ray leaves through.
"""
from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass
class Mesh:
    vertices: np.ndarray  # [V, 3] float64, mm
    faces: np.ndarray     # [F, 3] int64, CCW from outside

    def __post_init__(self):
        self.vertices = np.asarray(self.vertices, dtype=np.float64).reshape(-1, 3)
        self.faces = np.asarray(self.faces, dtype=np.int64).reshape(-1, 3)

    @property
    def triangles(self) -> np.ndarray:
        """[F, 3, 3] corner coordinates."""
        return self.vertices[self.faces]

    def face_normals(self) -> np.ndarray:
        t = self.triangles
        n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        length = np.linalg.norm(n, axis=1, keepdims=True)
        return n / np.maximum(length, 1e-300)

    def face_areas(self) -> np.ndarray:
        t = self.triangles
        return 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)

    def signed_volume(self) -> float:
        """Positive for a closed mesh with outward normals (divergence theorem)."""
        t = self.triangles
        return float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.vertices.min(axis=0), self.vertices.max(axis=0)

    def transformed(self, matrix: np.ndarray) -> "Mesh":
        """The mesh moved by a 4x4 rigid (or scaling) transform."""
        m = np.asarray(matrix, dtype=np.float64)
        return Mesh(self.vertices @ m[:3, :3].T + m[:3, 3], self.faces.copy())

    def translated(self, offset) -> "Mesh":
        return Mesh(self.vertices + np.asarray(offset, dtype=np.float64), self.faces.copy())

    def sample_surface(self, count: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """`count` points uniform over the area and the normals of their faces."""
        areas = self.face_areas()
        total = areas.sum()
        if not total > 0:
            raise ValueError("mesh has no area to sample")
        tri = rng.choice(len(areas), size=count, p=areas / total)
        r1, r2 = rng.random(count), rng.random(count)
        s = np.sqrt(r1)  # uniform barycentric weights (Turk 1990)
        w0, w1, w2 = 1 - s, s * (1 - r2), s * r2
        t = self.triangles[tri]
        points = w0[:, None] * t[:, 0] + w1[:, None] * t[:, 1] + w2[:, None] * t[:, 2]
        return points, self.face_normals()[tri]


def merge(meshes) -> Mesh:
    """One mesh holding all parts (overlapping closed parts render and grasp as their union)."""
    verts, faces, base = [], [], 0
    for m in meshes:
        verts.append(m.vertices)
        faces.append(m.faces + base)
        base += len(m.vertices)
    return Mesh(np.concatenate(verts), np.concatenate(faces))


def box(sx: float, sy: float, sz: float) -> Mesh:
    """Axis-aligned box centred on the origin."""
    x, y, z = sx / 2, sy / 2, sz / 2
    v = np.array([[-x, -y, -z], [x, -y, -z], [x, y, -z], [-x, y, -z],
                  [-x, -y, z], [x, -y, z], [x, y, z], [-x, y, z]])
    f = [[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
         [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]]
    return Mesh(v, f)


def lathe(profile, segments: int = 32, closed_loop: bool = False) -> Mesh:
    """Revolve a (radius, z) profile about the z axis.

    An open profile must start and end on the axis (radius 0) and run so that the solid lies on
    its left when walked with z up and r to the right (bottom centre -> outside -> top centre);
    a closed loop (a ring such as a tape roll) is walked counter-clockwise in the (r, z) plane.
    """
    p = np.asarray(profile, dtype=np.float64).reshape(-1, 2)
    if len(p) < 2 or (p[:, 0] < 0).any():
        raise ValueError("lathe profile needs >= 2 points with radius >= 0")
    if not closed_loop and (p[0, 0] != 0 or p[-1, 0] != 0):
        raise ValueError("an open lathe profile must start and end on the axis")
    ang = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    c, s = np.cos(ang), np.sin(ang)
    verts, index = [], []
    for r, z in p:
        if r == 0:  # a pole: one vertex, not a ring of coincident ones
            index.append(np.full(segments, len(verts)))
            verts.append((0.0, 0.0, z))
        else:
            index.append(np.arange(len(verts), len(verts) + segments))
            verts.extend(zip(r * c, r * s, np.full(segments, z)))
    rows = range(len(p)) if closed_loop else range(len(p) - 1)
    faces = []
    for i in rows:
        a, b = index[i], index[(i + 1) % len(p)]
        a1, b1 = np.roll(a, -1), np.roll(b, -1)
        # Walking the profile upward with the angle increasing keeps the outward normal on the
        # profile's right-hand (outer) side.
        quad = [np.stack([a, a1, b1], 1), np.stack([a, b1, b], 1)]
        for tri in quad:
            keep = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
            faces.append(tri[keep])
    return Mesh(np.array(verts), np.concatenate(faces))


def cylinder(radius: float, height: float, segments: int = 32) -> Mesh:
    """Standing cylinder, base on z = 0."""
    return lathe([(0, 0), (radius, 0), (radius, height), (0, height)], segments)


def sphere(radius: float, rings: int = 12, segments: int = 24) -> Mesh:
    """Centred on the origin."""
    phi = np.linspace(-np.pi / 2, np.pi / 2, rings + 1)
    prof = np.stack([radius * np.cos(phi), radius * np.sin(phi)], 1)
    prof[[0, -1], 0] = 0.0
    return lathe(prof, segments)


def sweep(path, radii, segments: int = 16, squash: float = 1.0) -> Mesh:
    """A tube along a polyline `path` [N, 3] with per-point radii, capped by poles at both ends.

    `squash` < 1 flattens the section along the path's binormal (spoon handles, bananas).
    """
    path = np.asarray(path, dtype=np.float64).reshape(-1, 3)
    radii = np.broadcast_to(np.asarray(radii, dtype=np.float64), (len(path),))
    if len(path) < 2:
        raise ValueError("sweep needs a path of >= 2 points")
    tangent = np.gradient(path, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    # A fixed reference direction, not a Frenet frame: the section must not twist on flat curves.
    ref = np.array([0.0, 0.0, 1.0])
    if np.abs(tangent @ ref).max() > 0.9:
        ref = np.array([0.0, 1.0, 0.0])
    normal = np.cross(ref, tangent)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    binormal = np.cross(tangent, normal)  # (normal, binormal, tangent) is right-handed
    ang = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring = (np.cos(ang)[None, :, None] * normal[:, None, :]
            + squash * np.sin(ang)[None, :, None] * binormal[:, None, :])
    rings = path[:, None, :] + radii[:, None, None] * ring          # [N, S, 3]
    verts = np.concatenate([rings.reshape(-1, 3), path[[0, -1]]])
    n, s = len(path), segments
    start, end = n * s, n * s + 1
    faces = []
    for i in range(n - 1):
        a = i * s + np.arange(s)
        b = a + s
        a1, b1 = i * s + (np.arange(s) + 1) % s, (i + 1) * s + (np.arange(s) + 1) % s
        faces += [np.stack([a, b1, b], 1), np.stack([a, a1, b1], 1)]
    first, last = np.arange(s), (n - 1) * s + np.arange(s)
    faces.append(np.stack([np.full(s, start), first, np.roll(first, -1)], 1)[:, [0, 2, 1]])
    faces.append(np.stack([np.full(s, end), last, np.roll(last, -1)], 1))
    return Mesh(verts, np.concatenate(faces))


def flipped(mesh: Mesh) -> Mesh:
    return Mesh(mesh.vertices.copy(), mesh.faces[:, [0, 2, 1]])


def rotation_matrix(axis, angle: float) -> np.ndarray:
    """3x3 rotation about a unit axis (Rodrigues)."""
    k = np.asarray(axis, dtype=np.float64)
    k = k / np.linalg.norm(k)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx


def pose_matrix(rotation: np.ndarray, translation) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = rotation
    m[:3, 3] = translation
    return m
