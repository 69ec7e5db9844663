"""On-disk layout of a rendered set and atomic writing of one view.

<root>/<set>/c<chunk>/pcd<scene:06d><view:02d>{r.png, d.png, mask.png, cpos.txt, cobj.txt,
meta.json}: the Cornell layout training/detector/datasets.py reads (it globs pcd*r.png
recursively). A chunk holds SCENES_PER_CHUNK consecutive scenes and is the unit of packing.

Every file is written under a temporary name and renamed into place; meta.json goes last, so a
view is complete exactly when its meta.json exists, and a killed render leaves nothing that looks
complete.
"""
from __future__ import annotations

import json
import os
import pathlib

import cv2
import numpy as np

from training.detector import grasp as G

SCENES_PER_CHUNK = 25
SUFFIXES = ("r.png", "d.png", "mask.png", "cpos.txt", "cobj.txt", "meta.json")


def chunk_of(scene_index: int) -> int:
    return scene_index // SCENES_PER_CHUNK


def chunk_dir(set_root: pathlib.Path, scene_index: int) -> pathlib.Path:
    return pathlib.Path(set_root) / f"c{chunk_of(scene_index):05d}"


def view_stem(scene_index: int, view: int) -> str:
    if not 0 <= view < 100 or not 0 <= scene_index < 10 ** 6:
        raise ValueError(f"scene {scene_index} view {view} out of the naming range")
    return f"pcd{scene_index:06d}{view:02d}"


def view_complete(set_root, scene_index: int, view: int) -> bool:
    stem = view_stem(scene_index, view)
    return (chunk_dir(set_root, scene_index) / (stem + "meta.json")).exists()


def _atomic(path: pathlib.Path, write) -> None:
    tmp = path.with_name("." + path.name + ".tmp")
    write(tmp)
    os.replace(tmp, path)


def _png(path: pathlib.Path, image: np.ndarray) -> None:
    def write(tmp):
        ok, buf = cv2.imencode(".png", image, [cv2.IMWRITE_PNG_COMPRESSION, 9])
        if not ok:
            raise OSError(f"cannot encode {path}")
        tmp.write_bytes(buf.tobytes())
    _atomic(path, write)


def _text(path: pathlib.Path, text: str) -> None:
    _atomic(path, lambda tmp: tmp.write_text(text))


def write_view(set_root, scene_index: int, view: int, bgr: np.ndarray, depth_mm: np.ndarray,
               mask: np.ndarray, rects: np.ndarray, rect_ids: np.ndarray,
               meta: dict) -> pathlib.Path:
    """depth_mm: float camera z (inf/nan where nothing was hit -> 0); mask: instance ids."""
    folder = chunk_dir(set_root, scene_index)
    folder.mkdir(parents=True, exist_ok=True)
    stem = folder / view_stem(scene_index, view)
    if bgr.dtype != np.uint8 or bgr.ndim != 3:
        raise ValueError("bgr must be uint8 [H, W, 3]")
    if depth_mm.shape != bgr.shape[:2] or mask.shape != bgr.shape[:2]:
        raise ValueError(f"depth {depth_mm.shape} / mask {mask.shape} differ from {bgr.shape[:2]}")
    depth = np.where(np.isfinite(depth_mm), np.rint(depth_mm), 0)
    if depth.max(initial=0) > 65535:
        raise ValueError("depth beyond 65.535 m does not fit 16-bit millimetres")
    mask_dtype = np.uint8 if mask.max(initial=0) < 256 else np.uint16
    _png(stem.with_name(stem.name + "r.png"), bgr)
    _png(stem.with_name(stem.name + "d.png"), depth.astype(np.uint16))
    _png(stem.with_name(stem.name + "mask.png"), mask.astype(mask_dtype))
    _text(stem.with_name(stem.name + "cpos.txt"), G.format_cornell_text(G.grasps_to_corners(rects)))
    _text(stem.with_name(stem.name + "cobj.txt"), "".join(f"{int(i)}\n" for i in rect_ids))
    _text(stem.with_name(stem.name + "meta.json"), json.dumps(meta, indent=1, sort_keys=True))
    return stem
