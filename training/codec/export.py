"""Export a codec checkpoint: edge model files, decoders (TorchScript + ONNX), figures, golden.

    /usr/bin/python3 -m training.codec.export --ckpt training/checkpoints/codec/latest.pt \\
        --out models/codec [--golden models/golden/trained]
    /usr/bin/python3 -m training.codec.export --init-only --out DIR    # the untrained KLT codec

Per operating point k (latent step Δ_k): `encoder_<k>.egm` (FORMAT.md section 4, entropy tables
measured on integer latents of the training photos), `decoder_<k>.pt` (TorchScript) and
`decoder_<k>.onnx` (opset 10: the final clamp is a Clip, which OpenCV 4.6 imports only at ≤ 10).
Both decoders are checked against PyTorch (TorchScript via torch.jit.load, ONNX via cv2.dnn) and
the max abs errors recorded. `manifest.json` lists every file, model id and the figures measured on
the held-out photos through the full path (int8 encoder → rANS → TorchScript decoder).
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import os
import time

import cv2
import numpy as np
import torch

from . import model as M
from . import pipeline
from .entropy_tables import tables_from_latents
from .int8_export import encoder_to_model
from .int_reference import run_encoder
from .metrics import quality_u8
from .model_file import read_model, write_model
from .photos import load_split
from .train import DEFAULT_DELTAS, Codec, Crops, build


GOLDEN_CROPS = 2  # the two smallest crops keep the trained golden set small


def load_codec(ckpt: str | None, train_images) -> tuple[Codec, dict]:
    if ckpt:
        ck = torch.load(ckpt, map_location="cpu")
        codec = Codec()
        codec.load_state_dict(ck["codec"])
        return codec.eval(), {"step": ck["step"], "train_wall_s": ck["wall_s"], "checkpoint": ckpt}
    codec, _, _ = build(train_images)
    codec.train()
    with torch.no_grad():  # calibrate the activation ranges
        crops = Crops(train_images, 128, 99)
        for _ in range(5):
            codec.enc(crops.batch(8))
    return codec.eval(), {"step": 0, "train_wall_s": 0.0, "checkpoint": None}


def table_images(train_images, max_side: int = 480) -> list[np.ndarray]:
    """Training photos at the scales the edge sees (long side ≤ max_side)."""
    out = []
    for im in train_images:
        s = max_side / max(im.shape[:2])
        if s < 1:
            im = cv2.resize(im, (round(im.shape[1] * s), round(im.shape[0] * s)),
                            interpolation=cv2.INTER_AREA)
        out.append(im)
    return out


def _inline_identity_initializers(onnx_bytes: bytes) -> bytes:
    """Replace `Identity(initializer)` nodes by a copy of the initializer.

    torch's exporter de-duplicates equal weights (e.g. zero biases) into Identity nodes, which
    OpenCV 4.6's importer refuses ("Identity ... inputs.size()").
    """
    import copy

    import onnx

    m = onnx.load_from_string(onnx_bytes)
    inits = {t.name: t for t in m.graph.initializer}
    keep = []
    for node in m.graph.node:
        if node.op_type == "Identity" and node.input[0] in inits:
            t = copy.deepcopy(inits[node.input[0]])
            t.name = node.output[0]
            m.graph.initializer.append(t)
        else:
            keep.append(node)
    del m.graph.node[:]
    m.graph.node.extend(keep)
    onnx.checker.check_model(m)
    return m.SerializeToString()


def export_decoder(dec: M.Decoder, delta: float, latent_example: np.ndarray, base: str) -> dict:
    dec = dec.folded(delta)
    q = torch.tensor(latent_example, dtype=torch.float32).permute(2, 0, 1)[None].contiguous()
    with torch.no_grad():
        ref = dec(q)
        scripted = torch.jit.trace(dec, q)
    scripted.save(base + ".pt")
    loaded = torch.jit.load(base + ".pt")
    with torch.no_grad():
        ts_err = float((loaded(q) - ref).abs().max())
        q2 = q[:, :, :3, :5].contiguous()  # another size: the graph must not bake the shape in
        ts_err2 = float((loaded(q2) - dec(q2)).abs().max())
    buf = io.BytesIO()
    torch.onnx.export(dec, q, buf, opset_version=10, input_names=["latent"],
                      output_names=["rgb"], dynamic_axes={"latent": {2: "h", 3: "w"},
                                                          "rgb": {2: "H", 3: "W"}})
    with open(base + ".onnx", "wb") as f:
        f.write(_inline_identity_initializers(buf.getvalue()))
    net = cv2.dnn.readNetFromONNX(base + ".onnx")
    net.setInput(q.numpy())
    onnx_out = net.forward()
    onnx_err = float(np.abs(onnx_out - ref.numpy()).max())
    return {"torchscript_max_abs_err": ts_err, "torchscript_other_size_max_abs_err": ts_err2,
            "onnx_cv2_max_abs_err": onnx_err, "checked_latent_hw": list(latent_example.shape[:2])}


def measure(model, decoder, images: list[tuple[str, np.ndarray]]) -> dict:
    rows = []
    for name, rgb in images:
        stream, hw = pipeline.encode(model, rgb)
        out = pipeline.decode(model, decoder, stream, hw, rgb.shape[:2])
        q = quality_u8(rgb, out)
        rows.append({"image": name, "h": rgb.shape[0], "w": rgb.shape[1], "bytes": len(stream),
                     "bpp": len(stream) * 8 / (rgb.shape[0] * rgb.shape[1]), **q})
    keys = ("bytes", "bpp", "psnr", "ssim", "ms_ssim")
    return {"mean": {k: float(np.mean([r[k] for r in rows])) for k in keys}, "images": rows}


def resized(images, hw):
    h, w = hw
    return [(n, cv2.resize(im, (w, h), interpolation=cv2.INTER_AREA)) for n, im in images]


def _sha(path: str) -> str:
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--ckpt")
    ap.add_argument("--init-only", action="store_true")
    ap.add_argument("--out", default="models/codec")
    ap.add_argument("--deltas", default=DEFAULT_DELTAS)
    ap.add_argument("--golden", help="also write golden vectors of operating point 0 here")
    ap.add_argument("--quick", action="store_true", help="few images (tests)")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    if not args.ckpt and not args.init_only:
        ap.error("give --ckpt or --init-only")
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)  # --init-only: the residual branches' first convs are random
    t0 = time.time()
    train = [im for _, im in load_split("train")]
    test = load_split("test")
    if args.quick:
        train, test = train[:1], test[:1]
    codec, info = load_codec(None if args.init_only else args.ckpt, train)
    os.makedirs(args.out, exist_ok=True)
    tab_imgs = table_images(train, 240 if args.quick else 480)
    # The edge's resolutions; full-size photos: `evaluate.py --size native`.
    test_sets = {"320x240": resized(test, (240, 320)), "210x150": resized(test, (150, 210))}
    if args.quick:
        test_sets = {"320x240": resized(test, (240, 320))[:1]}
    points = []
    for k, delta in enumerate(float(d) for d in args.deltas.split(",")):
        model = encoder_to_model(codec.enc, delta, None)
        latents = [run_encoder(model, im) for im in tab_imgs]
        model.tables = tables_from_latents(latents)
        egm = os.path.join(args.out, f"encoder_{k}.egm")
        data = write_model(model)
        with open(egm, "wb") as f:
            f.write(data)
        model = read_model(data)
        base = os.path.join(args.out, f"decoder_{k}")
        checks = export_decoder(codec.dec, delta, latents[0], base)
        ts = torch.jit.load(base + ".pt")
        figures = {name: measure(model, ts, imgs) for name, imgs in test_sets.items()}
        points.append({"index": k, "delta": delta, "model_id": model.model_id.hex(),
                       "encoder": os.path.basename(egm), "encoder_bytes": len(data),
                       "encoder_sha256": _sha(egm), "decoder_torchscript": f"decoder_{k}.pt",
                       "decoder_torchscript_sha256": _sha(base + ".pt"),
                       "decoder_onnx": f"decoder_{k}.onnx", "decoder_onnx_sha256": _sha(base + ".onnx"),
                       "decoder_checks": checks, "figures": figures})
        print(f"point {k}: delta {delta} id {model.model_id.hex()} " + " ".join(
            f"{n}: {f['mean']['bpp']:.3f} bpp {f['mean']['psnr']:.2f} dB ms-ssim {f['mean']['ms_ssim']:.4f}"
            for n, f in figures.items()) + f" | ts err {checks['torchscript_max_abs_err']:.2e}"
            f" onnx err {checks['onnx_cv2_max_abs_err']:.2e}", flush=True)
        if args.golden and k == 0:
            from . import golden
            imgs = golden.load_crops()
            files = golden.build(data, {n: imgs[n] for n in list(imgs)[:GOLDEN_CROPS]})
            files["fixed_point.txt"] = ("\n".join(golden.fixed_point_cases()) + "\n").encode()
            os.makedirs(args.golden, exist_ok=True)
            files[f"encoder_{k}.egm"] = data
            for n, b in files.items():
                with open(os.path.join(args.golden, n), "wb") as f:
                    f.write(b)
    manifest = {"format": "FORMAT.md section 4 v1 (encoder), section 2 (decoder I/O)",
                "downsample": M.FACTOR, "latent_channels": M.LATENT_CHANNELS,
                "encoder_macs_320x240": M.mac_count(240, 320), **info,
                "export_wall_s": round(time.time() - t0, 1), "operating_points": points}
    with open(os.path.join(args.out, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    print(f"wrote {args.out}/manifest.json in {time.time() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
