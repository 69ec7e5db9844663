"""The natural colour photos shipped in Debian packages, with a fixed held-out test split.

Train and test never share a scene: stereo pairs and near-duplicates sit on the same side. The test
split is fixed by name here, never by chance, so every run evaluates on the same held-out photos.

The codec also trains on synthetic grasp scenes (the images it carries in use), made by the
edgegrasp-scenes generator at seeds of their own: the detector's held-out seeds are never used.
"""

from __future__ import annotations

import os

import cv2
import numpy as np

OPENCV_DATA = "/usr/share/doc/opencv-doc/examples/data"
SKIMAGE_DATA = "/usr/lib/python3/dist-packages/skimage/data"
SKLEARN_DATA = "/usr/lib/python3/dist-packages/sklearn/datasets/images"

TRAIN = [
    (OPENCV_DATA, "HappyFish.jpg"), (OPENCV_DATA, "aero1.jpg"), (OPENCV_DATA, "aero3.jpg"),
    (OPENCV_DATA, "aloeL.jpg"), (OPENCV_DATA, "aloeR.jpg"), (OPENCV_DATA, "apple.jpg"),
    (OPENCV_DATA, "board.jpg"), (OPENCV_DATA, "graf1.png"), (OPENCV_DATA, "graf3.png"),
    (OPENCV_DATA, "left.jpg"), (OPENCV_DATA, "right.jpg"), (OPENCV_DATA, "leuvenA.jpg"),
    (OPENCV_DATA, "leuvenB.jpg"), (OPENCV_DATA, "licenseplate_motion.jpg"),
    (OPENCV_DATA, "orange.jpg"), (OPENCV_DATA, "pca_test1.jpg"), (OPENCV_DATA, "rubberwhale1.png"),
    (OPENCV_DATA, "rubberwhale2.png"), (OPENCV_DATA, "smarties.png"),
    (OPENCV_DATA, "squirrel_cls.jpg"), (OPENCV_DATA, "starry_night.jpg"),
    (OPENCV_DATA, "stuff.jpg"), (OPENCV_DATA, "ela_original.jpg"),
    (SKIMAGE_DATA, "astronaut.png"), (SKIMAGE_DATA, "coffee.png"),
    (SKIMAGE_DATA, "hubble_deep_field.jpg"), (SKIMAGE_DATA, "ihc.png"),
    (SKIMAGE_DATA, "motorcycle_left.png"), (SKIMAGE_DATA, "motorcycle_right.png"),
    (SKIMAGE_DATA, "retina.jpg"), (SKLEARN_DATA, "china.jpg"),
]
TEST = [
    (OPENCV_DATA, "baboon.jpg"), (OPENCV_DATA, "fruits.jpg"), (OPENCV_DATA, "home.jpg"),
    (OPENCV_DATA, "messi5.jpg"), (OPENCV_DATA, "building.jpg"), (OPENCV_DATA, "butterfly.jpg"),
    (SKIMAGE_DATA, "chelsea.png"), (SKIMAGE_DATA, "rocket.jpg"), (SKLEARN_DATA, "flower.jpg"),
]


def load_rgb(path: str) -> np.ndarray:
    """uint8 RGB [H, W, 3]; raises FileNotFoundError for a missing or unreadable file."""
    bgr = cv2.imread(path, cv2.IMREAD_COLOR)
    if bgr is None:
        raise FileNotFoundError(path)
    return np.ascontiguousarray(bgr[:, :, ::-1])


def load_split(split: str) -> list[tuple[str, np.ndarray]]:
    """[(name, rgb)] for "train" or "test"; missing files are an error, not silently skipped."""
    names = {"train": TRAIN, "test": TEST}[split]
    return [(name, load_rgb(os.path.join(folder, name))) for folder, name in names]


# name: (seed, objects); the seeds are distinct from every detector set (training.detector.synthetic).
SCENE_SETS = {"train": (3001, "1-10"), "test": (9003, "3-10")}


def load_scenes(split: str, count: int) -> list[tuple[str, np.ndarray]]:
    """[(name, rgb)] of `count` synthetic 320x240 grasp scenes, generated once into the data cache."""
    if count <= 0:
        return []
    from training.detector import synthetic

    seed, objects = SCENE_SETS[split]
    out = synthetic.CACHE / f"codec_scenes_{split}_{count}"
    files = sorted(out.glob("pcd*r.png"))
    if len(files) != count:
        synthetic.generate(out, count, seed, objects)
        files = sorted(out.glob("pcd*r.png"))
    if len(files) != count:
        raise RuntimeError(f"{out}: expected {count} scenes, found {len(files)}")
    return [(f.name, load_rgb(str(f))) for f in files]
