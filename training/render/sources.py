"""Photo sources for textures: Debian packages, each a root folder and file globs, and the split
of whole packages into training and leave-out.

`surfaces` are table-like (stone, grass, paper, print); `prints` are photos for object labels and
decals (some show objects: a decal that looks like an object must still get no grasp). The
leave-out package's photos never texture a training scene, so the leave-out test set measures
generalisation to unseen appearance.

mate-backgrounds and plasma-workspace-wallpapers are reserved for an independent evaluation: this
pipeline never installs or reads them (resolve() refuses any path inside them).
"""
from __future__ import annotations

import dataclasses
import glob
import os


@dataclasses.dataclass(frozen=True)
class PhotoSource:
    package: str
    root: str
    surfaces: tuple[str, ...]
    prints: tuple[str, ...]


_OPENCV = "/usr/share/doc/opencv-doc/examples/data"
_SKIMAGE = "/usr/lib/python3/dist-packages/skimage/data"
_MYPAINT = "/usr/share/mypaint/backgrounds"

SOURCES = {
    "opencv-doc": PhotoSource(
        "opencv-doc", _OPENCV,
        surfaces=("board.jpg", "sudoku.png", "text_defocus.jpg", "text_motion.jpg",
                  "imageTextN.png", "imageTextR.png", "notes.png", "graf[13].png",
                  "starry_night.jpg", "box_in_scene.png", "stuff.jpg"),
        prints=("aero[13].jpg", "apple.jpg", "baboon.jpg", "building.jpg", "butterfly.jpg",
                "fruits.jpg", "home.jpg", "leuven[AB].jpg", "messi5.jpg", "orange.jpg",
                "rubberwhale1.png", "smarties.png", "squirrel_cls.jpg", "cards.png",
                "HappyFish.jpg", "Blender_Suzanne1.jpg", "licenseplate_motion.jpg",
                "ela_original.jpg", "pic2.png", "blox.jpg", "aloeL.jpg", "board.jpg")),
    "python3-skimage": PhotoSource(
        "python3-skimage", _SKIMAGE,
        surfaces=("brick.png", "grass.png", "gravel.png", "page.png", "text.png", "moon.png",
                  "cell.png", "camera.png"),
        prints=("astronaut.png", "chelsea.png", "coffee.png", "rocket.jpg", "motorcycle_left.png",
                "hubble_deep_field.jpg", "ihc.png", "retina.jpg", "color.png", "coins.png",
                "brick.png", "gravel.png")),
    "mypaint-data-extras": PhotoSource(
        "mypaint-data-extras", _MYPAINT,
        surfaces=("ramon/HR_*.png", "mrmamurk/mamurk_*.png"),
        prints=("ramon/HR_*.png", "mrmamurk/mamurk_*.png")),
}

SPLIT = {
    "train": ("opencv-doc", "python3-skimage"),
    "leave_out": ("mypaint-data-extras",),
}

RESERVED_PACKAGES = ("mate-backgrounds", "plasma-workspace-wallpapers")
# Where those packages install their images: never globbed, never opened.
_RESERVED_DIRS = ("/usr/share/backgrounds/mate", "/usr/share/mate-background-properties",
                  "/usr/share/wallpapers")


def _check_not_reserved(path: str) -> None:
    real = os.path.realpath(path)
    for d in _RESERVED_DIRS:
        if real == d or real.startswith(d + os.sep):
            raise PermissionError(f"{path} is inside {d}, reserved for independent evaluation")


def resolve(split: str, kind: str) -> list[str]:
    """Sorted absolute paths of the split's `kind` ('surfaces' or 'prints') photos.

    Raises FileNotFoundError naming the package to install when a source is missing."""
    if split not in SPLIT:
        raise ValueError(f"unknown texture split {split!r} (known: {', '.join(SPLIT)})")
    if kind not in ("surfaces", "prints"):
        raise ValueError(f"unknown photo kind {kind!r} (surfaces, prints)")
    paths = []
    for package in SPLIT[split]:
        src = SOURCES[package]
        _check_not_reserved(src.root)
        if not os.path.isdir(src.root):
            raise FileNotFoundError(f"photo source {src.root} is missing: "
                                    f"apt-get install --no-install-recommends {package}")
        for pattern in getattr(src, kind):
            found = sorted(glob.glob(os.path.join(src.root, pattern)))
            if not found:
                raise FileNotFoundError(f"{package}: no file matches {pattern!r} in {src.root}")
            paths += found
    for p in paths:
        _check_not_reserved(p)
    return sorted(set(paths))


def package_of(path: str) -> str:
    """The package a resolved photo came from (for meta.json)."""
    for name, src in SOURCES.items():
        if path.startswith(src.root + os.sep):
            return name
    raise ValueError(f"{path} is not inside any photo source")
