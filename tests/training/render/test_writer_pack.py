"""Writing views in the Cornell layout the detector reads; packing and unpacking whole chunks."""
import json

import numpy as np

from training.detector.datasets import CornellDataset
from training.render import pack, writer
from training.render.render_sets import SETTINGS_FILE, scenes_missing


def _write(root, scene, view, h=24, w=32):
    rng = np.random.default_rng(scene * 10 + view)
    bgr = rng.integers(0, 255, (h, w, 3), dtype=np.uint8)
    depth = np.full((h, w), 600.0)
    depth[0, 0] = np.inf
    mask = np.zeros((h, w), np.uint8)
    mask[8:16, 8:24] = 3
    rects = np.array([[16.0, 12.0, 10.0, 4.0, -np.pi / 2], [14.0, 12.0, 12.0, 4.0, 0.0]])
    return writer.write_view(root, scene, view, bgr, depth, mask, rects, np.array([3, 3]),
                             {"scene_index": scene, "view": view})


def test_writer_view_is_read_by_the_detector_dataset(tmp_path):
    stem = _write(tmp_path, 0, 1)
    assert writer.view_complete(tmp_path, 0, 1) and not writer.view_complete(tmp_path, 0, 0)
    for suffix in writer.SUFFIXES:
        assert stem.with_name(stem.name + suffix).exists()
    assert not list(tmp_path.rglob(".*.tmp"))
    s = CornellDataset(tmp_path)[0]
    np.testing.assert_allclose(s["grasps"][:, :4], [[16, 12, 10, 4], [14, 12, 12, 4]], atol=2e-3)
    np.testing.assert_array_equal(s["object_ids"], [3, 3])
    import cv2
    d = cv2.imread(str(stem) + "d.png", cv2.IMREAD_UNCHANGED)
    assert d.dtype == np.uint16 and d[0, 0] == 0 and d[5, 5] == 600


def test_pack_archives_complete_chunks_reproducibly_and_unpack_restores_them(tmp_path):
    cache, archives, again = tmp_path / "cache", tmp_path / "arch", tmp_path / "arch2"
    root = cache / "mine"
    root.mkdir(parents=True)
    (root / SETTINGS_FILE).write_text(json.dumps({"views": 1}))
    for scene in range(writer.SCENES_PER_CHUNK + 3):  # chunk 0 complete, chunk 1 partial
        _write(root, scene, 0)
    written = pack.pack_set(cache, archives, "mine")
    assert [p.name for p in written] == ["mine_c00000.tar.xz"]
    assert pack.pack_set(cache, archives, "mine") == []  # never rewritten
    pack.pack_set(cache, again, "mine")
    assert written[0].read_bytes() == (again / "mine" / written[0].name).read_bytes()
    fresh = tmp_path / "fresh"
    n = pack.unpack_set(archives, fresh, "mine")
    assert n == writer.SCENES_PER_CHUNK * len(writer.SUFFIXES)
    assert scenes_missing(fresh / "mine", 0, writer.SCENES_PER_CHUNK, 1) == []
    assert scenes_missing(fresh / "mine", 0, writer.SCENES_PER_CHUNK + 3, 1) == [25, 26, 27]
    a = sorted((root / "c00000").iterdir())
    b = sorted((fresh / "mine" / "c00000").iterdir())
    assert [p.name for p in a] == [p.name for p in b]
    assert all(x.read_bytes() == y.read_bytes() for x, y in zip(a, b))
