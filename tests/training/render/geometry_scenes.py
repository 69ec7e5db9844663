"""Known-geometry scenes labelled by the numpy pipeline: a table, objects, a camera 600 mm up."""
import numpy as np

from training.render import antipodal, camera as C, labels, mesh as M, raycast
from training.render.gripper import DEFAULT as GRIPPER

HEIGHT_MM = 600.0
FOCAL_PX = 300.0  # at 320x240 (600 at 640x480)


def table() -> M.Mesh:
    """A 1 m slab whose top is z = 0."""
    return M.box(1000, 1000, 20).translated([0, 0, -10])


def top_down_camera() -> C.Camera:
    K = C.intrinsics(FOCAL_PX, FOCAL_PX, 160.0, 120.0)
    return C.Camera(K, C.look_at([0, 0, HEIGHT_MM], [0, 0, 0]), 320, 240)


def label(objects, decals=(), seed=0, samples=1500):
    """objects: {id: world mesh}; decals: world meshes (mask 0). -> (rects, ids, depth, mask)."""
    cam = top_down_camera()
    meshes = [table(), *decals, *objects.values()]
    ids = [0] * (1 + len(decals)) + list(objects)
    depth, mask = C.depth_and_labels(cam, raycast.SceneCaster(meshes, ids))
    rng = np.random.default_rng(seed)
    grasps = [(i, antipodal.antipodal_grasps(m, raycast.TriangleCaster(m), GRIPPER, rng, samples))
              for i, m in objects.items()]
    rects, rect_ids = labels.view_rectangles(grasps, cam, depth, mask, 0.0, GRIPPER)
    return rects, rect_ids, depth, mask


def px_at_height(mm: float, height_mm: float) -> float:
    """Length of a horizontal segment at `height_mm` above the table, in pixels."""
    return mm * FOCAL_PX / (HEIGHT_MM - height_mm)


def angle_distance(a, b):
    """|a - b| modulo a half turn, radians."""
    d = (np.asarray(a) - b + np.pi / 2) % np.pi - np.pi / 2
    return np.abs(d)
