"""One clutter view rendered by Blender at 2 samples: every output present and consistent."""
import json
import shutil

import cv2
import numpy as np
import pytest

from training.detector import grasp as G
from training.detector.datasets import CornellDataset
from training.render import render_sets, writer

pytestmark = pytest.mark.skipif(shutil.which("blender") is None,
                                reason="blender not on PATH (apt-get install blender)")

SCENE = 3  # val scene 3 is a clutter scene (sets.RenderSet.variant)


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    out = tmp_path_factory.mktemp("render")
    args = ["--sets", "val", "--start", str(SCENE), "--end", str(SCENE + 1), "--views", "1",
            "--samples", "2", "--out", str(out), "--quiet"]
    render_sets.main(args)
    return out, args


def test_blender_smoke_view_outputs_are_complete_and_consistent(rendered):
    out, _ = rendered
    root = out / "val"
    assert writer.view_complete(root, SCENE, 0)
    stem = str(writer.chunk_dir(root, SCENE) / writer.view_stem(SCENE, 0))
    rgb = cv2.imread(stem + "r.png", cv2.IMREAD_UNCHANGED)
    depth = cv2.imread(stem + "d.png", cv2.IMREAD_UNCHANGED)
    mask = cv2.imread(stem + "mask.png", cv2.IMREAD_UNCHANGED)
    meta = json.loads(open(stem + "meta.json").read())
    assert rgb.shape == (240, 320, 3) and rgb.std() > 5
    assert depth.dtype == np.uint16 and depth.shape == (240, 320)
    assert 300 < np.median(depth) < 900  # the table, 450-750 mm below a camera tilted <= 30 deg
    object_ids = {o["id"] for o in meta["objects"]}
    assert 5 <= len(object_ids) <= 12
    assert set(np.unique(mask)) - {0} <= object_ids  # decals and table are 0
    corners = G.parse_cornell_text(open(stem + "cpos.txt").read())
    ids = np.array([int(t) for t in open(stem + "cobj.txt").read().split()])
    assert len(corners) == len(ids) == meta["rectangles"] > 0
    assert set(ids) <= set(np.unique(mask)) - {0}
    assert (corners >= 0).all()
    assert (corners[..., 0] <= 320).all() and (corners[..., 1] <= 240).all()
    grasps = G.corners_to_grasps(corners)
    centre_ids = mask[grasps[:, 1].astype(int), grasps[:, 0].astype(int)]
    np.testing.assert_array_equal(centre_ids, ids)  # each rectangle is centred on its object
    K = np.asarray(meta["K"])
    assert K[0, 0] == pytest.approx(K[1, 1]) and 260 < K[0, 0] < 330
    sample = CornellDataset(root)[0]
    assert sample["image"].shape == (3, 240, 320) and len(sample["grasps"]) == len(ids)


def test_blender_smoke_second_run_renders_nothing(rendered):
    out, args = rendered
    meta = writer.chunk_dir(out / "val", SCENE) / (writer.view_stem(SCENE, 0) + "meta.json")
    before = meta.stat().st_mtime_ns
    render_sets.main(args)
    assert meta.stat().st_mtime_ns == before
