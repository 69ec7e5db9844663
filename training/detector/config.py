"""Detector hyper-parameters shared by training, export and the C++ post-processing.

Everything the C++ side (detect/) must reproduce is in this one dataclass and is written
into models/detector/detector.json by export.py.
"""
from __future__ import annotations

import dataclasses
import json
import math


@dataclasses.dataclass
class DetectorConfig:
    # Backbone: "resnet18" (ResNet-18 layout to layer3, channels scaled by width) or "resnet50".
    backbone: str = "resnet18"
    width: float = 1.0
    # Input normalisation inside the graph: the graph takes RGB in [0, 1].
    pixel_mean: tuple = (0.5, 0.5, 0.5)
    pixel_std: tuple = (0.25, 0.25, 0.25)
    # Orientation classes: class 0 = non-grasp, classes 1..num_angle_bins = angle bins over 180 deg.
    num_angle_bins: int = 19
    # Anchors on the stride-16 feature map: centre ((x + 0.5) * stride, (y + 0.5) * stride),
    # order per cell: for size in sizes, for ratio in ratios; w = size * sqrt(r), h = size / sqrt(r).
    feature_stride: int = 16
    anchor_sizes: tuple = (16.0, 32.0, 64.0)
    anchor_ratios: tuple = (1.0, 2.0, 4.0)
    # Box coding (dx, dy, dw, dh) / weights; dw, dh clamped to log(1000 / 16) before exp.
    rpn_box_weights: tuple = (1.0, 1.0, 1.0, 1.0)
    head_box_weights: tuple = (10.0, 10.0, 5.0, 5.0)
    # RPN training.
    rpn_pos_iou: float = 0.5
    rpn_neg_iou: float = 0.3
    rpn_batch_per_image: int = 256
    rpn_pos_fraction: float = 0.5
    # Proposals.
    pre_nms_top_n_train: int = 2000
    post_nms_top_n_train: int = 512
    pre_nms_top_n_test: int = 1000
    post_nms_top_n_test: int = 100
    rpn_nms_iou: float = 0.7
    min_box_size: float = 1e-3
    # ROI Align (torchvision.ops.roi_align semantics).
    roi_size: int = 7
    roi_sampling_ratio: int = 2
    roi_aligned: bool = True
    # Head training.
    head_batch_per_image: int = 128
    head_pos_fraction: float = 0.25
    head_pos_iou: float = 0.5
    head_hidden: int = 512
    head_reduce_channels: int = 64
    # Grasp output.
    grasp_nms_iou: float = 0.3
    max_grasps: int = 50
    # Loss weights.
    rpn_box_lambda: float = 1.0
    head_box_lambda: float = 1.0

    @property
    def num_classes(self) -> int:
        return self.num_angle_bins + 1

    @property
    def num_anchors(self) -> int:
        return len(self.anchor_sizes) * len(self.anchor_ratios)

    @property
    def box_clip(self) -> float:
        return math.log(1000.0 / 16)

    @property
    def feature_channels(self) -> int:
        if self.backbone == "resnet50":
            return 1024
        return int(round(256 * self.width))

    def to_json(self) -> str:
        d = dataclasses.asdict(self)
        d["num_classes"] = self.num_classes
        d["num_anchors"] = self.num_anchors
        d["box_clip"] = self.box_clip
        d["feature_channels"] = self.feature_channels
        return json.dumps(d, indent=2)

    @staticmethod
    def from_dict(d: dict) -> "DetectorConfig":
        names = {f.name for f in dataclasses.fields(DetectorConfig)}
        kw = {k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items() if k in names}
        return DetectorConfig(**kw)
