"""Ray casters backed by mathutils.bvhtree, with the contracts of raycast.TriangleCaster and
raycast.SceneCaster (t in units of the direction's length), so that the numpy label code runs
unchanged inside Blender at BVH speed (76,800 depth rays in about a second)."""
from __future__ import annotations

import numpy as np
from mathutils import Vector
from mathutils.bvhtree import BVHTree

from ..mesh import merge


class BVHCaster:
    """cast(origins, dirs, t_min) -> (t, face) over one mesh (mm)."""

    def __init__(self, mesh):
        self.tree = BVHTree.FromPolygons(mesh.vertices.tolist(), mesh.faces.tolist(),
                                         all_triangles=True)

    def cast(self, origins, dirs, t_min: float = 1e-6):
        o = np.asarray(origins, dtype=np.float64).reshape(-1, 3)
        d = np.asarray(dirs, dtype=np.float64).reshape(-1, 3)
        length = np.linalg.norm(d, axis=1)
        t = np.full(len(o), np.inf)
        face = np.full(len(o), -1, dtype=np.int64)
        ray_cast = self.tree.ray_cast
        for i in range(len(o)):
            unit = Vector(d[i] / length[i])
            start = Vector(o[i])
            _, _, index, dist = ray_cast(start, unit)
            if index is not None and dist / length[i] <= t_min:
                # A hit at the origin itself: continue just past it.
                _, _, index, dist2 = ray_cast(start + unit * (t_min * length[i]), unit)
                dist = None if index is None else dist2 + t_min * length[i]
            if index is not None:
                t[i], face[i] = dist / length[i], index
        return t, face


class BVHSceneCaster:
    """cast(origins, dirs) -> (t, label) over several meshes, each with an integer label."""

    def __init__(self, meshes, labels):
        if len(meshes) != len(labels):
            raise ValueError("one label per mesh")
        self.caster = BVHCaster(merge(meshes))
        self.face_label = np.concatenate([np.full(len(m.faces), int(lab), np.int64)
                                          for m, lab in zip(meshes, labels)])

    def cast(self, origins, dirs):
        t, face = self.caster.cast(origins, dirs)
        return t, np.where(face >= 0, self.face_label[np.maximum(face, 0)], -1)
