"""Grasp accuracy through the codec: the paper's "accuracy vs compression ratio" with real bytes.

    /usr/bin/python3 -m training.codec.grasp_accuracy --models models/codec \\
        --sets synth_test_single:100,synth_test_clutter:100 --out models/codec/grasp_accuracy
    /usr/bin/python3 -m training.codec.grasp_accuracy --models models/codec_v2 \\
        --sets render:test_clutter:100 --out models/codec_v2/grasp_accuracy   # the rendered clutter set
    /usr/bin/python3 -m training.codec.grasp_accuracy --tiny --out /tmp/ga     # smoke (tests)

For each held-out grasp scene and each shipped operating point, the full codec path as it runs in
use (integer encoder reference, bit-exact with the firmware → rANS bitstream → TorchScript decoder)
reconstructs the image; JPEG (libjpeg-turbo, optimized Huffman) is searched to the same byte
budget (±5 %). The C++ evaluator (`edgegrasp-eval-grasps`: the server's LibTorch detector graphs +
`edgegrasp::detect`, rectangle metric) then scores the original, every reconstruction and every
JPEG. Writes results.json, table.md and accuracy.png.

A models folder whose manifest.json says "codec": "v2" (models/codec_v2) runs the v2 path instead:
pipeline_v2.encode of the point's bundle (bytes = the whole v2 FRAME data) → pipeline_v2.decode
(evaluate.load_codec, shared with the RD evaluation).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import shutil
import sys
import tempfile

import cv2
import numpy as np
import torch

from training.common import eval_grasps
from training.common.report import write_report

from . import baselines
from .evaluate import codec_version, load_codec


REPO = pathlib.Path(__file__).resolve().parents[2]
RENDER_CACHE = REPO / "training" / "data" / "cache" / "render"
RENDER_ARCHIVES = REPO / "training" / "data" / "render"


def render_folder(name: str) -> pathlib.Path:
    """A rendered set (training/render) in the render cache, unpacked from its committed archives
    (training/data/render/<name>) when the cache does not hold it yet."""
    folder = RENDER_CACHE / name
    if not any(folder.rglob("pcd*r.png")):
        if not (RENDER_ARCHIVES / name).is_dir():
            raise FileNotFoundError(f"--sets render:{name}: neither {folder} nor {RENDER_ARCHIVES / name} "
                                    "exists (training.render.render_sets renders it)")
        from training.render.pack import unpack_set

        unpack_set(RENDER_ARCHIVES, RENDER_CACHE, name)
    return folder


def parse_set(spec: str) -> tuple[str, pathlib.Path, int]:
    """NAME:COUNT (a training.detector.synthetic set), render:NAME:COUNT (a rendered set, named
    rendered_NAME) or DIR:COUNT → (set name, folder, count)."""
    from training.detector import synthetic

    name, sep, count = spec.rpartition(":")
    if not sep or not count.isdigit() or int(count) < 1:
        raise ValueError(f"--sets: {spec!r} is not NAME:COUNT with COUNT ≥ 1")
    if name.startswith("render:"):
        rendered = name[len("render:"):]
        return f"rendered_{rendered}", render_folder(rendered), int(count)
    folder = synthetic.ensure(name) if name in synthetic.SETS else pathlib.Path(name)
    return pathlib.Path(name).name, folder, int(count)


def scenes(folder: pathlib.Path, limit: int) -> list[pathlib.Path]:
    files = sorted(folder.rglob("pcd*r.png"))[:limit]  # rendered sets are chunked
    if not files:
        raise FileNotFoundError(f"no pcd*r.png in {folder}")
    return files


def copy_labels(src: pathlib.Path, dst: pathlib.Path) -> None:
    stem = src.name[: -len("r.png")]
    for suffix in ("cpos.txt", "cobj.txt"):
        f = src.parent / (stem + suffix)
        if f.exists():
            shutil.copy(f, dst / f.name)


def write_rgb(path: pathlib.Path, rgb: np.ndarray) -> None:
    if not cv2.imwrite(str(path), np.ascontiguousarray(rgb[:, :, ::-1])):
        raise OSError(f"cannot write {path}")


def evaluate_folder(binary: str, folder: pathlib.Path, detector: str) -> dict:
    r = eval_grasps.evaluate(binary, folder, detector)
    return {k: r[k] for k in ("top1", "top1_n", "per_object", "per_object_n")}


def run(models_dir: str, sets: list[tuple[str, pathlib.Path, int]], detector: str, work: pathlib.Path,
        points: list[int] | None = None) -> dict:
    manifest = json.load(open(os.path.join(models_dir, "manifest.json")))
    ops = [p for p in manifest["operating_points"] if points is None or p["index"] in points]
    if not ops:
        raise ValueError(f"--points {points}: no such operating point in {models_dir}/manifest.json")
    binary = eval_grasps.find_evaluator()
    loaded = [(p, *load_codec(models_dir, manifest, p)[:2]) for p in ops]
    results = {"models": models_dir, "codec": codec_version(manifest), "detector": detector,
               "sets": {}}
    for set_name, folder, limit in sets:
        files = scenes(folder, limit)
        dirs = {"original": work / set_name / "original"}
        for p, _, _ in loaded:
            dirs[f"point{p['index']}"] = work / set_name / f"point{p['index']}"
            dirs[f"jpeg@point{p['index']}"] = work / set_name / f"jpeg_at_point{p['index']}"
        for d in dirs.values():
            d.mkdir(parents=True, exist_ok=True)
        sizes: dict[str, list[int]] = {k: [] for k in dirs}
        misses = {k: 0 for k in dirs}
        for f in files:
            rgb = np.ascontiguousarray(cv2.imread(str(f), cv2.IMREAD_COLOR)[:, :, ::-1])
            raw = rgb.size
            for d in dirs.values():
                copy_labels(f, d)
            shutil.copy(f, dirs["original"] / f.name)
            sizes["original"].append(raw)
            for p, encode, decode in loaded:
                stream, hw = encode(rgb)
                write_rgb(dirs[f"point{p['index']}"] / f.name, decode(stream, hw, rgb.shape[:2]))
                sizes[f"point{p['index']}"].append(len(stream))
                coded, ok = baselines.at_budget("jpeg", rgb, len(stream))
                write_rgb(dirs[f"jpeg@point{p['index']}"] / f.name, coded.decoded)
                sizes[f"jpeg@point{p['index']}"].append(coded.data_bytes)
                misses[f"jpeg@point{p['index']}"] += 0 if ok else 1
        rows = {}
        for key, d in dirs.items():
            raw = float(np.mean(sizes["original"]))
            rows[key] = {"bytes": float(np.mean(sizes[key])),
                         "byte_ratio_percent": 100.0 * float(np.mean(sizes[key])) / raw,
                         "budget_misses": misses[key], **evaluate_folder(binary, d, detector)}
        results["sets"][set_name] = {"images": len(files), "folder": str(folder), "rows": rows}
    results["points"] = [{"index": p["index"], "delta": p["delta"], "model_id": p["model_id"]}
                         for p, _, _ in loaded]
    return results


def table_md(res: dict) -> str:
    lines = []
    name = "codec v2 point" if res.get("codec") == "v2" else "codec point"
    for set_name, s in res["sets"].items():
        lines += [f"### {set_name} ({s['images']} held-out images)", "",
                  "| input | bytes/frame | % of raw RGB | image-wise top-1 | per object | "
                  "JPEG at the same bytes: top-1 | JPEG: per object |",
                  "|---|---|---|---|---|---|---|"]
        o = s["rows"]["original"]
        lines.append(f"| original (raw RGB) | {o['bytes']:.0f} | 100 | {o['top1']:.1f} % "
                     f"({o['top1_n']}) | {o['per_object']:.1f} % ({o['per_object_n']}) | | |")
        for p in res["points"]:
            r = s["rows"][f"point{p['index']}"]
            j = s["rows"][f"jpeg@point{p['index']}"]
            miss = f" ({j['budget_misses']} off ±5 %)" if j["budget_misses"] else ""
            lines.append(f"| {name} {p['index']} (Δ {p['delta']}) | {r['bytes']:.0f} | "
                         f"{r['byte_ratio_percent']:.3f} | {r['top1']:.1f} % ({r['top1_n']}) | "
                         f"{r['per_object']:.1f} % ({r['per_object_n']}) | {j['top1']:.1f} %{miss} | "
                         f"{j['per_object']:.1f} % |")
        lines.append("")
    return "\n".join(lines)


def plot(res: dict, path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(res["sets"]), figsize=(6 * len(res["sets"]), 4), squeeze=False)
    for ax, (set_name, s) in zip(axes[0], res["sets"].items()):
        metric = "top1" if "single" in set_name else "per_object"
        ours = "learned codec v2 (ours)" if res.get("codec") == "v2" else "learned codec (ours)"
        for prefix, label, style in (("point", ours, "o-"),
                                     ("jpeg@point", "JPEG at equal bytes", "s--")):
            xs = [s["rows"][f"{prefix}{p['index']}"]["byte_ratio_percent"] for p in res["points"]]
            ys = [s["rows"][f"{prefix}{p['index']}"][metric] for p in res["points"]]
            ax.plot(xs, ys, style, label=label)
        ax.axhline(s["rows"]["original"][metric], color="k", lw=0.8, label="original image")
        ax.set_xscale("log")
        ax.set_xlabel("bytes on the wire, % of raw RGB")
        ax.set_ylabel(("image-wise top-1" if metric == "top1" else "per-object") + " accuracy, %")
        ax.set_title(set_name)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--models", default="models/codec")
    ap.add_argument("--detector", default="models/detector")
    ap.add_argument("--sets", default="synth_test_single:100,synth_test_clutter:100",
                    help="NAME:COUNT of training.detector.synthetic's held-out sets, render:NAME:COUNT "
                    "of training/render's sets (e.g. render:test_clutter:100), or DIR:COUNT")
    ap.add_argument("--points", default=None, help="operating point indices (default: all)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--tiny", action="store_true", help="2 generated scenes, point 0 (smoke)")
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    from training.detector import synthetic
    os.makedirs(args.out, exist_ok=True)
    work = pathlib.Path(tempfile.mkdtemp(prefix="grasp_accuracy_"))
    try:
        if args.tiny:
            folder = synthetic.generate(work / "tiny_scenes", 2, 9101, "2-3")
            sets = [("tiny", folder, 2)]
            points = [0]
        else:
            sets = [parse_set(spec) for spec in args.sets.split(",")]
            points = [int(p) for p in args.points.split(",")] if args.points else None
        res = run(args.models, sets, args.detector, work / "images", points)
        res["command"] = "python3 -m training.codec.grasp_accuracy " + " ".join(
            argv if argv is not None else sys.argv[1:])
    finally:
        shutil.rmtree(work, ignore_errors=True)
    md = table_md(res)
    write_report(args.out, res, md, plot, "accuracy.png")
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
