"""Nearest-hit ray casting against triangles in numpy (vectorised Moller-Trumbore).

The reference caster for the tests and for tools that run without Blender; inside Blender the same
interface is served by mathutils.bvhtree (blender/bvh_caster.py), which is far faster.
"""
from __future__ import annotations

import numpy as np

from .mesh import Mesh

# Rays x triangles evaluated per numpy step: ~100 MB of float64 temporaries at 2M pairs.
_PAIRS_PER_STEP = 2_000_000


class TriangleCaster:
    """cast(origins [N,3], dirs [N,3]) -> (t [N], face [N]): the nearest hit at t > t_min along
    each (not necessarily unit) direction, or (inf, -1)."""

    def __init__(self, mesh: Mesh):
        tri = mesh.triangles
        if len(tri) == 0:
            raise ValueError("cannot cast rays against a mesh without faces")
        self.v0 = tri[:, 0]
        self.e1 = tri[:, 1] - tri[:, 0]
        self.e2 = tri[:, 2] - tri[:, 0]
        self.lo, self.hi = mesh.bounds()

    def _hits_box(self, o: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Slab test against the mesh's bounds, so rays that miss it skip the triangles."""
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / d
            t0 = (self.lo - 1e-6 - o) * inv
            t1 = (self.hi + 1e-6 - o) * inv
        t0 = np.where(np.isnan(t0), -np.inf, t0)
        t1 = np.where(np.isnan(t1), np.inf, t1)
        near = np.minimum(t0, t1).max(axis=1)
        far = np.maximum(t0, t1).min(axis=1)
        return (far >= np.maximum(near, 0.0))

    def cast(self, origins, dirs, t_min: float = 1e-6):
        o = np.asarray(origins, dtype=np.float64).reshape(-1, 3)
        d = np.asarray(dirs, dtype=np.float64).reshape(-1, 3)
        t_best = np.full(len(o), np.inf)
        f_best = np.full(len(o), -1, dtype=np.int64)
        todo = np.flatnonzero(self._hits_box(o, d))
        step = max(1, _PAIRS_PER_STEP // len(self.v0))
        for start in range(0, len(todo), step):
            idx = todo[start:start + step]
            t, f = self._cast_block(o[idx], d[idx], t_min)
            t_best[idx], f_best[idx] = t, f
        return t_best, f_best

    def _cast_block(self, o, d, t_min):
        p = np.cross(d[:, None, :], self.e2[None])                  # [R, F, 3]
        det = np.einsum("fk,rfk->rf", self.e1, p)
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = o[:, None, :] - self.v0[None]
        u = np.einsum("rfk,rfk->rf", s, p) * inv
        q = np.cross(s, self.e1[None])
        v = np.einsum("rk,rfk->rf", d, q) * inv
        t = np.einsum("fk,rfk->rf", self.e2, q) * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > t_min)
        t = np.where(hit, t, np.inf)
        f = np.argmin(t, axis=1)
        t_min_hit = t[np.arange(len(o)), f]
        return t_min_hit, np.where(np.isfinite(t_min_hit), f, -1)


class SceneCaster:
    """Nearest hit over several meshes, each with an integer label (object id, 0 for background):
    cast() -> (t [N], label [N]; -1 where nothing is hit)."""

    def __init__(self, meshes, labels):
        if len(meshes) != len(labels):
            raise ValueError("one label per mesh")
        self.parts = [(TriangleCaster(m), int(lab)) for m, lab in zip(meshes, labels)]

    def cast(self, origins, dirs):
        o = np.asarray(origins, dtype=np.float64).reshape(-1, 3)
        t_best = np.full(len(o), np.inf)
        lab = np.full(len(o), -1, dtype=np.int64)
        for caster, label in self.parts:
            t, _ = caster.cast(o, dirs)
            closer = t < t_best
            t_best[closer], lab[closer] = t[closer], label
        return t_best, lab
