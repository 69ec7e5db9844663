"""Export the detector's two graphs (TorchScript for LibTorch, ONNX for OpenCV DNN), the
post-processing parameters, and golden vectors for detect/'s tests.

  /usr/bin/python3 -m training.detector.export [--checkpoint training/checkpoints/detector/last.pt]

Writes models/detector/{backbone_rpn,roi_head}.{pt,onnx}, detector.cfg (the parameters C++ reads),
export_report.json (max abs errors of TorchScript and cv2.dnn against eager PyTorch) and
tests/data/detector/golden/ (image, graph outputs, proposals, pooled features, grasps).
"""
from __future__ import annotations

import argparse
import json
import pathlib
import shutil
import sys

import cv2
import numpy as np
import torch

from . import synthetic
from .datasets import make_dataset
from .postprocess import detect
from .train import DEFAULT_OUT, load_checkpoint

REPO = synthetic.REPO
MODELS = REPO / "models" / "detector"
GOLDEN = REPO / "tests" / "data" / "detector" / "golden"
GOLDEN_POOLED_ROWS = 16  # pooled features of the first proposals only: 16 x C x 7 x 7 floats


def write_cfg(cfg, path: pathlib.Path, height: int, width: int):
    """`key value [value...]` lines, read by detect/'s DetectorParams loader."""
    rows = {
        "input_height": height, "input_width": width, "feature_stride": cfg.feature_stride,
        "feature_channels": cfg.feature_channels, "num_angle_bins": cfg.num_angle_bins,
        "anchor_sizes": cfg.anchor_sizes, "anchor_ratios": cfg.anchor_ratios,
        "rpn_box_weights": cfg.rpn_box_weights, "head_box_weights": cfg.head_box_weights,
        "box_clip": cfg.box_clip, "pre_nms_top_n": cfg.pre_nms_top_n_test,
        "post_nms_top_n": cfg.post_nms_top_n_test, "rpn_nms_iou": cfg.rpn_nms_iou,
        "min_box_size": cfg.min_box_size, "roi_size": cfg.roi_size,
        "roi_sampling_ratio": cfg.roi_sampling_ratio, "roi_aligned": int(cfg.roi_aligned),
        "grasp_nms_iou": cfg.grasp_nms_iou, "max_grasps": cfg.max_grasps,
    }
    lines = ["# edgegrasp detector post-processing parameters (written by training.detector.export)"]
    for k, v in rows.items():
        vals = v if isinstance(v, (tuple, list)) else (v,)
        lines.append(k + " " + " ".join(repr(float(x)) if isinstance(x, float) else str(x)
                                        for x in vals))
    path.write_text("\n".join(lines) + "\n")


def save_tensor(dir_: pathlib.Path, name: str, t: torch.Tensor, manifest: list):
    a = t.detach().to(torch.float32).contiguous().numpy()
    a.astype("<f4").tofile(dir_ / f"{name}.f32")
    manifest.append(f"{name} " + " ".join(str(d) for d in a.shape))


def cv2_run(path: pathlib.Path, inputs: dict, outputs: list):
    net = cv2.dnn.readNetFromONNX(str(path))
    for name, value in inputs.items():
        net.setInput(value, name)
    return net.forward(outputs)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--checkpoint", type=pathlib.Path, default=DEFAULT_OUT / "last.pt")
    ap.add_argument("--out", type=pathlib.Path, default=MODELS)
    ap.add_argument("--golden", type=pathlib.Path, default=GOLDEN)
    ap.add_argument("--golden-images", type=int, default=2)
    ap.add_argument("--golden-data", type=pathlib.Path,
                    help="Cornell-format folder for the golden images (default: synth_test_clutter)")
    ap.add_argument("--opset", type=int, default=11)
    args = ap.parse_args(argv)
    torch.set_num_threads(2)
    model, ck = load_checkpoint(args.checkpoint)
    model.eval()
    cfg = model.cfg
    args.out.mkdir(parents=True, exist_ok=True)
    height, width = 240, 320
    image = torch.rand(1, 3, height, width, generator=torch.Generator().manual_seed(0))

    bb, head = model.backbone_rpn, model.roi_head
    with torch.no_grad():
        ref_bb = bb(image)
        pooled_example = torch.rand(8, cfg.feature_channels, cfg.roi_size, cfg.roi_size)
        ref_head = head(pooled_example)
        ts_bb = torch.jit.trace(bb, image)
        ts_head = torch.jit.trace(head, pooled_example)
    ts_bb.save(str(args.out / "backbone_rpn.pt"))
    ts_head.save(str(args.out / "roi_head.pt"))
    torch.onnx.export(bb, image, str(args.out / "backbone_rpn.onnx"), opset_version=args.opset,
                      input_names=["image"], output_names=["features", "rpn_logits", "rpn_deltas"],
                      dynamic_axes={"image": {2: "height", 3: "width"}})
    torch.onnx.export(head, pooled_example, str(args.out / "roi_head.onnx"),
                      opset_version=args.opset, input_names=["pooled"],
                      output_names=["cls_logits", "bbox_deltas"],
                      dynamic_axes={"pooled": {0: "rois"}, "cls_logits": {0: "rois"},
                                    "bbox_deltas": {0: "rois"}})
    write_cfg(cfg, args.out / "detector.cfg", height, width)

    # Verify: TorchScript reloaded and OpenCV DNN against eager PyTorch.
    report = dict(checkpoint=str(args.checkpoint.relative_to(REPO) if args.checkpoint.is_absolute()
                                 and REPO in args.checkpoint.parents else args.checkpoint),
                  step=ck["step"], train_minutes=round(ck["train_seconds"] / 60, 2),
                  opset=args.opset)
    with torch.no_grad():
        jb = torch.jit.load(str(args.out / "backbone_rpn.pt"))(image)
        jh = torch.jit.load(str(args.out / "roi_head.pt"))(pooled_example)
    names_bb = ["features", "rpn_logits", "rpn_deltas"]
    names_head = ["cls_logits", "bbox_deltas"]
    report["torchscript_max_abs_err"] = {
        n: float((a - b).abs().max()) for n, a, b in zip(names_bb + names_head, (*jb, *jh),
                                                         (*ref_bb, *ref_head))}
    cv_bb = cv2_run(args.out / "backbone_rpn.onnx", {"image": image.numpy()}, names_bb)
    cv_head = cv2_run(args.out / "roi_head.onnx", {"pooled": pooled_example.numpy()}, names_head)
    report["opencv_dnn_max_abs_err"] = {
        n: float(np.abs(a - b.numpy()).max()) for n, a, b in zip(names_bb + names_head,
                                                                 (*cv_bb, *cv_head),
                                                                 (*ref_bb, *ref_head))}
    report["opencv_version"] = cv2.__version__
    report["torch_version"] = torch.__version__
    (args.out / "export_report.json").write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))

    # Golden vectors from held-out synthetic scenes.
    if args.golden.exists():
        shutil.rmtree(args.golden)
    args.golden.mkdir(parents=True)
    ds = make_dataset("synthetic", args.golden_data or synthetic.ensure("synth_test_clutter"))
    manifest = []
    for gi in range(args.golden_images):
        sample = ds[gi]
        src = ds.images[gi]
        shutil.copy(src, args.golden / f"image{gi}.png")
        out = detect(model, sample["image"].unsqueeze(0))
        prefix = f"image{gi}_"
        for key in ("features", "rpn_logits", "rpn_deltas", "proposals", "proposal_scores",
                    "cls_logits", "bbox_deltas", "grasps", "scores"):
            save_tensor(args.golden, prefix + key, out[key], manifest)
        save_tensor(args.golden, prefix + "pooled", out["pooled"][:GOLDEN_POOLED_ROWS], manifest)
        save_tensor(args.golden, prefix + "classes", out["classes"].float(), manifest)
    (args.golden / "manifest.txt").write_text(
        "# name dims... ; each tensor is <name>.f32, little-endian float32, row-major\n"
        + "\n".join(manifest) + "\n")
    shutil.copy(args.out / "detector.cfg", args.golden / "detector.cfg")
    print(f"golden vectors: {len(manifest)} tensors in {args.golden}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
