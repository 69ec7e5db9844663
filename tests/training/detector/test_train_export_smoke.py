"""Training smoke (a few steps, resume), evaluation and export on a Cornell-layout fixture."""
import json

import torch

from fixtures import write_cornell
from training.detector import export, train
from training.detector.evaluate import evaluate
from training.detector.datasets import CornellDataset


def test_train_resume_evaluate_export(tmp_path):
    data = tmp_path / "cornell"
    write_cornell(data, count=4)
    out = tmp_path / "ck"
    args = ["--smoke", "--width", "0.25", "--data", f"cornell:{data}", "--out", str(out),
            "--threads", "1"]
    assert train.main(args) == 0
    ck = torch.load(out / "last.pt")
    assert ck["step"] == 3 and ck["train_seconds"] > 0
    # --resume continues from the checkpoint to the new total.
    assert train.main(args[:1] + ["--resume"] + args[1:]) == 0  # smoke keeps steps = 3: no-op
    assert torch.load(out / "last.pt")["step"] == 3
    model, _ = train.load_checkpoint(out / "last.pt")
    r = evaluate(model, CornellDataset(data))
    assert r["images"] == 4 and 0.0 <= r["image_top1"] <= 1.0

    models = tmp_path / "models"
    golden = tmp_path / "golden"
    assert export.main(["--checkpoint", str(out / "last.pt"), "--out", str(models),
                        "--golden", str(golden), "--golden-data", str(data)]) == 0
    report = json.loads((models / "export_report.json").read_text())
    assert max(report["torchscript_max_abs_err"].values()) < 1e-4
    assert max(report["opencv_dnn_max_abs_err"].values()) < 1e-3
    for f in ("backbone_rpn.pt", "roi_head.pt", "backbone_rpn.onnx", "roi_head.onnx", "detector.cfg"):
        assert (models / f).stat().st_size > 0
    assert "image0_grasps" in (golden / "manifest.txt").read_text()
