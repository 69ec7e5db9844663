"""Contact sheet of rendered views for a look by eye: RGB with the grasp rectangles (jaw sides
red, plate sides blue), the instance mask tinted over it, and the depth image.

  /usr/bin/python3 -m training.render.preview training/data/cache/render/val/c00000 -o sheet.png
"""
from __future__ import annotations

import argparse
import pathlib

import cv2
import numpy as np

from training.detector import grasp as G


def _panel(stem: pathlib.Path) -> np.ndarray:
    rgb = cv2.imread(str(stem) + "r.png", cv2.IMREAD_COLOR)
    mask = cv2.imread(str(stem) + "mask.png", cv2.IMREAD_UNCHANGED)
    depth = cv2.imread(str(stem) + "d.png", cv2.IMREAD_UNCHANGED).astype(np.float32)
    if rgb is None or mask is None:
        raise FileNotFoundError(f"{stem}: missing r.png or mask.png")
    cpos = pathlib.Path(str(stem) + "cpos.txt").read_text()
    rects = G.corners_to_grasps(G.parse_cornell_text(cpos))
    boxes = rgb.copy()
    for c in G.grasps_to_corners(rects):
        p = np.round(c).astype(int)
        for k in range(4):
            colour = (0, 0, 255) if k % 2 == 0 else (255, 0, 0)
            cv2.line(boxes, tuple(p[k]), tuple(p[(k + 1) % 4]), colour, 1)
    hue = (mask.astype(np.int64) * 47 % 180).astype(np.uint8)
    tint = cv2.cvtColor(np.dstack([hue, np.full_like(hue, 200), np.full_like(hue, 255)]),
                        cv2.COLOR_HSV2BGR)
    overlay = np.where(mask[..., None] > 0, (0.5 * rgb + 0.5 * tint).astype(np.uint8), rgb)
    valid = depth > 0
    lo, hi = (np.percentile(depth[valid], [1, 99]) if valid.any() else (0, 1))
    d8 = np.clip(255 * (depth - lo) / max(hi - lo, 1), 0, 255).astype(np.uint8)
    return np.hstack([boxes, overlay, cv2.applyColorMap(d8, cv2.COLORMAP_VIRIDIS)])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=pathlib.Path)
    ap.add_argument("-o", "--out", type=pathlib.Path, required=True)
    ap.add_argument("--max", type=int, default=6, help="views on the sheet")
    args = ap.parse_args(argv)
    metas = args.folder.rglob("pcd*meta.json")
    stems = sorted(p.with_name(p.name[:-len("meta.json")]) for p in metas)
    if not stems:
        raise SystemExit(f"no complete views (pcd*meta.json) under {args.folder}")
    cv2.imwrite(str(args.out), np.vstack([_panel(s) for s in stems[:args.max]]))


if __name__ == "__main__":
    main()
