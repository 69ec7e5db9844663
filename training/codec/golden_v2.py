"""Golden vectors of codec v2's integer hyper path, for the C++ (tests/data/codec_v2/).

    /usr/bin/python3 -m training.codec.golden_v2            # regenerate tests/data/codec_v2/
    /usr/bin/python3 -m training.codec.golden_v2 --check    # regenerate in memory and compare

The chain, every step integer and bit-exact (FORMAT.md sections 1–3):
image (uint8) → y, the int8 latent of the v1 random golden model (models/golden/random_model.egm)
→ hyper-encoder h_a → ẑ (int8) → hyper-decoder h_s (two DEPTH_TO_SPACE) → v (int8)
→ scale index k = (v + 128) >> 2 → bitstreams: ẑ with its factorized per-channel tables (the
hyper-encoder file's ENTR, v1's coder) and y with the 64 Laplace scale tables indexed by k
(rans.encode_indexed; the tables are tests/data/entropy/indexed/tables.bin).
The whole path as the edge sends it: `bundle.egc` (FORMAT.md section 5: the encoder, h_a, h_s and
the scale tables in one file) and per crop `<name>.frame.bin`, pipeline_v2.encode's FRAME LATENT
data (the 8-byte v2 header, the ẑ stream, the y stream).

h_a and h_s are hyperprior.HyperEncoder/HyperDecoder with seeded random weights (both last convs
re-drawn wider, so ẑ spans several integers and k most of the table), their activation ranges calibrated on y of
training photos; z's tables are measured on the same photos and kept narrow so escapes occur.
Images are 64×64, 96×128 and 40×56 crops of held-out photos: latents of 8×8 and 12×16 (sides
multiples of 4: h_s's 1/8 grid is the latent's) and 5×7 (h_s's 8×8 grid is cropped to 5×7 before
its last conv, as hyperprior.HyperDecoder does and as 320×240's 30×40 latent needs).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import struct
import sys

import numpy as np

from . import golden, int_reference, pipeline_v2, rans
from .bundle import Bundle, write_bundle
from .entropy_tables import tables_from_latents
from .golden_indexed import DEFAULT_OUT as INDEXED_DIR
from .golden_indexed import tables_bytes
from .hyperprior import V_STEP, scale_tables
from .model_file import ModelFile, read_model, write_model

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT_OUT = os.path.join(ROOT, "tests", "data", "codec_v2")
ENCODER = os.path.join(ROOT, "models", "golden", "random_model.egm")
SEED = 1616
# (name, held-out photo, top, left, height, width)
CROPS = [
    ("a_64x64", "fruits.jpg", 120, 260, 64, 64),
    ("b_96x128", "baboon.jpg", 180, 140, 96, 128),
    ("c_40x56", "home.jpg", 200, 300, 40, 56),
]


def _calibration_latents(encoder: ModelFile) -> list[np.ndarray]:
    """y of the v1 random model on 256×256 centre crops of four training photos."""
    from .photos import load_split

    out = []
    for _, im in load_split("train")[:4]:
        h, w = im.shape[:2]
        top, left = max(0, (h - 256) // 2), max(0, (w - 256) // 2)
        crop = np.ascontiguousarray(im[top:top + 256, left:left + 256])
        out.append(int_reference.run_encoder(encoder, crop))
    return out


def hyper_models(encoder: ModelFile) -> tuple[ModelFile, ModelFile]:
    """(hyper-encoder, hyper-decoder) files from seeded random weights, calibrated on photos."""
    import torch

    from . import hyperprior as H
    from .int8_export import hyper_decoder_to_model, hyper_encoder_to_model

    torch.manual_seed(SEED)
    h_a, h_s = H.HyperEncoder(), H.HyperDecoder()
    with torch.no_grad():  # wider last convs than the init's, so ẑ and v (and so k) spread
        torch.nn.init.normal_(h_a.c.conv.weight, 0.0, 0.2)
        torch.nn.init.normal_(h_s.d.conv.weight, 0.0, 0.6)
        torch.nn.init.normal_(h_s.d.conv.bias, 0.0, 0.5)
    ys = _calibration_latents(encoder)
    qs = [torch.tensor(y.astype(np.float32)).permute(2, 0, 1)[None] for y in ys]
    h_a.train()
    h_s.train()
    with torch.no_grad():
        for _ in range(3):  # the EMA ranges settle
            for q in qs:
                z_hat = torch.clamp(torch.round(h_a(q)), -128, 127)
                h_s(z_hat, q.shape[2], q.shape[3])
    h_a.eval()
    h_s.eval()
    hs_model = write_and_read(hyper_decoder_to_model(h_s, V_STEP))
    ha_model = hyper_encoder_to_model(h_a, None)
    zs = [int_reference.run_graph(ha_model, y) for y in ys]
    ha_model.tables = tables_from_latents(zs, max_symbols=6, tail=1e-2)
    return write_and_read(ha_model), hs_model


def write_and_read(m: ModelFile) -> ModelFile:
    return read_model(write_model(m))


def scale_index(v: np.ndarray) -> np.ndarray:
    """k = (v + 128) >> 2 on the int8 codes (hyperprior.scale_index), as uint8."""
    return ((v.astype(np.int32) + 128) >> 2).astype(np.uint8)


def _sha(b: bytes) -> str:
    return hashlib.sha256(b).hexdigest()


def _escapes(values: np.ndarray, tables, index: np.ndarray) -> int:
    mins = np.array([t.min_value for t in tables])[index]
    ns = np.array([t.n for t in tables])[index]
    i = values.astype(np.int64) - mins
    return int(((i < 0) | (i >= ns)).sum())


def build(images: dict[str, np.ndarray]) -> dict[str, bytes]:
    """Every golden file, name → bytes."""
    with open(ENCODER, "rb") as f:
        encoder_bytes = f.read()
    encoder = read_model(encoder_bytes)
    ha, hs = hyper_models(encoder)
    files = {"hyper_encoder.egm": write_model(ha), "hyper_decoder.egm": write_model(hs)}
    tables = scale_tables()
    # The whole v2 codec of these vectors as one bundle (FORMAT.md section 5).
    bundle = Bundle(encoder, ha, hs, tables)
    files["bundle.egc"] = write_bundle(bundle)
    assert files["bundle.egc"][64:64 + len(encoder_bytes)] == encoder_bytes
    vectors = []
    for name, rgb in images.items():
        y = int_reference.run_encoder(encoder, rgb)
        z, ha_t = int_reference.run_graph(ha, y, return_all=True)
        v, hs_t = int_reference.run_graph(hs, z, return_all=True, crop_last_input=y.shape[:2])
        assert v.shape == y.shape, (v.shape, y.shape)
        k = scale_index(v)
        z_stream = rans.encode(z, ha.tables)
        y_stream = rans.encode_indexed(y.reshape(-1), k.reshape(-1), tables)
        assert np.array_equal(rans.decode(z_stream, z.shape[:2], ha.tables), z)
        assert np.array_equal(rans.decode_indexed(y_stream, k.reshape(-1), tables), y.reshape(-1))
        # The FRAME LATENT data of the v2 bitstream: the 8-byte header, then both streams.
        frame, hw = pipeline_v2.encode(bundle, rgb)
        assert hw == y.shape[:2] and frame == struct.pack("<B3xI", 2, len(z_stream)) + \
            z_stream + y_stream
        assert np.array_equal(pipeline_v2.decode_symbols(bundle, frame, hw), y)
        blobs = {"rgb": rgb.tobytes(), "y.i8": y.tobytes(), "z.i8": z.tobytes(),
                 "v.i8": v.tobytes(), "k.u8": k.tobytes(), "z.rans": z_stream, "y.rans": y_stream,
                 "frame.bin": frame}
        for suffix, b in blobs.items():
            files[f"{name}.{suffix}"] = b
        entry = {"name": name, "height": rgb.shape[0], "width": rgb.shape[1],
                 "y_shape_hwc": list(y.shape), "z_shape_hwc": list(z.shape),
                 "files": {s: {"file": f"{name}.{s}", "sha256": _sha(b)} for s, b in blobs.items()},
                 "z_bytes": len(z_stream), "y_bytes": len(y_stream),
                 "z_escapes": _escapes(z.reshape(-1, z.shape[2]), ha.tables,
                                       np.arange(z.shape[2])[None, :].repeat(z.shape[0] * z.shape[1], 0)),
                 "y_escapes": _escapes(y.reshape(-1), tables, k.reshape(-1)),
                 "k_distinct": int(len(np.unique(k))), "intermediate": []}
        # Every intermediate tensor of both hyper networks (tensor 0 is y or z, the last is z or v).
        for net, ts in (("ha", ha_t), ("hs", hs_t)):
            for tid in sorted(ts)[1:-1]:
                fname = f"{name}.{net}.t{tid}.i8"
                files[fname] = ts[tid].tobytes()
                entry["intermediate"].append({"net": net, "tensor": tid, "file": fname,
                                              "shape_hwc": list(ts[tid].shape)})
        vectors.append(entry)
    manifest = {"hyper_encoder_id": ha.model_id.hex(), "hyper_decoder_id": hs.model_id.hex(),
                "encoder": "models/golden/random_model.egm", "encoder_id": encoder.model_id.hex(),
                "scale_tables": "tests/data/entropy/indexed/tables.bin",
                "scale_tables_sha256": _sha(tables_bytes(tables)), "v_step": V_STEP,
                "bundle": {"file": "bundle.egc", "sha256": _sha(files["bundle.egc"]),
                           "model_id": bundle.model_id.hex(), "bytes": len(files["bundle.egc"])},
                "vectors": vectors}
    files["vectors.json"] = (json.dumps(manifest, indent=1) + "\n").encode()
    return files


def load_crops() -> dict[str, np.ndarray]:
    return golden.load_crops(CROPS)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--out", default=DEFAULT_OUT)
    ap.add_argument("--check", action="store_true", help="compare with --out instead of writing")
    args = ap.parse_args(argv)
    files = build(load_crops())
    # The scale tables the y streams use are the indexed coder's golden tables, unchanged.
    with open(os.path.join(INDEXED_DIR, "tables.bin"), "rb") as f:
        if f.read() != tables_bytes(scale_tables()):
            print("tests/data/entropy/indexed/tables.bin differs from hyperprior.scale_tables()")
            return 1
    if args.check:
        bad = [n for n, b in files.items()
               if not os.path.exists(os.path.join(args.out, n))
               or open(os.path.join(args.out, n), "rb").read() != b]
        extra = sorted(set(os.listdir(args.out)) - set(files) - {"README.md"}) \
            if os.path.isdir(args.out) else []
        print("codec v2 golden vectors", "differ: " + ", ".join(bad + extra) if bad or extra
              else "match")
        return 1 if bad or extra else 0
    os.makedirs(args.out, exist_ok=True)
    for n, b in files.items():
        with open(os.path.join(args.out, n), "wb") as f:
            f.write(b)
    print(f"wrote {len(files)} files ({sum(map(len, files.values()))} bytes) to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
