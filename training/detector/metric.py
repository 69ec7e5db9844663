"""The rectangle metric: a predicted grasp is correct when its angle is within 30 degrees of a
ground-truth rectangle's (modulo 180) and the Jaccard index of the two rotated rectangles (polygon
intersection) exceeds 0.25. Image-wise top-1 and OCID-style per-object accuracy."""
from __future__ import annotations

import math

import numpy as np

from . import grasp as G


def _clip(subject, a, b):
    """Sutherland-Hodgman: part of polygon `subject` left of the directed line a->b."""
    out = []
    n = len(subject)
    for i in range(n):
        p, q = subject[i], subject[(i + 1) % n]
        sp = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
        sq = (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0])
        if sp >= 0:
            out.append(p)
        if (sp >= 0) != (sq >= 0):
            t = sp / (sp - sq)
            out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    return out


def _area(poly):
    s = 0.0
    for i in range(len(poly)):
        x0, y0 = poly[i]
        x1, y1 = poly[(i + 1) % len(poly)]
        s += x0 * y1 - x1 * y0
    return 0.5 * s


def _positive(poly):
    return poly if _area(poly) >= 0 else poly[::-1]


def rect_iou(g1, g2) -> float:
    p1 = _positive([tuple(p) for p in G.grasps_to_corners(np.asarray(g1))[0]])
    p2 = _positive([tuple(p) for p in G.grasps_to_corners(np.asarray(g2))[0]])
    inter = p1
    for i in range(len(p2)):
        if not inter:
            break
        inter = _clip(inter, p2[i], p2[(i + 1) % len(p2)])
    ai = abs(_area(inter)) if len(inter) >= 3 else 0.0
    union = abs(_area(p1)) + abs(_area(p2)) - ai
    return ai / union if union > 0 else 0.0


def angle_diff(a, b) -> float:
    return abs(float(G.wrap_half_turn(a - b)))


def grasp_correct(pred, gts, angle_tol=math.radians(30), iou_thr=0.25) -> bool:
    for gt in gts:
        if angle_diff(pred[4], gt[4]) <= angle_tol and rect_iou(pred, gt) > iou_thr:
            return True
    return False


def image_top1(pred_grasps, pred_scores, gt_grasps) -> bool:
    if len(pred_grasps) == 0 or len(gt_grasps) == 0:
        return False
    best = int(np.argmax(pred_scores))
    return grasp_correct(pred_grasps[best], gt_grasps)


def per_object(pred_grasps, pred_scores, gt_grasps, gt_ids):
    """OCID-style: for each annotated object, its highest-scoring prediction (a prediction
    belongs to the object whose ground-truth centre is nearest to it) must be correct for
    that object's rectangles. Returns (correct, objects)."""
    ids = sorted(set(int(i) for i in gt_ids))
    if not ids:
        return 0, 0
    gt_grasps = np.asarray(gt_grasps)
    gt_ids = np.asarray(gt_ids)
    owner = []
    for p in pred_grasps:
        d = np.hypot(gt_grasps[:, 0] - p[0], gt_grasps[:, 1] - p[1])
        owner.append(int(gt_ids[int(np.argmin(d))]))
    correct = 0
    for oid in ids:
        cand = [i for i, o in enumerate(owner) if o == oid]
        if not cand:
            continue
        best = max(cand, key=lambda i: pred_scores[i])
        if grasp_correct(pred_grasps[best], gt_grasps[gt_ids == oid]):
            correct += 1
    return correct, len(ids)
