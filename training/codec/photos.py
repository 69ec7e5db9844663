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
BACKGROUNDS = "/usr/share/backgrounds"  # ukui-wallpapers and lomiri-wallpapers-* install here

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

# Codec v2's wider training photos: the whole of ukui-wallpapers (photos and graphics, 3640-3840
# wide), scaled so the long side is WIDER_SIDE (a 128² training crop then holds what a 320×240
# frame holds, not a 4K wallpaper's smooth patch).
WIDER = [(BACKGROUNDS, n) for n in (
    "2004default.jpg", "calla.png", "city.png", "desert.png", "firstgeneration.jpg",
    "fluent-color.png", "focal-ubuntukylin.png", "goldfish.png", "rhythm.jpg", "rollpaper.png",
    "string.jpg", "the-mouse.jpg")]
WIDER_SIDE = 960
# Codec v2's held-out evaluation photos: lomiri-wallpapers-16.04 and -20.04 (Ubuntu's wallpaper
# contest photographs), a source no codec ever trains on. mate-backgrounds and
# plasma-workspace-wallpapers are reserved for independent evaluation and never read here.
UNSEEN = [(BACKGROUNDS, n) for n in (
    "Bridge_by_Sander_Klootwijk.jpg", "Dragonfly_by_Bolly.jpg", "Picture_0B_by_freespace.jpg",
    "Picture_1A_by_freespace.jpg", "Wine_by_Jakkub_Mede.jpg", "aitzgorri_by_Aitzol_Berasategi.jpg",
    "analogpattern_by_Peter_Nerlich.jpg", "free_by_Peter_Nerlich.jpg",
    "friends_by_Aitzol_Berasategi.jpg", "greentock_by_Peter_Nerlich.jpg",
    "life_by_Aitzol_Berasategi.jpg", "picosdeeuropa_by_Aitzol_Berasategi.jpg",
    "seeding_by_Clements_Engelhardt.jpg", "sunset_by_Aitzol_Berasategi.jpg",
    "umang_by_Abhishek_Mudgal.jpg", "Fossa_by_Jasper_Roks.jpg", "Infinite-Sea_by_Aury88.jpg",
    "Kleiber_by_Lukas_Baubkus.jpg", "Painting-Colors_by__herobrine7gamer.jpg")]
UNSEEN_SOURCE = "lomiri-wallpapers-16.04, lomiri-wallpapers-20.04 (Debian bookworm)"


def load_rgb(path: str) -> np.ndarray:
    """uint8 RGB [H, W, 3]; raises FileNotFoundError for a missing or unreadable file."""
    bgr = cv2.imread(path, cv2.IMREAD_COLOR)
    if bgr is None:
        raise FileNotFoundError(path)
    return np.ascontiguousarray(bgr[:, :, ::-1])


def _scaled(rgb: np.ndarray, side: int) -> np.ndarray:
    h, w = rgb.shape[:2]
    f = side / max(h, w)
    if f >= 1:
        return rgb
    return cv2.resize(rgb, (round(w * f), round(h * f)), interpolation=cv2.INTER_AREA)


def load_split(split: str) -> list[tuple[str, np.ndarray]]:
    """[(name, rgb)] for "train", "test", "wider" (scaled to WIDER_SIDE) or "unseen" (full size);
    missing files are an error naming the package, not silently skipped."""
    names = {"train": TRAIN, "test": TEST, "wider": WIDER, "unseen": UNSEEN}[split]
    out = []
    for folder, name in names:
        path = os.path.join(folder, name)
        if folder == BACKGROUNDS and not os.path.exists(path):
            raise FileNotFoundError(f"{path}: apt-get install --no-install-recommends "
                                    + ("ukui-wallpapers" if split == "wider" else
                                       "lomiri-wallpapers-16.04 lomiri-wallpapers-20.04"))
        rgb = load_rgb(path)
        out.append((name, _scaled(rgb, WIDER_SIDE) if split == "wider" else rgb))
    return out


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
