"""Export a codec v2 checkpoint: one bundle per operating point, decoders, checks, figures.

    /usr/bin/python3 -m training.codec.export_v2 [--ckpt training/checkpoints/codec_v2/latest.pt] \\
        [--out models/codec_v2]

Per operating point k (latent step Δ_k, the checkpoint's args.deltas unless --deltas):
- `codec_<k>.egc`, the bundle of FORMAT.md section 5: the v2 checkpoint's own (fine-tuned) encoder
  at Δ_k with v1-style per-channel y tables (kept so the file is a valid section 4 file; v2 streams
  do not use them), h_a with ẑ's factorized per-channel tables, h_s (requantised to V_STEP) and the
  64 scale tables. The y and ẑ tables are measured on integer latents of the training photos
  (photos "train" + "wider", long side ≤ 480) like export.py measures v1's;
- `decoder_<k>.pt` / `decoder_<k>.onnx`, exactly as export.export_decoder writes v1's (FORMAT.md
  section 2's decoder I/O), checked against the float model (TorchScript; ONNX via cv2.dnn).

Two more checks per point, recorded in manifest.json: the integer path (pipeline_v2) against the
model's fake-quant forward on held-out frames (`fake_quant_agreement`: mismatching symbols of y,
of ẑ and of the scale index k; they differ by ±1 where section 1's double rounding — SRDHM, then
the rounding shift — and the model's single rounding part, see AGREEMENT_NOTE), and the edge MACs
counted on the exported graphs against hyperprior.mac_count. Figures: the held-out photos
(photos "test") through the whole v2 path (int8 encoder, h_a, h_s, rANS, TorchScript decoder) at
320×240 and 210×150; a point's `bytes` is the whole FRAME data (header and both streams).
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np
import torch

from . import hyperprior as H
from . import model as M
from . import pipeline_v2
from .bundle import Bundle, read_bundle, write_bundle
from .entropy_tables import tables_from_latents
from .export import _sha, export_decoder, resized, table_images
from .int8_export import encoder_to_model, hyper_decoder_to_model, hyper_encoder_to_model
from .int_reference import run_encoder, run_graph
from .metrics import quality_u8
from .model_file import AddOp, ConvOp, ModelFile
from .photos import load_split

DEFAULT_CKPT = "training/checkpoints/codec_v2/latest.pt"
AGREEMENT_SIZE = (240, 320)  # the edge's frame: its 30 × 40 latent makes h_s crop its 32 × 40 grid


def load_codec(path: str) -> tuple[H.HyperCodec, dict, str]:
    """The HyperCodec of a train_v2 checkpoint (eval mode), its info and its operating points."""
    ck = torch.load(path, map_location="cpu")
    codec = H.HyperCodec()
    codec.load_state_dict(ck["codec"])
    a = ck["args"]
    a = a if isinstance(a, dict) else vars(a)
    info = {"step": ck["step"], "train_wall_s": ck["wall_s"], "checkpoint": path,
            "train_args": {k: a[k] for k in ("batch", "crop", "deltas", "lam", "l1_weight",
                                              "chroma_weight", "adv_weight", "adv_start", "lr",
                                              "lr_hyper", "scenes", "renders", "seed") if k in a}}
    return codec.eval(), info, ck["args"]["deltas"]


def build_bundle(codec: H.HyperCodec, delta: float, table_imgs: list[np.ndarray]) -> Bundle:
    """Operating point Δ of `codec` as a bundle, the y and ẑ tables measured on `table_imgs`."""
    try:
        enc = encoder_to_model(codec.enc, delta, None)
        ha = hyper_encoder_to_model(codec.h_a, None)
        hs = hyper_decoder_to_model(codec.h_s, H.V_STEP)
    except ValueError as e:  # e.g. an activation range never calibrated on real latents
        raise ValueError(f"operating point Δ = {delta}: the model does not export: {e}") from e
    ys = [run_encoder(enc, im) for im in table_imgs]
    enc.tables = tables_from_latents(ys)
    ha.tables = tables_from_latents([run_graph(ha, y) for y in ys])
    return Bundle(enc, ha, hs, H.scale_tables())


def graph_macs(model: ModelFile, h: int, w: int, crop: tuple[int, int] | None = None) -> int:
    """Multiply-accumulates of the model's CONV ops for an h × w input (ADD: none; D2S moves
    values), with the last op's input cropped to `crop` (a hyper-decoder's, section 4)."""
    hw, macs = {0: (h, w)}, 0
    for i, op in enumerate(model.ops):
        if isinstance(op, ConvOp):
            ih, iw = hw[op.in_tensor]
            if crop is not None and i == len(model.ops) - 1:
                ih, iw = crop
            oh = (ih + op.pad_top + op.pad_bottom - op.k_h) // op.stride_h + 1
            ow = (iw + op.pad_left + op.pad_right - op.k_w) // op.stride_w + 1
            hw[op.out_tensor] = (oh, ow)
            macs += oh * ow * op.out_ch * op.k_h * op.k_w * op.in_ch
        elif isinstance(op, AddOp):
            hw[op.out_tensor] = hw[op.in1_tensor]
        else:
            ih, iw = hw[op.in_tensor]
            hw[op.out_tensor] = (ih * op.block, iw * op.block)
    return macs


def edge_macs(b: Bundle, h: int, w: int) -> dict:
    """The edge's MACs per part for an h × w frame, counted on the bundle's graphs."""
    f = b.downsample
    lh, lw = -(-h // f), -(-w // f)
    zh, zw = pipeline_v2.output_hw(b.hyper_encoder, lh, lw)
    out = {"encoder": graph_macs(b.encoder, lh * f, lw * f),
           "hyper_encoder": graph_macs(b.hyper_encoder, lh, lw),
           "hyper_decoder": graph_macs(b.hyper_decoder, zh, zw, crop=(lh, lw))}
    out["edge_total"] = sum(out.values())
    return out


def agreement_crops(test_images: list[np.ndarray], count: int) -> list[np.ndarray]:
    """`count` held-out frames of AGREEMENT_SIZE (photos resized, as the edge would see them)."""
    return [im for _, im in resized([("", im) for im in test_images[:count]], AGREEMENT_SIZE)]


AGREEMENT_NOTE = (
    "The integer path is FORMAT.md section 1's: SRDHM then a rounding shift, two roundings, where "
    "the fake-quant model rounds once; a value within 2^(shift-1) of a .5 boundary can round the "
    "other way (±1), and a changed int8 activation changes the layers after it. v1's encoder "
    "shows the same (0.7 % of y at Δ 1.59 on a held-out frame). Decoding never depends on it: "
    "edge and server both run the integer h_s.")


@torch.no_grad()
def fake_quant_agreement(codec: H.HyperCodec, b: Bundle, delta: float,
                         images: list[np.ndarray]) -> dict:
    """Mismatching symbols between the integer path and the fake-quant model on `images`:
    y (encoder), ẑ (h_a on the float q, and on the integer y alone) and k (h_s on the integer ẑ)."""
    n = {"y": 0, "z": 0, "z_from_int_y": 0, "k_from_int_z": 0}
    total = {"y": 0, "z": 0, "k": 0}
    max_diff = {"y": 0, "z": 0, "k": 0}
    for rgb in images:
        y_int = run_encoder(b.encoder, rgb)
        z_int = run_graph(b.hyper_encoder, y_int)
        k_int = pipeline_v2.hyper_path(b, z_int, y_int.shape[:2])
        x = torch.tensor(rgb / 255.0, dtype=torch.float32).permute(2, 0, 1)[None]
        q = M.quantize_latent(codec.enc(M.pad_to_factor(x)), delta)
        z_fq = torch.clamp(torch.round(codec.h_a(q)), -128, 127)
        q_int = torch.tensor(y_int, dtype=torch.float32).permute(2, 0, 1)[None]
        z_fq_int = torch.clamp(torch.round(codec.h_a(q_int)), -128, 127)
        zt = torch.tensor(z_int, dtype=torch.float32).permute(2, 0, 1)[None]
        k_fq = H.scale_index(codec.h_s(zt, y_int.shape[0], y_int.shape[1]))

        def nhwc(t):
            return t[0].permute(1, 2, 0).numpy().astype(np.int64)

        for key, a, ref in (("y", nhwc(q), y_int), ("z", nhwc(z_fq), z_int),
                            ("z_from_int_y", nhwc(z_fq_int), z_int),
                            ("k_from_int_z", nhwc(k_fq), k_int)):
            d = np.abs(a - ref.astype(np.int64))
            n[key] += int((d > 0).sum())
            short = key[0]
            max_diff[short] = max(max_diff[short], int(d.max()))
        total["y"] += y_int.size
        total["z"] += z_int.size
        total["k"] += k_int.size
    rate = {key: n[key] / max(1, total[key[0]]) for key in n}
    return {"images": len(images), "hw": list(AGREEMENT_SIZE), "mismatches": n,
            "symbols": total, "mismatch_rate": rate, "max_abs_diff": max_diff,
            "note": AGREEMENT_NOTE}


def measure(b: Bundle, decoder, images: list[tuple[str, np.ndarray]]) -> dict:
    """The held-out photos through the whole v2 path; bytes = FRAME data (header + both streams)."""
    rows = []
    for name, rgb in images:
        data, hw = pipeline_v2.encode(b, rgb)
        out = pipeline_v2.decode(b, decoder, data, hw, rgb.shape[:2])
        z_bytes = int.from_bytes(data[4:8], "little")
        px = rgb.shape[0] * rgb.shape[1]
        rows.append({"image": name, "h": rgb.shape[0], "w": rgb.shape[1], "bytes": len(data),
                     "z_bytes": z_bytes, "bpp": len(data) * 8 / px, **quality_u8(rgb, out)})
    keys = ("bytes", "z_bytes", "bpp", "psnr", "ssim", "ms_ssim")
    return {"mean": {k: float(np.mean([r[k] for r in rows])) for k in keys}, "images": rows}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--ckpt", default=DEFAULT_CKPT)
    ap.add_argument("--out", default="models/codec_v2")
    ap.add_argument("--deltas", help="comma-separated Δ (default: the checkpoint's args.deltas)")
    ap.add_argument("--agreement-images", type=int, default=4,
                    help="held-out frames of the fake-quant agreement check")
    ap.add_argument("--quick", action="store_true", help="few images (tests)")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    t0 = time.time()
    codec, info, ck_deltas = load_codec(args.ckpt)
    deltas = [float(d) for d in (args.deltas or ck_deltas).split(",")]
    train = [im for _, im in load_split("train")]
    test = load_split("test")
    if args.quick:
        train, test = train[:1], test[:1]
    else:
        train += [im for _, im in load_split("wider")]
    tab_imgs = table_images(train, 240 if args.quick else 480)
    test_sets = {"320x240": resized(test, (240, 320)), "210x150": resized(test, (150, 210))}
    if args.quick:
        test_sets = {"320x240": test_sets["320x240"][:1]}
    agree_imgs = agreement_crops([im for _, im in test], args.agreement_images)
    os.makedirs(args.out, exist_ok=True)
    points, macs = [], None
    for k, delta in enumerate(deltas):
        t_point = time.time()
        data = write_bundle(build_bundle(codec, delta, tab_imgs))
        path = os.path.join(args.out, f"codec_{k}.egc")
        with open(path, "wb") as f:
            f.write(data)
        b = read_bundle(data)
        if macs is None:
            macs = edge_macs(b, 240, 320)
        base = os.path.join(args.out, f"decoder_{k}")
        y0 = run_encoder(b.encoder, tab_imgs[0])
        checks = export_decoder(codec.dec, delta, y0, base)
        ts = torch.jit.load(base + ".pt")
        agreement = fake_quant_agreement(codec, b, delta, agree_imgs)
        figures = {name: measure(b, ts, imgs) for name, imgs in test_sets.items()}
        points.append({
            "index": k, "delta": delta, "model_id": b.model_id.hex(),
            "bundle": os.path.basename(path), "bundle_bytes": len(data),
            "bundle_sha256": _sha(path), "encoder_id": b.encoder.model_id.hex(),
            "hyper_encoder_id": b.hyper_encoder.model_id.hex(),
            "hyper_decoder_id": b.hyper_decoder.model_id.hex(),
            "z_table_symbols": [t.n for t in b.hyper_encoder.tables],
            "decoder_torchscript": f"decoder_{k}.pt",
            "decoder_torchscript_sha256": _sha(base + ".pt"),
            "decoder_onnx": f"decoder_{k}.onnx", "decoder_onnx_sha256": _sha(base + ".onnx"),
            "decoder_checks": checks, "fake_quant_agreement": agreement, "figures": figures,
            "export_s": round(time.time() - t_point, 1)})
        mm = agreement["mismatches"]
        print(f"point {k}: delta {delta} id {b.model_id.hex()} " + " ".join(
            f"{n}: {f['mean']['bpp']:.3f} bpp {f['mean']['psnr']:.2f} dB ms-ssim "
            f"{f['mean']['ms_ssim']:.4f}" for n, f in figures.items())
            + f" | ts err {checks['torchscript_max_abs_err']:.2e}"
            f" onnx err {checks['onnx_cv2_max_abs_err']:.2e} | fake-quant mismatches y {mm['y']}"
            f" z {mm['z']} k {mm['k_from_int_z']} | {time.time() - t_point:.0f} s", flush=True)
    manifest = {"codec": "v2",
                "format": "FORMAT.md section 5 (bundle, v2 bitstream), section 4 (its files), "
                          "section 2 (decoder I/O)",
                "downsample": M.FACTOR, "latent_channels": M.LATENT_CHANNELS,
                "hyper_channels": H.Z_CHANNELS, "scale_levels": H.SCALE_LEVELS, "v_step": H.V_STEP,
                "encoder_macs_320x240": M.mac_count(240, 320),
                "edge_macs_320x240": {"counted_on_the_graphs": macs,
                                      "hyperprior_mac_count": H.mac_count(240, 320)},
                **info, "export_wall_s": round(time.time() - t0, 1), "operating_points": points}
    with open(os.path.join(args.out, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    print(f"wrote {args.out}/manifest.json in {time.time() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
