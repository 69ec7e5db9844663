"""Settle dropped objects on the table with Blender's rigid-body simulation (Bullet).

The simulation steps frame by frame from frame 1 (the point cache only advances sequentially);
the final poses are then frozen: the rigid-body world is removed and each object keeps its settled
transform, so rendering several views never re-simulates. Same inputs, same result: Bullet runs
single-threaded and deterministically.
"""
from __future__ import annotations

import math

import bpy
import numpy as np

from .build import MM, from_blender_matrix, to_blender_matrix

FPS = 24
SUBSTEPS = 10          # 240 Hz: small objects (8 mm markers) neither tunnel nor jitter
SOLVER_ITERATIONS = 20
MARGIN_M = 0.0005      # Bullet's default 40 mm margin would float 30 mm objects visibly

# Effective densities, kg/m^3, of the solid each mesh encloses (a can's mesh is full, a mug's
# is only its wall).
_DENSITY = {"cardboard": 250, "metal": 900, "plastic": 500, "ceramic": 2000, "fruit": 950,
            "rubber": 400}


def _add_rigid_body(obj, kind: str, shape: str) -> None:
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.ops.rigidbody.object_add(type=kind)
    obj.select_set(False)
    rb = obj.rigid_body
    rb.collision_shape = shape
    rb.use_margin = True
    rb.collision_margin = MARGIN_M
    rb.friction = 0.7
    rb.restitution = 0.05
    rb.linear_damping = 0.1
    rb.angular_damping = 0.3  # lets long curved objects stop rocking within a second


def settle(table_obj, objects, seconds: float) -> dict:
    """objects: {id: (bpy object, Part)}. -> {id: settled 4x4 world pose in mm} of the objects
    that stayed on the table (the others are deleted from the scene)."""
    scene = bpy.context.scene
    bpy.ops.rigidbody.world_add()
    world = scene.rigidbody_world
    world.substeps_per_frame = SUBSTEPS
    world.solver_iterations = SOLVER_ITERATIONS
    frames = max(2, math.ceil(seconds * FPS))
    scene.render.fps = FPS
    scene.frame_start, scene.frame_end = 1, frames
    world.point_cache.frame_start, world.point_cache.frame_end = 1, frames
    _add_rigid_body(table_obj, "PASSIVE", "BOX")
    for obj, part in objects.values():
        _add_rigid_body(obj, "ACTIVE", "CONVEX_HULL" if part.convex else "MESH")
        volume_m3 = abs(part.mesh.signed_volume()) * MM ** 3
        obj.rigid_body.mass = max(0.005, volume_m3 * _DENSITY[part.material])
    for frame in range(1, frames + 1):
        scene.frame_set(frame)
    poses = {i: from_blender_matrix(obj.matrix_world) for i, (obj, _) in objects.items()}
    bpy.ops.rigidbody.world_remove()
    settled = {}
    for i, (obj, _) in objects.items():
        p = poses[i]
        if p[2, 3] < -20.0 or np.hypot(p[0, 3], p[1, 3]) > 900.0:  # fell off the table
            bpy.data.objects.remove(obj)
            continue
        obj.matrix_world = to_blender_matrix(p)
        settled[i] = p
    return settled
