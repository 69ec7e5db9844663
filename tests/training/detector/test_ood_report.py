"""training.detector.ood_report and choose: the evaluator's summary is read into numbers, a missing
line is an error (never a silent zero), the table lists every model on every set, and the chosen
checkpoint is the best mean validation step whose weights were kept."""
import pytest

from training.common import eval_grasps
from training.detector import ood_report

OUTPUT = """images: 196 (single-object 62), objects: 677
image-wise top-1: 41.84 % (82/196)
image-wise top-5: 55.10 % (108/196)
images with no grasp: 19.39 % (38/196)
image-wise top-1, single-object images: 20.97 % (13/62)
per-object: 25.85 % (175/677)
wrong best grasps: 114: no grasp 38 (33.3 %), on background 31 (27.2 %), wrong angle 3 (2.6 %), size 0 (0.0 %), wrong position 42 (36.8 %)
"""


def test_parse_output_reads_every_figure():
    row = eval_grasps.parse_output(OUTPUT)
    assert row["images"] == 196 and row["objects"] == 677
    assert row["top1"] == pytest.approx(41.84) and row["top5"] == pytest.approx(55.10)
    assert row["no_grasp"] == pytest.approx(19.39) and row["per_object"] == pytest.approx(25.85)
    assert row["failures"] == {"no grasp": 38, "on background": 31, "wrong angle": 3, "size": 0,
                               "wrong position": 42}


def test_parse_output_refuses_a_missing_line():
    with pytest.raises(RuntimeError, match="per_object"):
        eval_grasps.parse_output(OUTPUT.replace("per-object", "per object"))


def test_table_has_a_cell_per_model_and_set():
    row = eval_grasps.parse_output(OUTPUT)
    res = {"models": {"a": "A", "b": "B"},
           "sets": [dict(role="validation", label="v", spec="x:v", results={"a": row, "b": row}),
                    dict(role="test", label="t", spec="x:t", results={"a": row, "b": row})]}
    md = ood_report.table_md(res)
    assert "| validation: v (196) | 41.84 % / 25.85 % / 19.39 % (55.10 %) | 41.84 %" in md
    assert "- t: a 38 / 31 / 3 / 0 / 42; b 38 / 31 / 3 / 0 / 42" in md
    assert "- v:" not in md  # failure counts are given for test sets only


def test_choose_takes_the_best_mean_validation_step(tmp_path):
    import json

    from training.detector import choose
    rows = [{"step": 500, "a": {"image_top1": 0.5}, "b": {"image_top1": 0.9}},
            {"step": 1000, "a": {"image_top1": 0.8}, "b": {"image_top1": 0.7}},
            {"step": 1500, "a": {"image_top1": 0.9}, "b": {"image_top1": 0.6}},
            {"step": 2000, "a": {"image_top1": 0.99}, "b": {"image_top1": 0.99}}]
    (tmp_path / "history.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    for step in (500, 1000, 1500):  # step 2000's weights were not kept: it cannot be chosen
        (tmp_path / f"step_{step:06d}.pt").write_bytes(b"")
    ranked = choose.ranking(tmp_path)
    assert [r[1] for r in ranked] == [1000, 1500, 500]  # 0.75, 0.75 (tie: earlier), 0.70
    assert ranked[0][2] == tmp_path / "step_001000.pt"
