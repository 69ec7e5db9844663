"""Grasp rectangles of known geometry seen top-down from 600 mm (f = 300 px at 320x240)."""
import numpy as np

from geometry_scenes import GRIPPER, angle_distance, label, px_at_height
from training.render import antipodal, families as F, mesh as M, raycast

CLEAR = 2 * GRIPPER.clearance_mm
# Labelled grasps have contact normals within 12 deg of the axis: chords across parallel faces
# are up to 1/cos(12 deg) longer, chords of a circle down to cos(12 deg) shorter.
DEV = np.radians(12)
TOL_ANGLE = DEV + np.radians(1)


def width_bounds(span_lo, span_hi, z_lo, z_hi):
    """Projected jaw opening (span + clearances) for contacts between heights z_lo and z_hi; the
    axis may tilt out of the image plane by up to DEV."""
    return px_at_height(span_lo + CLEAR, z_lo) * np.cos(DEV), px_at_height(span_hi + CLEAR, z_hi)


def lying_box():
    """40 (y) x 60 (x) x 30 (z) mm on the table at the origin."""
    return M.box(60, 40, 30).translated([0, 0, 15])


def test_labels_box_topdown_gives_both_face_pairs_at_their_widths():
    # given a 60 x 40 x 30 box, when labelled, then grasps close across y (image angle -90 deg,
    # 40 mm) and across x (0 deg, 60 mm), both with the clearance, none across the vertical 30 mm.
    rects, ids, _, _ = label({1: lying_box()})
    assert (ids == 1).all() and 2 <= len(rects) <= 12
    across_y = angle_distance(rects[:, 4], -np.pi / 2) < TOL_ANGLE
    across_x = angle_distance(rects[:, 4], 0.0) < TOL_ANGLE
    assert across_y.any() and across_x.any() and (across_y | across_x).all()
    # Contacts lie between 5 mm (the table clearance) and 30 mm up the faces.
    for sel, span in ((across_y, 40), (across_x, 60)):
        lo, hi = width_bounds(span, span / np.cos(DEV), 5, 30)
        assert (rects[sel, 2] >= lo).all() and (rects[sel, 2] <= hi).all(), (span, rects[sel])
    plate = rects[:, 3]
    assert (plate > px_at_height(20, 5) - 0.3).all() and (plate < px_at_height(20, 30) + 0.3).all()
    # The centres sit on the box's image footprint (x 130..190, y 100..140).
    assert (np.abs(rects[:, 0] - 160) <= 16).all() and (np.abs(rects[:, 1] - 120) <= 11).all()


def test_labels_lying_cylinder_grasped_across_its_diameter_only():
    # given a 40 mm cylinder, 120 mm long (> the opening) lying along x, then every grasp closes
    # across y at the diameter's width, centred on the axis line.
    can = M.cylinder(20, 120, 48)
    lying = can.transformed(M.pose_matrix(M.rotation_matrix([0, 1, 0], np.pi / 2), [-60, 0, 20]))
    rects, ids, _, _ = label({3: lying})
    assert len(rects) >= 3 and (ids == 3).all()
    assert (angle_distance(rects[:, 4], -np.pi / 2) < TOL_ANGLE).all()
    lo, hi = width_bounds(40 * np.cos(DEV), 40, 20 - 8, 20 + 8)
    assert (rects[:, 2] >= lo).all() and (rects[:, 2] <= hi).all(), rects
    assert (np.abs(rects[:, 1] - 120) < 2.5).all()


def test_labels_mug_handle_gives_a_grasp_of_the_handle_section():
    # given an upright mug with a 12 mm handle on +x, then a grasp closes across the handle
    # (across y) with the handle's section width, its centre beyond the mug's wall.
    part = F.make_mug(radius=40, height=90, wall=6, handle_tube=6, handle_reach=28)
    lo, _ = part.mesh.bounds()
    mug = part.mesh.translated([-(lo[0] + 40), 0, -lo[2]])  # body axis on the origin, base on z 0
    rects, ids, _, _ = label({2: mug})
    handle_top = 0.82 * 90 + 6
    beyond_wall = rects[:, 0] > 160 + px_at_height(40, handle_top)
    handle = beyond_wall & (angle_distance(rects[:, 4], -np.pi / 2) < TOL_ANGLE)
    assert handle.any(), rects
    lo, hi = width_bounds(12 * np.cos(DEV), 12, 0.22 * 90, handle_top)
    assert ((rects[handle, 2] >= lo) & (rects[handle, 2] <= hi)).all(), rects[handle]


def test_labels_flat_decal_gets_no_grasp_and_no_mask_id():
    # given a printed sheet beside a box, then no grasp is on the sheet and the mask is 0 there.
    decal = F.make_decal(80, 60).mesh.translated([-110, 0, 0.15])
    alone = antipodal.antipodal_grasps(decal, raycast.TriangleCaster(decal), GRIPPER,
                                       np.random.default_rng(0))
    assert len(alone) == 0
    rects, ids, depth, mask = label({1: lying_box()}, decals=[decal])
    assert (ids == 1).all()
    under_decal = mask[110:130, int(160 - px_at_height(140, 0)):int(160 - px_at_height(80, 0))]
    assert under_decal.size and (under_decal == 0).all()
    assert (rects[:, 0] > 160 - px_at_height(30 + 8, 30)).all()


def test_labels_neighbour_where_a_finger_goes_removes_that_grasp():
    # given a tall box 8 mm from the +x face (a finger needs 5 + 8 mm), then the grasps across x
    # are gone and those across y remain.
    neighbour = M.box(40, 40, 60).translated([30 + 8 + 20, 0, 30])
    rects, ids, _, _ = label({1: lying_box(), 2: neighbour})
    box = ids == 1
    assert box.any()
    assert not (angle_distance(rects[box, 4], 0.0) < TOL_ANGLE).any()
    assert (angle_distance(rects[box, 4], -np.pi / 2) < TOL_ANGLE).all()
