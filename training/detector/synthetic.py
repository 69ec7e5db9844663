"""The synthetic data sets, made by the edgegrasp-scenes CLI at fixed seeds.

Held-out sets use seeds that no training set uses, so they are never trained on.
"""
from __future__ import annotations

import os
import pathlib
import subprocess

from training.common.binaries import find_binary

REPO = pathlib.Path(__file__).resolve().parents[2]
CACHE = REPO / "training" / "data" / "cache"

# name: (count, seed, objects, plate px, table photos: None = procedural, else a texture split of
# training/render/sources.py). The "photo" sets are the harder generator made to test
# generalisation: photographed tables (the training split's photos only) and plate sizes that vary
# by set.
SETS = {
    "synth_train_few": (1500, 1001, "1-3", 12.0, None),
    "synth_train_clutter": (2500, 1002, "3-10", 12.0, None),
    "synth_train_photo_p8": (600, 1101, "1-6", 8.0, "train"),
    "synth_train_photo_p12": (600, 1102, "1-6", 12.0, "train"),
    "synth_train_photo_p18": (600, 1103, "1-6", 18.0, "train"),
    "synth_val_photo": (100, 8101, "1-6", 10.0, "train"),
    "synth_val_single": (100, 8001, "1-1", 12.0, None),
    "synth_val_clutter": (100, 8002, "5-10", 12.0, None),
    "synth_test_single": (200, 9001, "1-1", 12.0, None),
    "synth_test_clutter": (200, 9002, "5-10", 12.0, None),
}
TRAIN_SETS = ("synth_train_few", "synth_train_clutter")
PHOTO_TRAIN_SETS = ("synth_train_photo_p8", "synth_train_photo_p12", "synth_train_photo_p18")
TEST_SETS = ("synth_test_single", "synth_test_clutter")


def find_scenes_binary() -> str:
    return find_binary("edgegrasp-scenes", "EDGEGRASP_SCENES")


def generate(out: pathlib.Path, count: int, seed: int, objects: str, binary: str | None = None,
             width: int = 320, height: int = 240, plate: float = 12.0,
             textures: pathlib.Path | None = None) -> pathlib.Path:
    binary = binary or find_scenes_binary()
    # The trainers preload tcmalloc; a sanitizer build of the generator must not inherit it.
    env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
    cmd = [binary, "--out", str(out), "--count", str(count), "--seed", str(seed),
           "--objects", objects, "--width", str(width), "--height", str(height),
           "--plate", str(plate)]
    if textures is not None:
        cmd += ["--textures", str(textures)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, env=env)
    return out


def texture_folder(split: str) -> pathlib.Path:
    """A folder of links to a texture split's photos (surfaces and prints), for --textures."""
    from training.render import sources
    out = CACHE / f"textures_{split}"
    out.mkdir(parents=True, exist_ok=True)
    for kind in ("surfaces", "prints"):
        for i, path in enumerate(sources.resolve(split, kind)):
            link = out / f"{kind}_{i:03d}{pathlib.Path(path).suffix}"
            if not link.exists():
                link.symlink_to(path)
    return out


def ensure(name: str) -> pathlib.Path:
    """The folder of a named set, generated on first use (a complete set has `count` images)."""
    count, seed, objects, plate, photos = SETS[name]
    out = CACHE / name
    if len(list(out.glob("pcd*r.png"))) != count:
        generate(out, count, seed, objects, plate=plate,
                 textures=texture_folder(photos) if photos else None)
    return out
