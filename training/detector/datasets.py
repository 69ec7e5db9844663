"""Grasp datasets in their real on-disk formats.

Cornell (and our synthetic scenes, which use the same layout): any folder tree holding
``pcdNNNNr.png`` + ``pcdNNNNcpos.txt`` (four "x y" corners per rectangle). Our scenes add
``pcdNNNNcobj.txt`` (object id per rectangle) and ``pcdNNNNmask.png``; without them every
rectangle belongs to object 1 (the real Cornell set has one object per image).

Rendered (training/render): the same layout in chunk folders, plus ``pcdNNNNmeta.json``, written
last for each view: a view is read only once its meta.json exists, so a set still being rendered
can be trained on (kind ``render``).

OCID_grasp: ``<root>/data_split/<split>.txt`` lists ``<sequence>,<image>.png``; the image is
``<root>/<sequence>/rgb/<image>.png``, its rectangles ``<root>/<sequence>/Annotations/<image>.txt``
(Cornell text) and the per-object label mask ``<root>/<sequence>/seg_mask_labeled_combi/<image>.png``;
a rectangle's object is the mask's label under its centre.
"""
from __future__ import annotations

import pathlib

import cv2
import numpy as np
import torch

from . import grasp as G


class GraspSample(dict):
    """image: float32 [3, H, W] RGB in [0, 1]; grasps: [N, 5]; object_ids: [N]; name: str."""


def _read_rgb(path: pathlib.Path, scale: float) -> np.ndarray:
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise FileNotFoundError(f"cannot read image {path}")
    if scale != 1.0:
        bgr = cv2.resize(bgr, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def _to_tensor(rgb: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(np.ascontiguousarray(rgb.transpose(2, 0, 1))).float().div_(255.0)


def _ids_from_mask(mask: np.ndarray, grasps: np.ndarray) -> np.ndarray:
    h, w = mask.shape[:2]
    xs = np.clip(np.round(grasps[:, 0]).astype(int), 0, w - 1)
    ys = np.clip(np.round(grasps[:, 1]).astype(int), 0, h - 1)
    return mask[ys, xs].astype(np.int64)


class CornellDataset(torch.utils.data.Dataset):
    def __init__(self, root, scale: float = 1.0):
        self.root = pathlib.Path(root)
        if not self.root.is_dir():
            raise FileNotFoundError(f"Cornell folder {self.root} does not exist")
        self.images = sorted(self.root.rglob("pcd*r.png"))
        if not self.images:
            raise FileNotFoundError(f"no pcd*r.png images under {self.root}")
        self.scale = scale

    def __len__(self):
        return len(self.images)

    def __getitem__(self, i) -> GraspSample:
        img_path = self.images[i]
        stem = img_path.name[:-len("r.png")]
        cpos = img_path.with_name(stem + "cpos.txt")
        if not cpos.exists():
            raise FileNotFoundError(f"{img_path} has no rectangle file {cpos.name}")
        corners = G.parse_cornell_text(cpos.read_text()) * self.scale
        grasps = G.corners_to_grasps(corners)
        cobj = img_path.with_name(stem + "cobj.txt")
        if cobj.exists():
            ids = np.array([int(t) for t in cobj.read_text().split()], dtype=np.int64)
            if len(ids) != len(grasps):
                raise ValueError(f"{cobj} has {len(ids)} ids for {len(grasps)} rectangles")
        else:
            ids = np.ones(len(grasps), dtype=np.int64)
        rgb = _read_rgb(img_path, self.scale)
        return GraspSample(image=_to_tensor(rgb), grasps=grasps, object_ids=ids,
                           name=str(img_path.relative_to(self.root)))


class RenderedDataset(CornellDataset):
    """A rendered set's complete views (meta.json present), in name order."""

    def __init__(self, root, scale: float = 1.0):
        self.root = pathlib.Path(root)
        if not self.root.is_dir():
            raise FileNotFoundError(f"rendered set {self.root} does not exist")
        self.images = sorted(m.with_name(m.name[:-len("meta.json")] + "r.png")
                             for m in self.root.rglob("pcd*meta.json"))
        if not self.images:
            raise FileNotFoundError(f"no complete rendered view under {self.root}")
        self.scale = scale


class OcidGraspDataset(torch.utils.data.Dataset):
    def __init__(self, root, split: str = "training_0", scale: float = 1.0):
        self.root = pathlib.Path(root)
        split_file = self.root / "data_split" / f"{split}.txt"
        if not split_file.exists():
            raise FileNotFoundError(f"OCID_grasp split file {split_file} does not exist")
        self.items = []
        for line_no, line in enumerate(split_file.read_text().splitlines(), 1):
            if not line.strip():
                continue
            parts = line.strip().split(",")
            if len(parts) != 2:
                raise ValueError(f"{split_file}:{line_no}: expected '<sequence>,<image>', got {line!r}")
            self.items.append((parts[0], parts[1]))
        self.scale = scale

    def __len__(self):
        return len(self.items)

    def __getitem__(self, i) -> GraspSample:
        seq, name = self.items[i]
        base = self.root / seq
        stem = pathlib.Path(name).stem
        rgb = _read_rgb(base / "rgb" / name, self.scale)
        ann = base / "Annotations" / (stem + ".txt")
        if not ann.exists():
            raise FileNotFoundError(f"OCID_grasp annotation {ann} does not exist")
        grasps = G.corners_to_grasps(G.parse_cornell_text(ann.read_text()) * self.scale)
        mask_path = base / "seg_mask_labeled_combi" / name
        mask = cv2.imread(str(mask_path), cv2.IMREAD_UNCHANGED)
        if mask is None:
            ids = np.ones(len(grasps), dtype=np.int64)
        else:
            if mask.ndim == 3:
                mask = mask[..., 0]
            if self.scale != 1.0:
                mask = cv2.resize(mask, None, fx=self.scale, fy=self.scale,
                                  interpolation=cv2.INTER_NEAREST)
            ids = _ids_from_mask(mask, grasps)
        return GraspSample(image=_to_tensor(rgb), grasps=grasps, object_ids=ids,
                           name=f"{seq}/{name}")


def make_dataset(kind: str, root, split: str = "training_0", scale: float = 1.0):
    if kind in ("cornell", "synthetic"):
        return CornellDataset(root, scale=scale)
    if kind == "render":
        return RenderedDataset(root, scale=scale)
    if kind == "ocid":
        return OcidGraspDataset(root, split=split, scale=scale)
    raise ValueError(f"unknown dataset kind {kind!r} (cornell, synthetic, render, ocid)")


def flip_sample(sample: GraspSample, horizontal: bool) -> GraspSample:
    """Mirror image and grasps; a mirrored grasp's angle is the negated one."""
    img = sample["image"]
    g = sample["grasps"].copy()
    _, h, w = img.shape
    if horizontal:
        img = img.flip(-1)
        g[:, 0] = w - g[:, 0]  # pixel i covers [i, i + 1)
    else:
        img = img.flip(-2)
        g[:, 1] = h - g[:, 1]
    g[:, 4] = G.wrap_half_turn(-g[:, 4])
    return GraspSample(image=img, grasps=g, object_ids=sample["object_ids"], name=sample["name"])
