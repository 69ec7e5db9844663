"""Smoke test of codec v2's export: train_v2 --smoke, export one operating point, load it back,
run the whole v2 path through the exported decoder."""
import hashlib
import json
import os

import numpy as np
import torch

from conftest import ROOT
from training.codec import export_v2, int_reference, pipeline_v2, train_v2
from training.codec import hyperprior as H
from training.codec.bundle import read_bundle
from training.codec.int8_export import encoder_to_model
from training.codec.metrics import quality_u8
from training.codec.photos import load_split
from training.codec.train import Codec

V1_CKPT = os.path.join(ROOT, "training", "checkpoints", "codec", "latest.pt")
DELTA = 2.0


def test_smoke_train_then_export(tmp_path):
    torch.set_num_threads(1)
    ckpt_dir = tmp_path / "ckpt"
    # From v1's checkpoint, as the real run starts: the hyper networks' ranges see real latents.
    assert train_v2.main(["--smoke", "--threads", "1", "--ckpt-dir", str(ckpt_dir),
                          "--init", V1_CKPT]) == 0
    out = tmp_path / "out"
    assert export_v2.main(["--ckpt", str(ckpt_dir / "latest.pt"), "--out", str(out), "--quick",
                           "--deltas", str(DELTA), "--agreement-images", "1",
                           "--threads", "1"]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["codec"] == "v2" and manifest["step"] == 3
    assert manifest["downsample"] == 8 and manifest["latent_channels"] == 64
    macs = manifest["edge_macs_320x240"]
    assert macs["counted_on_the_graphs"] == macs["hyperprior_mac_count"] == H.mac_count(240, 320)
    point = manifest["operating_points"][0]
    for key in ("bundle", "bundle_sha256", "model_id", "decoder_torchscript", "decoder_onnx",
                "decoder_checks", "fake_quant_agreement", "figures"):
        assert key in point, key
    data = (out / point["bundle"]).read_bytes()
    assert point["bundle"] == "codec_0.egc"
    assert hashlib.sha256(data).hexdigest() == point["bundle_sha256"]
    b = read_bundle(data)
    assert b.model_id.hex() == point["model_id"] == data[24:32].hex()
    assert abs(b.delta - DELTA) < 1e-6 and len(b.scale_tables) == H.SCALE_LEVELS

    # The encoder is the v2 checkpoint's fine-tuned one, not v1's.
    ck = torch.load(ckpt_dir / "latest.pt", map_location="cpu")
    v2 = H.HyperCodec()
    v2.load_state_dict(ck["codec"])
    v1 = Codec()
    v1.load_state_dict(torch.load(V1_CKPT, map_location="cpu")["codec"])
    mine = encoder_to_model(v2.eval().enc, DELTA, None)
    theirs = encoder_to_model(v1.eval().enc, DELTA, None)
    assert all(np.array_equal(a.weights, c.weights) for a, c in zip(b.encoder.ops, mine.ops)
               if hasattr(a, "weights"))
    assert not all(np.array_equal(a.weights, c.weights) for a, c in zip(b.encoder.ops, theirs.ops)
                   if hasattr(a, "weights"))

    # The whole v2 path through the exported TorchScript decoder.
    rgb = np.ascontiguousarray(load_split("test")[1][1][:120, :152])
    stream, hw = pipeline_v2.encode(b, rgb)
    assert hw == (15, 19)
    y = int_reference.run_encoder(b.encoder, rgb)
    assert np.array_equal(pipeline_v2.decode_symbols(b, stream, hw), y)
    ts = torch.jit.load(str(out / point["decoder_torchscript"]))
    img = pipeline_v2.decode(b, ts, stream, hw, rgb.shape[:2])
    assert img.shape == rgb.shape and quality_u8(rgb, img)["psnr"] > 18

    checks = point["decoder_checks"]
    assert checks["torchscript_max_abs_err"] < 1e-5 and checks["onnx_cv2_max_abs_err"] < 1e-3
    agree = point["fake_quant_agreement"]
    assert agree["symbols"]["y"] == 30 * 40 * 64 and agree["symbols"]["z"] == 8 * 10 * 32
    assert max(agree["mismatch_rate"].values()) < 0.05 and max(agree["max_abs_diff"].values()) <= 1
    fig = point["figures"]["320x240"]["mean"]
    assert 0 < fig["bpp"] < 8 and fig["psnr"] > 18 and 0 < fig["ms_ssim"] <= 1
    assert 4 <= fig["z_bytes"] < fig["bytes"]
