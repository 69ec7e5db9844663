"""training.detector.capacity: the runs' validation histories side by side, scored by choose's
rule; runs that evaluated different sets are refused; the card's marked section is replaced."""
import json
import pathlib

import pytest

from training.detector import capacity


def _run(tmp_path, name, rows):
    d = tmp_path / name
    d.mkdir()
    (d / "history.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    return d


def _row(step, a, b):
    return {"step": step, "train_minutes": step / 60.0,
            "render:x/render/val": {"images": 10, "image_top1": a, "objects": 20, "per_object": a},
            "synthetic:synth_val_photo": {"images": 10, "image_top1": b, "objects": 20,
                                          "per_object": b}}


def test_table_has_a_row_per_evaluated_step_with_the_mean(tmp_path):
    small = _run(tmp_path, "s", [_row(1000, 0.4, 0.6), _row(2000, 0.5, 0.7)])
    wide = _run(tmp_path, "w", [_row(1000, 0.3, 0.9)])
    text = capacity.table([("width 0.25", small), ("width 0.5", wide)])
    lines = text.splitlines()
    assert lines[0] == ("| backbone | step | training min | render/val top-1 | "
                        "synth_val_photo top-1 | mean (choose's rule) |")
    assert lines[2] == "| width 0.25 | 1000 | 16.7 | 40.0 % | 60.0 % | 50.00 % |"
    assert lines[3] == "| width 0.25 | 2000 | 33.3 | 50.0 % | 70.0 % | 60.00 % |"
    assert lines[4] == "| width 0.5 | 1000 | 16.7 | 30.0 % | 90.0 % | 60.00 % |"
    assert len(lines) == 5


def test_runs_with_other_validation_sets_are_refused(tmp_path):
    a = _run(tmp_path, "a", [_row(1000, 0.4, 0.6)])
    other = _row(1000, 0.4, 0.6)
    other["synthetic:synth_val_single"] = other.pop("synthetic:synth_val_photo")
    b = _run(tmp_path, "b", [other])
    with pytest.raises(ValueError, match="share their validation sets"):
        capacity.table([("a", a), ("b", b)])


def test_card_section_is_replaced_and_the_rest_kept(tmp_path):
    run = _run(tmp_path, "r", [_row(3000, 0.5, 0.5)])
    card = tmp_path / "card.md"
    card.write_text("before\n<!-- capacity -->\nold\n<!-- /capacity -->\nafter\n")
    assert capacity.main(["--run", f"w={run}", "--card", str(card)]) == 0
    text = card.read_text()
    assert text.startswith("before\n<!-- capacity -->\n| backbone |")
    assert "old" not in text and text.endswith("<!-- /capacity -->\nafter\n")
    assert "| w | 3000 | 50.0 | 50.0 % | 50.0 % | 50.00 % |" in text


def test_a_run_can_be_narrowed_to_one_step(tmp_path):
    run = _run(tmp_path, "r", [_row(1000, 0.4, 0.6), _row(2000, 0.5, 0.7)])
    lines = capacity.table([("shipped", tmp_path / "r@2000")]).splitlines()
    assert lines[2:] == ["| shipped | 2000 | 33.3 | 50.0 % | 70.0 % | 60.00 % |"]
    with pytest.raises(ValueError, match="no evaluation at step 1500"):
        capacity.table([("shipped", pathlib.Path(f"{run}@1500"))])


def test_train_rewrites_the_history_instead_of_appending_to_an_old_one(tmp_path):
    # A run started afresh beside a committed history.jsonl (no last.pt) must not list the
    # same steps twice, or the capacity table would show each width twice.
    from training.detector import train

    path = tmp_path / "history.jsonl"
    path.write_text(json.dumps(_row(1000, 0.1, 0.1)) + "\n" + json.dumps(_row(2000, 0.2, 0.2)) + "\n")
    train.write_history(path, [_row(1000, 0.4, 0.6)])
    rows = capacity.history(tmp_path)
    assert [r["step"] for r in rows] == [1000]
    assert rows[0]["render:x/render/val"]["image_top1"] == 0.4
    assert not (tmp_path / "history.tmp").exists()
