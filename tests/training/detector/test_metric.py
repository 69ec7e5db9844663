import math

import numpy as np
import pytest

from training.detector import metric as M

DEG = math.pi / 180


def test_jaccard_of_known_rectangles():
    assert M.rect_iou([0, 0, 10, 4, 0.3], [0, 0, 10, 4, 0.3]) == pytest.approx(1.0)
    assert M.rect_iou([0, 0, 10, 4, 0], [5, 0, 10, 4, 0]) == pytest.approx(20 / 60)
    assert M.rect_iou([0, 0, 10, 4, 0], [50, 0, 10, 4, 0]) == 0.0
    octagon = 200 * (math.sqrt(2) - 1)
    assert M.rect_iou([0, 0, 10, 10, 0], [0, 0, 10, 10, 45 * DEG]) == pytest.approx(
        octagon / (200 - octagon), rel=1e-6)


def test_correct_needs_angle_within_30_degrees_and_jaccard_above_quarter():
    gt = np.array([[100, 100, 40, 12, 0.0]])
    assert M.grasp_correct([100, 100, 40, 12, 29 * DEG], gt)
    assert not M.grasp_correct([100, 100, 40, 12, 31 * DEG], gt)
    assert not M.grasp_correct([130, 100, 40, 12, 0.0], gt)
    assert M.grasp_correct([100, 100, 40, 12, 179 * DEG], gt)  # modulo 180


def test_top1_and_per_object():
    gt = np.array([[50, 50, 30, 10, 0.0], [150, 50, 30, 10, 0.0]])
    ids = np.array([1, 2])
    pred = np.array([[50, 50, 30, 10, 0.0], [150, 50, 30, 10, 90 * DEG]])
    assert not M.image_top1(pred, np.array([0.4, 0.9]), gt)
    assert M.image_top1(pred, np.array([0.9, 0.4]), gt)
    assert M.per_object(pred, np.array([0.9, 0.4]), gt, ids) == (1, 2)
