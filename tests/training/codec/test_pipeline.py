"""Smoke test of the whole Python pipeline: train a few steps, export, load, measure."""

import json
import os

import numpy as np
import torch

from training.codec import export, int_reference, model as M, train
from training.codec.int8_export import encoder_to_model
from training.codec.model_file import read_model, write_model
from training.codec.photos import load_split


def test_int8_file_agrees_with_the_fake_quant_model():
    torch.set_num_threads(1)
    images = [im for _, im in load_split("train")[:3]]
    codec, _, _ = train.build(images)
    codec.train()
    crops = train.Crops(images, 64, 0)
    with torch.no_grad():
        for _ in range(3):
            codec.enc(crops.batch(4))
    codec.eval()
    rgb = load_split("test")[0][1][:96, :120]
    model = read_model(write_model(encoder_to_model(codec.enc, 0.5, None)))
    latent = int_reference.run_encoder(model, rgb)
    with torch.no_grad():
        x = torch.tensor(rgb / 255.0, dtype=torch.float32).permute(2, 0, 1)[None]
        q = M.quantize_latent(codec.enc(x), 0.5)[0].permute(1, 2, 0).numpy()
    diff = np.abs(q.astype(np.int64) - latent.astype(np.int64))
    assert diff.max() <= 1 and (diff > 0).mean() < 1e-3
    assert np.abs(latent).max() > 3  # a real signal, not all zeros


def test_smoke_train_then_export(tmp_path):
    ckpt_dir = tmp_path / "ckpt"
    assert train.main(["--smoke", "--threads", "1", "--ckpt-dir", str(ckpt_dir)]) == 0
    log = (ckpt_dir / "train_log.csv").read_text().splitlines()
    assert len([r for r in log if r.startswith("train,")]) == 3
    out = tmp_path / "out"
    assert export.main(["--ckpt", str(ckpt_dir / "latest.pt"), "--out", str(out), "--quick",
                        "--deltas", "1.0", "--threads", "1"]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    point = manifest["operating_points"][0]
    assert manifest["step"] == 3
    model = read_model((out / point["encoder"]).read_bytes())
    assert model.model_id.hex() == point["model_id"] and abs(model.delta - 1.0) < 1e-6
    checks = point["decoder_checks"]
    assert checks["torchscript_max_abs_err"] < 1e-5
    assert checks["onnx_cv2_max_abs_err"] < 1e-3
    fig = point["figures"]["320x240"]["mean"]
    assert 0 < fig["bpp"] < 8 and fig["psnr"] > 12 and 0 < fig["ms_ssim"] <= 1
    assert os.path.getsize(out / point["decoder_onnx"]) < 4 * 1024 * 1024


def test_resume_continues_from_the_checkpoint(tmp_path):
    ckpt_dir = str(tmp_path / "ckpt")
    assert train.main(["--smoke", "--threads", "1", "--ckpt-dir", ckpt_dir]) == 0
    first = torch.load(os.path.join(ckpt_dir, "latest.pt"))
    assert first["step"] == 3
    assert train.main(["--smoke", "--threads", "1", "--ckpt-dir", ckpt_dir, "--resume"]) == 0
    # --smoke stops at step 3, so a resumed smoke run has nothing left to do ...
    assert torch.load(os.path.join(ckpt_dir, "latest.pt"))["step"] == 3
    assert train.main(["--threads", "1", "--ckpt-dir", ckpt_dir, "--resume", "--steps", "5",
                       "--batch", "2", "--crop", "32", "--eval-every", "0"]) == 0
    again = torch.load(os.path.join(ckpt_dir, "latest.pt"))
    assert again["step"] == 5 and again["wall_s"] >= first["wall_s"]
    steps = [int(r.split(",")[2]) for r in open(os.path.join(ckpt_dir, "train_log.csv"))
             if r.startswith("train,")]
    assert steps == [1, 2, 3] and again["args"]["resume"]
