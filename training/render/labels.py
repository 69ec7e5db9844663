"""Per-view grasp rectangles from 3D antipodal grasps, a depth image and an instance mask.

A grasp is kept for a view when the gripper, approaching along the viewing ray through the grasp
centre, could execute it as seen:
- the grasp axis is within `max_axis_tilt_deg` of perpendicular to that ray;
- both contacts are `min_height_mm` above the table, so the fingertips clear it;
- each finger's footprint (finger_width across x finger_thickness along the axis, starting
  `clearance_mm` outside its contact) is free: every footprint point is nearer the camera than
  the surface seen behind it, so nothing blocks the finger from the camera down to the contacts;
- between the jaws nothing rises more than `finger_length_mm` above the contacts (the palm);
- the grasped object is what the camera sees at the rectangle's centre;
- the whole rectangle is inside the image;
- both contact normals are within `max_contact_angle_deg` of the axis (robust force closure).
Its rectangle spans the open jaws (contact span + 2 x clearance) by the finger width, both
projected at the grasp's own depth, so both sizes shrink with distance. Survivors are thinned per
object to at most `max_per_object`, spread over its grasp modes (select_diverse).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from training.detector.grasp import wrap_half_turn

from .antipodal import Grasps3D
from .camera import Camera
from .gripper import Gripper

# Footprint sample grid: 3 points through a finger's thickness x 5 across its width.
_ALONG = np.linspace(0.0, 1.0, 3)
_ACROSS = np.linspace(-0.5, 0.5, 5)


@dataclasses.dataclass(frozen=True)
class SelectParams:
    # Label only robust grasps: both contact normals within half the friction cone (atan 0.45 / 2),
    # so that a few mm of execution error keep force closure.
    max_contact_angle_deg: float = 12.0
    # Two rectangles are duplicates when both their centres (px) and angles are this close.
    duplicate_px: float = 6.0
    duplicate_deg: float = 20.0
    mm_per_radian: float = 10.0  # angle term of the 3D spread: 20 deg weighs like 3.5 mm
    max_per_object: int = 12


def _pixel_values(image: np.ndarray, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """image at the pixels containing uv [..., 2], and whether each uv is inside the image."""
    h, w = image.shape[:2]
    i = np.floor(uv[..., 0]).astype(np.int64)
    j = np.floor(uv[..., 1]).astype(np.int64)
    inside = (i >= 0) & (i < w) & (j >= 0) & (j < h) & np.isfinite(uv).all(axis=-1)
    return image[np.clip(j, 0, h - 1), np.clip(i, 0, w - 1)], inside


def _project(camera: Camera, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    shape = points.shape[:-1]
    uv, z = camera.project(points.reshape(-1, 3))
    return uv.reshape(shape + (2,)), z.reshape(shape)


def _feasible(g: Grasps3D, object_id: int, camera: Camera, depth: np.ndarray, mask: np.ndarray,
              table_z: float, gripper: Gripper):
    """-> (keep [N] bool, rectangles [N, 5]) before NMS."""
    c, a = g.centre, g.axis
    ray = c - camera.position
    ray /= np.linalg.norm(ray, axis=1, keepdims=True)
    upright = np.abs(np.einsum("ij,ij->i", a, ray)) <= np.sin(np.radians(gripper.max_axis_tilt_deg))
    lower_contact = c[:, 2] - np.abs(a[:, 2]) * 0.5 * g.width
    above_table = lower_contact - table_z >= gripper.min_height_mm
    across = np.cross(ray, a)
    across /= np.maximum(np.linalg.norm(across, axis=1, keepdims=True), 1e-12)
    reach = 0.5 * g.width + gripper.clearance_mm  # centre to a jaw's inner face

    def at(along_mm, across_mm):
        """c + along * axis + across * plate direction, for offsets shaped [N, ...]."""
        shape = (len(c),) + (1,) * (along_mm.ndim - 1) + (3,)
        return (c.reshape(shape) + along_mm[..., None] * a.reshape(shape)
                + across_mm[..., None] * across.reshape(shape))

    # Finger footprints: [N, 2 fingers, 3 through the thickness, 5 across the plate].
    side = np.array([-1.0, 1.0])[None, :, None, None]
    along = side * (reach[:, None, None, None]
                    + gripper.finger_thickness_mm * _ALONG[None, None, :, None])
    across_f = np.broadcast_to(gripper.finger_width_mm * _ACROSS[None, None, None, :],
                               along.shape[:3] + (len(_ACROSS),))
    along = np.broadcast_to(along, across_f.shape)
    uv_f, z_f = _project(camera, at(along, across_f))
    seen, inside_f = _pixel_values(depth, uv_f)
    fingers_free = (inside_f & (seen > z_f)).all(axis=(1, 2, 3))

    # Between the jaws: 7 points along the opening x 3 across the plate.
    along_p = np.broadcast_to(reach[:, None, None] * np.linspace(-1.0, 1.0, 7)[None, :, None],
                              (len(c), 7, 3))
    across_p = np.broadcast_to(gripper.finger_width_mm * np.linspace(-0.5, 0.5, 3)[None, None, :],
                               along_p.shape)
    uv_p, z_p = _project(camera, at(along_p, across_p))
    seen_p, inside_p = _pixel_values(depth, uv_p)
    palm_free = (inside_p & (seen_p >= z_p - gripper.finger_length_mm)).all(axis=(1, 2))

    # Rectangle: the open jaws along the axis by the plate across, projected at the grasp.
    jaws = np.stack([-reach, reach], axis=1)
    uv_e, _ = _project(camera, at(jaws, np.zeros_like(jaws)))
    half_plate = np.full_like(jaws, 0.5 * gripper.finger_width_mm) * [-1.0, 1.0]
    uv_s, _ = _project(camera, at(np.zeros_like(jaws), half_plate))
    centre = uv_e.mean(axis=1)
    opening = uv_e[:, 1] - uv_e[:, 0]
    w_px = np.hypot(opening[:, 0], opening[:, 1])
    h_px = np.linalg.norm(uv_s[:, 1] - uv_s[:, 0], axis=1)
    angle = wrap_half_turn(np.arctan2(opening[:, 1], opening[:, 0]))
    rects = np.stack([centre[:, 0], centre[:, 1], w_px, h_px, angle], axis=1)

    label, inside_c = _pixel_values(mask, centre)
    visible = inside_c & (label == object_id)
    corners_inside = _rect_inside(rects, depth.shape[1], depth.shape[0])
    keep = upright & above_table & fingers_free & palm_free & visible & corners_inside
    return keep, rects


def _rect_inside(rects: np.ndarray, width: int, height: int) -> np.ndarray:
    ca, sa = np.cos(rects[:, 4]), np.sin(rects[:, 4])
    ex = 0.5 * (np.abs(ca) * rects[:, 2] + np.abs(sa) * rects[:, 3])
    ey = 0.5 * (np.abs(sa) * rects[:, 2] + np.abs(ca) * rects[:, 3])
    return ((rects[:, 0] - ex >= 0) & (rects[:, 0] + ex <= width)
            & (rects[:, 1] - ey >= 0) & (rects[:, 1] + ey <= height))


def select_diverse(rects: np.ndarray, grasps: Grasps3D, params: SelectParams) -> np.ndarray:
    """Indices of at most max_per_object rectangles, spread over the object's grasp modes.

    Greedy farthest-point selection on the 3D grasp centres (plus an angle term), starting from
    the best force closure; a rectangle that duplicates a chosen one in the image (NMS criterion)
    is never taken. 3D spread, not image spread, so that a mug's handle, lower than its rim and a
    few pixels outside it, counts as its own mode and is not crowded out by the long rim.
    Deterministic: ties go to the lower index."""
    if len(rects) == 0:
        return np.zeros(0, np.int64)
    kept = [int(np.lexsort((np.arange(len(grasps)), -grasps.quality))[0])]
    spread = np.full(len(rects), np.inf)
    allowed = np.ones(len(rects), bool)
    while len(kept) < params.max_per_object:
        k = kept[-1]
        dangle = np.abs(wrap_half_turn(rects[:, 4] - rects[k, 4]))
        dpx = np.hypot(rects[:, 0] - rects[k, 0], rects[:, 1] - rects[k, 1])
        allowed &= ~((dpx < params.duplicate_px) & (dangle < np.radians(params.duplicate_deg)))
        spread = np.minimum(spread, np.linalg.norm(grasps.centre - grasps.centre[k], axis=1)
                            + params.mm_per_radian * dangle)
        if not allowed.any():
            break
        kept.append(int(np.argmax(np.where(allowed, spread, -np.inf))))
    return np.array(kept, dtype=np.int64)


def view_rectangles(objects, camera: Camera, depth: np.ndarray, mask: np.ndarray, table_z: float,
                    gripper: Gripper, select: SelectParams = SelectParams()):
    """objects: iterable of (object_id, Grasps3D) in world mm; depth [H, W] camera z in mm (inf
    where empty); mask [H, W] instance ids. -> (rectangles [N, 5] cx cy w h angle, ids [N])."""
    if depth.shape != (camera.height, camera.width) or mask.shape != depth.shape:
        raise ValueError(f"depth {depth.shape} and mask {mask.shape} must be the camera's "
                         f"{(camera.height, camera.width)}")
    all_rects, all_ids = [np.zeros((0, 5))], [np.zeros(0, np.int64)]
    for object_id, g in objects:
        if len(g) == 0:
            continue
        keep, rects = _feasible(g, object_id, camera, depth, mask, table_z, gripper)
        robust = g.quality >= np.cos(np.radians(select.max_contact_angle_deg))
        idx = np.flatnonzero(keep & robust)
        chosen = idx[select_diverse(rects[idx], g.subset(idx), select)]
        all_rects.append(rects[chosen])
        all_ids.append(np.full(len(chosen), object_id, dtype=np.int64))
    return np.concatenate(all_rects), np.concatenate(all_ids)
