import math

import numpy as np
import pytest

from training.detector import grasp as G


def test_corners_round_trip_keeps_centre_size_and_angle():
    g = np.array([[100.0, 50.0, 40.0, 12.0, 0.3], [10.0, 20.0, 30.0, 8.0, -1.2]])
    back = G.corners_to_grasps(G.grasps_to_corners(g))
    np.testing.assert_allclose(back, g, atol=1e-9)


def test_cornell_order_runs_along_the_opening_first():
    # p0->p1 along +y for 10 px: angle +90 deg wraps to -90 deg; p1->p2 is the 4 px plate.
    corners = G.parse_cornell_text("12 10\n12 20\n8 20\n8 10\n")
    g = G.corners_to_grasps(corners)[0]
    assert g[2] == pytest.approx(10) and g[3] == pytest.approx(4)
    assert g[4] == pytest.approx(-math.pi / 2)


def test_angle_bins_cover_the_half_turn():
    assert G.angle_to_bin(-math.pi / 2, 19) == 0
    assert G.angle_to_bin(math.pi / 2 - 1e-9, 19) == 18
    assert G.angle_to_bin(math.pi / 2, 19) == 0  # +90 deg is -90 deg
    k = np.arange(19)
    np.testing.assert_array_equal(G.angle_to_bin(G.bin_to_angle(k, 19), 19), k)


def test_parse_rejects_malformed_text_and_skips_nan_rectangles():
    with pytest.raises(ValueError):
        G.parse_cornell_text("1 2\n3\n")
    with pytest.raises(ValueError):
        G.parse_cornell_text("1 2\n3 4\n")
    pts = G.parse_cornell_text("NaN NaN\n1 1\n1 2\n0 2\n0 0\n4 0\n4 2\n0 2\n")
    assert pts.shape == (1, 4, 2)
