"""Golden vectors for the C++ firmware: image → int8 latent → rANS bitstream, bit for bit.

    /usr/bin/python3 -m training.codec.golden --out models/golden            # regenerate
    /usr/bin/python3 -m training.codec.golden --out models/golden --check    # verify, write nothing

The model is the real architecture with random weights (seeded; every residual branch non-zero so
ADD is exercised), calibrated on training photos; its entropy tables are deliberately narrow so
escapes occur on both sides. `--model FILE` makes vectors for another (e.g. the trained) model.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys

import numpy as np

from . import int_reference, rans
from .entropy_tables import tables_from_latents
from .fixed_point import rdbpot, requantize, srdhm
from .model_file import ModelFile, read_model, write_model

# (name, source photo, top, left, height, width): odd sizes, the paper's 210×150 and 320×240.
CROPS = [
    ("tiny_29x37", "fruits.jpg", 101, 203, 29, 37),
    ("small_48x64", "baboon.jpg", 200, 150, 48, 64),
    ("paper_210x150", "home.jpg", 60, 180, 210, 150),
    ("qvga_240x320", "messi5.jpg", 40, 100, 240, 320),
]


def random_model(seed: int = 1234) -> ModelFile:
    import torch

    from . import model as M
    from .int8_export import encoder_to_model
    from .photos import load_split

    torch.manual_seed(seed)
    enc = M.Encoder()
    with torch.no_grad():
        for block in enc.res:  # undo the zero init so the residual path carries signal
            torch.nn.init.normal_(block.b.conv.weight, 0.0, 0.02)
            torch.nn.init.normal_(block.b.conv.bias, 0.0, 0.05)
    enc.train()
    photos = [im for _, im in load_split("train")[:6]]
    with torch.no_grad():
        ys = []
        for im in photos:
            x = M.pad_to_factor(torch.tensor(im / 255.0, dtype=torch.float32).permute(2, 0, 1)[None])
            for _ in range(3):
                y = enc(x)
            ys.append(y)
    enc.eval()
    delta = float(torch.cat([y.flatten() for y in ys]).std()) / 3.0
    model = encoder_to_model(enc, delta, None)
    latents = [int_reference.run_encoder(model, im) for im in photos]
    model.tables = tables_from_latents(latents, max_symbols=12, tail=1e-3)
    return model


def fixed_point_cases() -> list[str]:
    """Edge cases of SRDHM, RDBPOT and requantize, one per line: op, inputs, expected."""
    i32min, i32max = -(1 << 31), (1 << 31) - 1
    lines = []
    pairs = [(i32min, i32min), (i32min, 1 << 30), (i32max, i32max), (1, 1 << 30), (-1, 1 << 30),
             (3, 1 << 30), (-3, 1 << 30), (12345, 1518500250), (-12345, 1518500250),
             (i32max, 1 << 30), (i32min, i32max), (0, i32max)]
    for a, b in pairs:
        lines.append(f"srdhm {a} {b} {int(srdhm(np.int64(a), np.int64(b)))}")
    for x in (0, 1, -1, 2, -2, 3, -3, 5, -5, 6, -6, 7, -7, i32max, i32min, 1 << 20, -(1 << 20)):
        for e in (0, 1, 2, 3, 20, 31):
            lines.append(f"rdbpot {x} {e} {int(rdbpot(np.int64(x), e))}")
    rng = np.random.default_rng(7)
    for _ in range(64):
        x = int(rng.integers(-(1 << 29), 1 << 29))
        m = int(rng.integers(1 << 30, 1 << 31))
        s = int(rng.integers(-31, 1))
        lines.append(f"requantize {x} {m} {s} {int(requantize(np.int64(x), m, s))}")
    return lines


def _escapes(latent: np.ndarray, model: ModelFile) -> int:
    """How many latent values fall outside their channel's table (coded as escape + 2 nibbles)."""
    mins = np.array([t.min_value for t in model.tables])
    ns = np.array([t.n for t in model.tables])
    idx = latent.astype(np.int64) - mins
    return int(((idx < 0) | (idx >= ns)).sum())


def _sha(b: bytes) -> str:
    return hashlib.sha256(b).hexdigest()


def build(model_bytes: bytes, images: dict[str, np.ndarray]) -> dict[str, bytes]:
    """All golden files (name → bytes) for a model file and named uint8 RGB images."""
    model = read_model(model_bytes)
    files: dict[str, bytes] = {}
    vectors = []
    for i, (name, rgb) in enumerate(images.items()):
        latent, tensors = int_reference.run_encoder(model, rgb, return_all=True)
        stream = rans.encode(latent, model.tables)
        files[f"{name}.rgb"] = rgb.tobytes()
        files[f"{name}.latent.i8"] = latent.tobytes()
        files[f"{name}.rans"] = stream
        entry = {"name": name, "height": rgb.shape[0], "width": rgb.shape[1],
                 "image": f"{name}.rgb", "image_sha256": _sha(rgb.tobytes()),
                 "latent": f"{name}.latent.i8", "latent_shape_hwc": list(latent.shape),
                 "latent_sha256": _sha(latent.tobytes()), "bitstream": f"{name}.rans",
                 "bitstream_bytes": len(stream), "bitstream_sha256": _sha(stream),
                 "escapes": _escapes(latent, model)}
        if i == 0:  # every intermediate tensor of the smallest image, for kernel debugging
            entry["intermediate"] = []
            for tid in sorted(tensors):
                fname = f"{name}.t{tid}.i8"
                files[fname] = tensors[tid].tobytes()
                entry["intermediate"].append({"tensor": tid, "file": fname,
                                              "shape_hwc": list(tensors[tid].shape)})
        vectors.append(entry)
    manifest = {"model_id": model.model_id.hex(), "delta": model.delta, "vectors": vectors}
    files["vectors.json"] = (json.dumps(manifest, indent=1) + "\n").encode()
    return files


def load_crops(crops=None) -> dict[str, np.ndarray]:
    """The golden images: (name, photo, top, left, h, w) rows (default: this module's CROPS)
    cut from the packaged photos."""
    from .photos import TEST, TRAIN, load_rgb

    folders = {name: folder for folder, name in TRAIN + TEST}
    out = {}
    for name, photo, top, left, h, w in (CROPS if crops is None else crops):
        rgb = load_rgb(os.path.join(folders[photo], photo))
        out[name] = np.ascontiguousarray(rgb[top:top + h, left:left + w])
        assert out[name].shape == (h, w, 3), (name, out[name].shape)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--out", default="models/golden")
    ap.add_argument("--model", help="an existing .egm file (default: build the random model)")
    ap.add_argument("--model-name", default="random_model.egm")
    ap.add_argument("--check", action="store_true", help="compare with --out instead of writing")
    ap.add_argument("--first", type=int, default=len(CROPS), help="use only the first N crops")
    args = ap.parse_args(argv)
    if args.model:
        model_bytes = open(args.model, "rb").read()
    else:
        model_bytes = write_model(random_model())
    files = {args.model_name: model_bytes} if not args.model else {}
    crops = load_crops()
    files.update(build(model_bytes, {n: crops[n] for n in list(crops)[:args.first]}))
    files["fixed_point.txt"] = ("\n".join(fixed_point_cases()) + "\n").encode()
    if args.check:
        bad = [n for n, b in files.items()
               if not os.path.exists(os.path.join(args.out, n))
               or open(os.path.join(args.out, n), "rb").read() != b]
        print("golden vectors", "differ: " + ", ".join(bad) if bad else "match")
        return 1 if bad else 0
    os.makedirs(args.out, exist_ok=True)
    for n, b in files.items():
        with open(os.path.join(args.out, n), "wb") as f:
            f.write(b)
    print(f"wrote {len(files)} files to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
