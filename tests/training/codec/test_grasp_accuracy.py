"""The grasp-accuracy-through-the-codec tool on two generated scenes (the C++ evaluator scores)."""
import json
import os

import pytest

from training.codec import grasp_accuracy

needs_binaries = pytest.mark.skipif(
    not (os.environ.get("EDGEGRASP_EVAL_GRASPS") and os.environ.get("EDGEGRASP_SCENES")),
    reason="needs the built edgegrasp-eval-grasps and edgegrasp-scenes (ctest sets both)")


@needs_binaries
def test_tiny_run_scores_original_codec_and_jpeg_at_equal_bytes(tmp_path):
    assert grasp_accuracy.main(["--tiny", "--out", str(tmp_path), "--threads", "1"]) == 0
    res = json.load(open(tmp_path / "results.json"))
    rows = res["sets"]["tiny"]["rows"]
    assert res["sets"]["tiny"]["images"] == 2
    assert set(rows) == {"original", "point0", "jpeg@point0"}
    assert rows["original"]["bytes"] == 320 * 240 * 3
    ours, jpeg = rows["point0"], rows["jpeg@point0"]
    assert 0 < ours["bytes"] < rows["original"]["bytes"] / 10
    # JPEG was searched to our byte budget: within 5 % unless the miss is counted.
    assert jpeg["budget_misses"] > 0 or abs(jpeg["bytes"] - ours["bytes"]) <= 0.05 * ours["bytes"]
    for r in rows.values():
        assert 0.0 <= r["top1"] <= 100.0 and 0.0 <= r["per_object"] <= 100.0
        assert r["top1_n"].endswith("/2")
        assert int(r["per_object_n"].split("/")[1]) >= 4  # 2-3 objects per scene
    table = (tmp_path / "table.md").read_text()
    assert "| codec point 0" in table and "| original (raw RGB) |" in table
    assert res["codec"] == "v1"
    assert (tmp_path / "accuracy.png").stat().st_size > 1000


V2_MODELS = os.path.join(os.path.dirname(__file__), "..", "..", "..", "models", "codec_v2")


def _v2_available():
    try:
        from training.codec import bundle, pipeline_v2  # noqa: F401
    except ImportError:
        return False
    return os.path.exists(os.path.join(V2_MODELS, "manifest.json"))


@needs_binaries
@pytest.mark.skipif(not _v2_available(), reason="pipeline_v2/bundle or models/codec_v2 not there yet")
def test_tiny_run_through_the_v2_codec(tmp_path):
    assert grasp_accuracy.main(["--tiny", "--models", V2_MODELS, "--out", str(tmp_path),
                                "--threads", "1"]) == 0
    res = json.load(open(tmp_path / "results.json"))
    assert res["codec"] == "v2"
    rows = res["sets"]["tiny"]["rows"]
    assert set(rows) == {"original", "point0", "jpeg@point0"}
    assert 0 < rows["point0"]["bytes"] < rows["original"]["bytes"] / 10
    assert rows["point0"]["top1_n"].endswith("/2")
    assert "| codec v2 point 0" in (tmp_path / "table.md").read_text()


def test_unknown_points_are_refused(tmp_path):
    with pytest.raises(ValueError, match="points"):
        grasp_accuracy.run(os.path.join(os.path.dirname(V2_MODELS), "codec"), [], "models/detector",
                           tmp_path, points=[99])


def test_set_specs_are_parsed_and_bad_ones_refused(tmp_path):
    for d in ("a", "b/c"):
        (tmp_path / d).mkdir(parents=True)
    assert grasp_accuracy.parse_set(f"{tmp_path}/b:7") == ("b", tmp_path / "b", 7)
    for bad in ("synth_test_clutter", f"{tmp_path}/a:0", f"{tmp_path}/a:x"):
        with pytest.raises(ValueError, match="--sets"):
            grasp_accuracy.parse_set(bad)
    with pytest.raises(FileNotFoundError, match="render:no_such_set"):
        grasp_accuracy.parse_set("render:no_such_set:5")
