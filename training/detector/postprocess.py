"""Between and after the two graphs: proposals, ROI Align, grasp decoding (inference).

detect/ implements the same steps in C++ and is tested against the outputs of these
functions on golden images.
"""
from __future__ import annotations

import math

import torch
import torchvision

from . import boxes as B
from .config import DetectorConfig


def flatten_rpn(rpn_logits: torch.Tensor, rpn_deltas: torch.Tensor, num_anchors: int):
    """[B, A, h, w], [B, 4A, h, w] -> [B, h*w*A], [B, h*w*A, 4] in the (y, x, a) anchor order."""
    b, a, h, w = rpn_logits.shape
    logits = rpn_logits.permute(0, 2, 3, 1).reshape(b, -1)
    deltas = rpn_deltas.view(b, a, 4, h, w).permute(0, 3, 4, 1, 2).reshape(b, -1, 4)
    return logits, deltas


def proposals_one(cfg: DetectorConfig, logits: torch.Tensor, deltas: torch.Tensor,
                  anchors: torch.Tensor, height: int, width: int, training: bool):
    """One image: top-k by logit, decode, clip, drop tiny boxes, NMS, top-k again.

    Returns (boxes [P, 4], scores [P]) sorted by score, scores = sigmoid(logit).
    """
    pre = cfg.pre_nms_top_n_train if training else cfg.pre_nms_top_n_test
    post = cfg.post_nms_top_n_train if training else cfg.post_nms_top_n_test
    k = min(pre, logits.numel())
    top_logits, idx = logits.topk(k, sorted=True)
    boxes = B.decode(deltas[idx], anchors[idx], cfg.rpn_box_weights, cfg.box_clip)
    boxes = B.clip_to_image(boxes, height, width)
    ws = boxes[:, 2] - boxes[:, 0]
    hs = boxes[:, 3] - boxes[:, 1]
    keep = (ws >= cfg.min_box_size) & (hs >= cfg.min_box_size)
    boxes, top_logits = boxes[keep], top_logits[keep]
    scores = torch.sigmoid(top_logits)
    keep = torchvision.ops.nms(boxes, scores, cfg.rpn_nms_iou)[:post]
    return boxes[keep], scores[keep]


def roi_align(cfg: DetectorConfig, features: torch.Tensor, rois: torch.Tensor) -> torch.Tensor:
    """rois: [N, 5] (batch index, x1, y1, x2, y2) in input pixels."""
    return torchvision.ops.roi_align(features, rois, output_size=cfg.roi_size,
                                     spatial_scale=1.0 / cfg.feature_stride,
                                     sampling_ratio=cfg.roi_sampling_ratio,
                                     aligned=cfg.roi_aligned)


def decode_grasps(cfg: DetectorConfig, proposals: torch.Tensor, cls_logits: torch.Tensor,
                  bbox_deltas: torch.Tensor, height: int, width: int):
    """Per proposal: the most confident class; non-grasp (class 0) is dropped; the box is
    decoded with that class's deltas; per-class NMS; sorted by score, at most max_grasps.

    Returns grasps [K, 5] (cx, cy, w, h, angle), scores [K], classes [K] (1..R).
    """
    probs = torch.softmax(cls_logits, dim=1)
    scores, classes = probs.max(dim=1)
    keep = classes > 0
    proposals, scores, classes = proposals[keep], scores[keep], classes[keep]
    deltas = bbox_deltas[keep].view(-1, cfg.num_classes, 4)
    deltas = deltas[torch.arange(deltas.shape[0]), classes]
    boxes = B.decode(deltas, proposals, cfg.head_box_weights, cfg.box_clip)
    boxes = B.clip_to_image(boxes, height, width)
    keep = torchvision.ops.batched_nms(boxes, scores, classes, cfg.grasp_nms_iou)
    keep = keep[: cfg.max_grasps]
    boxes, scores, classes = boxes[keep], scores[keep], classes[keep]
    angle = -math.pi / 2 + (classes.to(torch.float32) - 1 + 0.5) * math.pi / cfg.num_angle_bins
    grasps = torch.stack([(boxes[:, 0] + boxes[:, 2]) / 2, (boxes[:, 1] + boxes[:, 3]) / 2,
                          boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1], angle], dim=1)
    return grasps, scores, classes


@torch.no_grad()
def detect(model, image: torch.Tensor):
    """image [1, 3, H, W] in [0, 1] -> dict with every intermediate the C++ tests compare."""
    cfg = model.cfg
    _, _, height, width = image.shape
    features, rpn_logits, rpn_deltas = model.backbone_rpn(image)
    logits, deltas = flatten_rpn(rpn_logits, rpn_deltas, cfg.num_anchors)
    anchors = B.grid_anchors(cfg, features.shape[2], features.shape[3])
    proposals, proposal_scores = proposals_one(cfg, logits[0], deltas[0], anchors, height, width,
                                               training=False)
    rois = torch.cat([torch.zeros(len(proposals), 1), proposals], dim=1)
    pooled = roi_align(cfg, features, rois)
    cls_logits, bbox_deltas = model.roi_head(pooled)
    grasps, scores, classes = decode_grasps(cfg, proposals, cls_logits, bbox_deltas, height, width)
    return dict(features=features, rpn_logits=rpn_logits, rpn_deltas=rpn_deltas,
                proposals=proposals, proposal_scores=proposal_scores, pooled=pooled,
                cls_logits=cls_logits, bbox_deltas=bbox_deltas, grasps=grasps, scores=scores,
                classes=classes)
