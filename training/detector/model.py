"""Chu-style two-stage grasp detector, split into the two graphs that are exported:

  BackboneRpn: image [B, 3, H, W] RGB in [0, 1] -> features [B, C, H/16, W/16],
               rpn_logits [B, A, H/16, W/16], rpn_deltas [B, 4A, H/16, W/16]
  RoiHead:     pooled [N, C, 7, 7] (ROI Align of features) -> cls_logits [N, R + 1],
               bbox_deltas [N, 4 (R + 1)]

Anchors, proposal decoding, NMS, ROI Align and grasp decoding sit between the graphs
(postprocess.py here, detect/ in C++).
"""
from __future__ import annotations

import torch
import torch.nn as nn
import torchvision

from .config import DetectorConfig


class BasicBlock(nn.Module):
    def __init__(self, cin: int, cout: int, stride: int):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(cout)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(cout)
        self.relu = nn.ReLU(inplace=True)
        self.down = None
        if stride != 1 or cin != cout:
            self.down = nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False),
                                      nn.BatchNorm2d(cout))

    def forward(self, x):
        identity = x if self.down is None else self.down(x)
        y = self.relu(self.bn1(self.conv1(x)))
        y = self.bn2(self.conv2(y))
        return self.relu(y + identity)


def resnet18_trunk(width: float) -> nn.Module:
    """ResNet-18 stem + layer1..layer3 (stride 16), channels scaled by `width`."""
    c = [max(8, int(round(v * width))) for v in (64, 128, 256)]
    return nn.Sequential(
        nn.Conv2d(3, c[0], 7, 2, 3, bias=False), nn.BatchNorm2d(c[0]), nn.ReLU(inplace=True),
        nn.MaxPool2d(3, 2, 1),
        BasicBlock(c[0], c[0], 1), BasicBlock(c[0], c[0], 1),
        BasicBlock(c[0], c[1], 2), BasicBlock(c[1], c[1], 1),
        BasicBlock(c[1], c[2], 2), BasicBlock(c[2], c[2], 1))


def resnet50_trunk() -> nn.Module:
    """torchvision ResNet-50 to layer3 (1024 channels, stride 16), randomly initialised."""
    r = torchvision.models.resnet50(weights=None)
    return nn.Sequential(r.conv1, r.bn1, r.relu, r.maxpool, r.layer1, r.layer2, r.layer3)


class BackboneRpn(nn.Module):
    def __init__(self, cfg: DetectorConfig):
        super().__init__()
        self.trunk = resnet50_trunk() if cfg.backbone == "resnet50" else resnet18_trunk(cfg.width)
        c = cfg.feature_channels
        mid = min(c, 256)
        self.register_buffer("mean", torch.tensor(cfg.pixel_mean).view(1, 3, 1, 1))
        self.register_buffer("inv_std", 1.0 / torch.tensor(cfg.pixel_std).view(1, 3, 1, 1))
        self.rpn_conv = nn.Conv2d(c, mid, 3, 1, 1)
        self.rpn_cls = nn.Conv2d(mid, cfg.num_anchors, 1)
        self.rpn_box = nn.Conv2d(mid, 4 * cfg.num_anchors, 1)
        for layer in (self.rpn_cls, self.rpn_box):
            nn.init.normal_(layer.weight, std=0.01)
            nn.init.zeros_(layer.bias)

    def forward(self, image):
        features = self.trunk((image - self.mean) * self.inv_std)
        t = torch.relu(self.rpn_conv(features))
        return features, self.rpn_cls(t), self.rpn_box(t)


class RoiHead(nn.Module):
    def __init__(self, cfg: DetectorConfig):
        super().__init__()
        r = cfg.head_reduce_channels
        self.reduce = nn.Conv2d(cfg.feature_channels, r, 1)
        self.fc1 = nn.Linear(r * cfg.roi_size * cfg.roi_size, cfg.head_hidden)
        self.fc2 = nn.Linear(cfg.head_hidden, cfg.head_hidden)
        self.cls = nn.Linear(cfg.head_hidden, cfg.num_classes)
        self.box = nn.Linear(cfg.head_hidden, 4 * cfg.num_classes)
        nn.init.normal_(self.cls.weight, std=0.01)
        nn.init.normal_(self.box.weight, std=0.001)
        nn.init.zeros_(self.cls.bias)
        nn.init.zeros_(self.box.bias)

    def forward(self, pooled):
        x = torch.relu(self.reduce(pooled))
        x = torch.flatten(x, 1)
        x = torch.relu(self.fc1(x))
        x = torch.relu(self.fc2(x))
        return self.cls(x), self.box(x)


class GraspDetector(nn.Module):
    def __init__(self, cfg: DetectorConfig):
        super().__init__()
        self.cfg = cfg
        self.backbone_rpn = BackboneRpn(cfg)
        self.roi_head = RoiHead(cfg)
