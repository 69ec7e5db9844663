"""Small data sets written in the real Cornell and OCID_grasp layouts."""
import pathlib

import cv2
import numpy as np

from training.detector import grasp as G


def draw_scene(rng, h=240, w=320, n=2):
    """A table with n coloured boxes; returns (bgr image, label mask, grasps [N,5], ids [N])."""
    img = np.full((h, w, 3), 120, np.uint8)
    img += rng.integers(0, 20, img.shape, dtype=np.uint8)
    mask = np.zeros((h, w), np.uint8)
    grasps, ids = [], []
    for k in range(n):
        cx, cy = 60 + 200 * k / max(1, n - 1) if n > 1 else 160, 120
        bw, bh = 50, 24
        cv2.rectangle(img, (int(cx - bw / 2), int(cy - bh / 2)), (int(cx + bw / 2), int(cy + bh / 2)),
                      (40 + 80 * k, 200, 60), -1)
        cv2.rectangle(mask, (int(cx - bw / 2), int(cy - bh / 2)), (int(cx + bw / 2), int(cy + bh / 2)),
                      k + 1, -1)
        # Grasp across the short side (opening along y): angle -90 deg.
        grasps.append([cx, cy, bh + 6, 12, -np.pi / 2])
        grasps.append([cx - 15, cy, bh + 6, 12, -np.pi / 2])
        ids += [k + 1, k + 1]
    return img, mask, np.array(grasps), np.array(ids)


def write_cornell(root: pathlib.Path, count=3, seed=0, nan_rect=True):
    rng = np.random.default_rng(seed)
    (root / "01").mkdir(parents=True, exist_ok=True)
    truth = []
    for i in range(count):
        img, _, g, _ = draw_scene(rng, n=1)
        stem = f"pcd{100 + i:04d}"
        cv2.imwrite(str(root / "01" / f"{stem}r.png"), img)
        text = G.format_cornell_text(G.grasps_to_corners(g))
        if nan_rect:
            text += "NaN NaN\nNaN NaN\n1 2\n3 4\n"
        (root / "01" / f"{stem}cpos.txt").write_text(text)
        (root / "01" / f"{stem}cneg.txt").write_text("")
        truth.append(g)
    return truth


def write_ocid(root: pathlib.Path, count=2, seed=0):
    rng = np.random.default_rng(seed)
    seq = "ARID20/table/top/seq08"
    for sub in ("rgb", "Annotations", "seg_mask_labeled_combi"):
        (root / seq / sub).mkdir(parents=True, exist_ok=True)
    (root / "data_split").mkdir(parents=True, exist_ok=True)
    lines, truth = [], []
    for i in range(count):
        img, mask, g, ids = draw_scene(rng, n=2)
        name = f"result_2018-08-21-14-44-{i:02d}.png"
        cv2.imwrite(str(root / seq / "rgb" / name), img)
        cv2.imwrite(str(root / seq / "seg_mask_labeled_combi" / name), mask)
        (root / seq / "Annotations" / name.replace(".png", ".txt")).write_text(
            G.format_cornell_text(G.grasps_to_corners(g)))
        lines.append(f"{seq},{name}")
        truth.append((g, ids))
    (root / "data_split" / "training_0.txt").write_text("\n".join(lines) + "\n")
    return truth
