"""Training targets and losses: cross-entropy + smooth-L1 at both stages (Chu et al. 2018)."""
from __future__ import annotations

import torch
import torch.nn.functional as F
import torchvision

from . import boxes as B
from . import postprocess as P
from .config import DetectorConfig


def _sample(labels: torch.Tensor, batch: int, pos_fraction: float, gen: torch.Generator):
    """Indices of a random subset: at most batch*pos_fraction positives (label > 0), negatives
    (label == 0) fill the rest; label -1 is ignored."""
    pos = torch.nonzero(labels > 0).flatten()
    neg = torch.nonzero(labels == 0).flatten()
    n_pos = min(len(pos), int(batch * pos_fraction))
    n_neg = min(len(neg), batch - n_pos)
    pos = pos[torch.randperm(len(pos), generator=gen)[:n_pos]]
    neg = neg[torch.randperm(len(neg), generator=gen)[:n_neg]]
    return pos, neg


def rpn_loss(cfg: DetectorConfig, logits, deltas, anchors, gt_boxes, gen):
    """One image. logits [M], deltas [M, 4], anchors [M, 4], gt_boxes [G, 4]."""
    labels = torch.zeros(len(anchors))
    if len(gt_boxes) == 0:
        pos = torch.zeros(0, dtype=torch.long)
        neg = torch.randperm(len(anchors), generator=gen)[: cfg.rpn_batch_per_image]
        matched = torch.zeros(0, 4)
    else:
        iou = torchvision.ops.box_iou(anchors, gt_boxes)  # [M, G]
        best, best_gt = iou.max(dim=1)
        labels.fill_(-1)
        labels[best < cfg.rpn_neg_iou] = 0
        labels[best >= cfg.rpn_pos_iou] = 1
        # Every ground truth keeps its best anchors (ties included) as positives.
        gt_best = iou.max(dim=0).values
        is_best = (iou == gt_best.unsqueeze(0)) & (gt_best.unsqueeze(0) > 0)
        labels[is_best.any(dim=1)] = 1
        pos, neg = _sample(labels, cfg.rpn_batch_per_image, cfg.rpn_pos_fraction, gen)
        matched = gt_boxes[best_gt[pos]]
    idx = torch.cat([pos, neg])
    target = torch.cat([torch.ones(len(pos)), torch.zeros(len(neg))])
    cls = F.binary_cross_entropy_with_logits(logits[idx], target, reduction="sum")
    box = torch.zeros(())
    if len(pos):
        t = B.encode(matched, anchors[pos], cfg.rpn_box_weights)
        box = F.smooth_l1_loss(deltas[pos], t, beta=1.0 / 9, reduction="sum")
    n = max(1, len(idx))
    return cls / n, cfg.rpn_box_lambda * box / n


def head_targets(cfg: DetectorConfig, proposals, gt_boxes, gt_labels, gen):
    """Samples ROIs for one image; returns rois [S, 4], labels [S], box targets [S, 4]."""
    rois = torch.cat([proposals, gt_boxes]) if len(gt_boxes) else proposals
    if len(gt_boxes) == 0:
        idx = torch.randperm(len(rois), generator=gen)[: cfg.head_batch_per_image]
        return rois[idx], torch.zeros(len(idx), dtype=torch.long), torch.zeros(len(idx), 4)
    iou = torchvision.ops.box_iou(rois, gt_boxes)
    best, best_gt = iou.max(dim=1)
    labels = gt_labels[best_gt].clone()
    labels[best < cfg.head_pos_iou] = 0
    pos, neg = _sample(labels, cfg.head_batch_per_image, cfg.head_pos_fraction, gen)
    idx = torch.cat([pos, neg])
    targets = B.encode(gt_boxes[best_gt[idx]], rois[idx], cfg.head_box_weights)
    return rois[idx], labels[idx], targets


def detector_loss(model, images: torch.Tensor, targets: list, gen: torch.Generator):
    """images [B, 3, H, W]; targets: list of dict(boxes [G, 4], labels [G] in 1..R)."""
    cfg = model.cfg
    _, _, height, width = images.shape
    features, rpn_logits, rpn_deltas = model.backbone_rpn(images)
    logits, deltas = P.flatten_rpn(rpn_logits, rpn_deltas, cfg.num_anchors)
    anchors = B.grid_anchors(cfg, features.shape[2], features.shape[3])
    rpn_cls = rpn_box = 0.0
    all_rois, all_labels, all_targets = [], [], []
    for i, t in enumerate(targets):
        c, b = rpn_loss(cfg, logits[i], deltas[i], anchors, t["boxes"], gen)
        rpn_cls, rpn_box = rpn_cls + c, rpn_box + b
        with torch.no_grad():
            props, _ = P.proposals_one(cfg, logits[i].detach(), deltas[i].detach(), anchors,
                                       height, width, training=True)
        rois, labels, tgt = head_targets(cfg, props, t["boxes"], t["labels"], gen)
        all_rois.append(torch.cat([torch.full((len(rois), 1), float(i)), rois], dim=1))
        all_labels.append(labels)
        all_targets.append(tgt)
    rois = torch.cat(all_rois)
    labels = torch.cat(all_labels)
    box_targets = torch.cat(all_targets)
    pooled = P.roi_align(cfg, features, rois)
    cls_logits, bbox_deltas = model.roi_head(pooled)
    head_cls = F.cross_entropy(cls_logits, labels)
    pos = torch.nonzero(labels > 0).flatten()
    head_box = torch.zeros(())
    if len(pos):
        d = bbox_deltas.view(-1, cfg.num_classes, 4)[pos, labels[pos]]
        head_box = F.smooth_l1_loss(d, box_targets[pos], beta=1.0, reduction="sum") / len(labels)
    n = len(targets)
    losses = dict(rpn_cls=rpn_cls / n, rpn_box=rpn_box / n, head_cls=head_cls,
                  head_box=cfg.head_box_lambda * head_box)
    losses["total"] = sum(losses.values())
    return losses
