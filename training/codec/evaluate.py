"""Rate–distortion of the shipped codec (full path) against JPEG, WebP, JPEG 2000 and AVIF.

    /usr/bin/python3 -m training.codec.evaluate --models models/codec --size 320x240 --out out/codec_eval
    /usr/bin/python3 -m training.codec.evaluate --tiny --out /tmp/eval      # smoke (tests)

For every image and operating point: our bytes on the wire (int8 encoder → rANS; the bitstream
only, as FRAME carries it), bpp, PSNR, SSIM and MS-SSIM after the TorchScript decoder; each
baseline searched to the same byte budget (±5 %; misses are flagged). Knob sweeps give the
baselines' RD curves; BD-rate (PSNR and MS-SSIM, Bjøntegaard with monotone cubic interpolation of
log-rate) over 0.1–0.5 bpp against JPEG and WebP (and the others). Writes results.json,
table.md (equal-bytes table, paper-layout table, BD-rates) and rd.png.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import cv2
import numpy as np
import torch

from training.common.report import write_report

from . import baselines, pipeline
from .metrics import quality_u8
from .model_file import read_model
from .photos import load_rgb, load_split

SWEEPS = {"jpeg": [3, 5, 8, 12, 18, 25, 35, 50, 65, 80, 90],
          "webp": [1, 3, 6, 10, 18, 28, 40, 55, 70, 85, 95],
          "jpeg2000": [1, 2, 3, 5, 8, 12, 18, 27, 40, 60, 90],
          "avif": [0, 6, 12, 18, 24, 30, 36, 42, 48, 54]}
METRICS = ("psnr", "ssim", "ms_ssim")


def load_images(folder: str | None, size: tuple[int, int] | None, limit: int | None):
    if folder:
        names = sorted(n for n in os.listdir(folder) if n.lower().endswith((".png", ".jpg", ".ppm")))
        images = [(n, load_rgb(os.path.join(folder, n))) for n in names]
    else:
        images = load_split("test")
    if limit:
        images = images[:limit]
    if size:
        h, w = size
        images = [(n, cv2.resize(im, (w, h), interpolation=cv2.INTER_AREA)) for n, im in images]
    return images


def _clip_window(rate, metric, lo, hi):
    """Curve points (sorted by rate) restricted to [lo, hi] bpp, ends interpolated in log-rate."""
    order = np.argsort(rate)
    r, m = np.asarray(rate)[order], np.asarray(metric)[order]
    lr = np.log(r)
    keep_r, keep_m = [], []
    for edge in (lo, hi):
        if r[0] <= edge <= r[-1]:
            keep_r.append(edge)
            keep_m.append(float(np.interp(np.log(edge), lr, m)))
    inside = (r > lo) & (r < hi)
    rr = np.concatenate([r[inside], keep_r])
    mm = np.concatenate([m[inside], keep_m])
    o = np.argsort(rr)
    return rr[o], mm[o]


def bd_rate(rate_test, m_test, rate_anchor, m_anchor, window=(0.1, 0.5)) -> float | None:
    """Average rate difference (%) of test vs anchor at equal quality; None without overlap."""
    from scipy.interpolate import PchipInterpolator

    curves = []
    for r, m in ((rate_test, m_test), (rate_anchor, m_anchor)):
        r, m = _clip_window(r, m, *window)
        if len(r) < 2:
            return None
        o = np.argsort(m)
        m, lr = m[o], np.log(r[o])
        m, idx = np.unique(m, return_index=True)
        if len(m) < 2:
            return None
        curves.append((m, lr[idx]))
    lo = max(curves[0][0][0], curves[1][0][0])
    hi = min(curves[0][0][-1], curves[1][0][-1])
    if hi <= lo:
        return None
    grid = np.linspace(lo, hi, 256)
    a = PchipInterpolator(*curves[0])(grid)
    b = PchipInterpolator(*curves[1])(grid)
    return float((np.exp(np.mean(a - b)) - 1) * 100)


def run(models_dir: str, images, sweeps=SWEEPS, codecs=tuple(baselines.CODECS),
        point_indices: list[int] | None = None) -> dict:
    manifest = json.load(open(os.path.join(models_dir, "manifest.json")))
    points = []
    for p in manifest["operating_points"]:
        if point_indices is not None and p["index"] not in point_indices:
            continue
        model = read_model(open(os.path.join(models_dir, p["encoder"]), "rb").read())
        dec = torch.jit.load(os.path.join(models_dir, p["decoder_torchscript"]))
        rows = []
        for name, rgb in images:
            stream, hw = pipeline.encode(model, rgb)
            out = pipeline.decode(model, dec, stream, hw, rgb.shape[:2])
            pixels = rgb.shape[0] * rgb.shape[1]
            row = {"image": name, "bytes": len(stream), "bpp": len(stream) * 8 / pixels,
                   "byte_ratio": len(stream) / (3 * pixels),
                   "element_ratio": hw[0] * hw[1] * model.latent_channels / (3 * pixels),
                   **quality_u8(rgb, out), "baselines": {}}
            for c in codecs:
                coded, ok = baselines.at_budget(c, rgb, len(stream))
                row["baselines"][c] = {"knob": coded.knob, "bytes": coded.data_bytes,
                                       "bpp": coded.data_bytes * 8 / pixels, "within_5pct": ok,
                                       **quality_u8(rgb, coded.decoded)}
            rows.append(row)
        mean = {k: float(np.mean([r[k] for r in rows]))
                for k in ("bytes", "bpp", "byte_ratio", "element_ratio") + METRICS}
        base_mean = {c: {k: float(np.mean([r["baselines"][c][k] for r in rows]))
                         for k in ("bytes", "bpp") + METRICS} | {
                         "all_within_5pct": all(r["baselines"][c]["within_5pct"] for r in rows)}
                     for c in codecs}
        points.append({"index": p["index"], "delta": p["delta"], "model_id": p["model_id"],
                       "mean": mean, "baselines_at_equal_bytes": base_mean, "images": rows})
    curves = {}
    for c in codecs:
        per_knob = {k: [] for k in sweeps[c]}
        for _, rgb in images:
            pixels = rgb.shape[0] * rgb.shape[1]
            for k, size, dec in baselines.sweep(c, rgb, sweeps[c]):
                per_knob[k].append({"bpp": size * 8 / pixels, **quality_u8(rgb, dec)})
        curves[c] = [{"knob": k, **{m: float(np.mean([v[m] for v in vals]))
                                    for m in ("bpp",) + METRICS}} for k, vals in per_knob.items()]
    ours = {m: [p["mean"][m] for p in points] for m in ("bpp",) + METRICS}
    bd = {}
    for c in codecs:
        for m in ("psnr", "ms_ssim"):
            bd[f"{m}_vs_{c}"] = bd_rate(ours["bpp"], ours[m], [v["bpp"] for v in curves[c]],
                                        [v[m] for v in curves[c]])
    return {"models": models_dir, "model_manifest": {k: manifest.get(k) for k in
                                                     ("step", "train_wall_s", "checkpoint")},
            "images": [n for n, _ in images],
            "size_hw": list(images[0][1].shape[:2]) if images else None,
            "operating_points": points, "baseline_curves": curves, "bd_rate_percent": bd}


def _fmt(v, f="{:.3f}"):
    return "n/a" if v is None else f.format(v)


def table_md(res: dict) -> str:
    codecs = list(res["baseline_curves"])
    lines = [f"Images: {len(res['images'])} ({', '.join(res['images'])}), size {res['size_hw']}",
             "", "### Equal bytes (means over the images; baselines searched to our bytes ±5 %)", "",
             "| point | Δ | bytes | bpp | codec | PSNR dB | SSIM | MS-SSIM | within ±5 % |",
             "|---|---|---|---|---|---|---|---|---|"]
    for p in res["operating_points"]:
        m = p["mean"]
        lines.append(f"| {p['index']} | {p['delta']} | {m['bytes']:.0f} | {m['bpp']:.3f} | **ours** | "
                     f"{m['psnr']:.2f} | {m['ssim']:.4f} | {m['ms_ssim']:.4f} | — |")
        for c in codecs:
            b = p["baselines_at_equal_bytes"][c]
            lines.append(f"| | | {b['bytes']:.0f} | {b['bpp']:.3f} | {c} | {b['psnr']:.2f} | "
                         f"{b['ssim']:.4f} | {b['ms_ssim']:.4f} | "
                         f"{'yes' if b['all_within_5pct'] else 'NO (closest size used)'} |")
    lines += ["", "### The paper's layout (rows by ratio; element ratio = C·h·w / (3·H·W), "
              "byte ratio = bytes / (3·H·W))", "",
              "| element ratio | byte ratio | bpp | SSIM | MS-SSIM | PSNR dB |", "|---|---|---|---|---|---|"]
    for p in res["operating_points"]:
        m = p["mean"]
        lines.append(f"| {100 * m['element_ratio']:.2f} % | {100 * m['byte_ratio']:.3f} % | "
                     f"{m['bpp']:.3f} | {m['ssim']:.4f} | {m['ms_ssim']:.4f} | {m['psnr']:.2f} |")
    lines += ["", "### BD-rate of ours (negative = fewer bytes at equal quality), 0.1–0.5 bpp", "",
              "| anchor | PSNR | MS-SSIM |", "|---|---|---|"]
    for c in codecs:
        lines.append(f"| {c} | {_fmt(res['bd_rate_percent'][f'psnr_vs_{c}'], '{:+.1f} %')} | "
                     f"{_fmt(res['bd_rate_percent'][f'ms_ssim_vs_{c}'], '{:+.1f} %')} |")
    return "\n".join(lines) + "\n"


def plot(res: dict, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, m, label in ((axes[0], "psnr", "PSNR (dB)"), (axes[1], "ms_ssim", "MS-SSIM")):
        for c, curve in res["baseline_curves"].items():
            ax.plot([v["bpp"] for v in curve], [v[m] for v in curve], "o-", ms=3, label=c)
        ax.plot([p["mean"]["bpp"] for p in res["operating_points"]],
                [p["mean"][m] for p in res["operating_points"]], "k*-", ms=9, label="ours (int8+rANS)")
        ax.set_xscale("log")
        ax.set_xlim(0.03, 2.0)
        ax.set_xlabel("bits per pixel")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"held-out photos at {res['size_hw'][0]}x{res['size_hw'][1]}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--models", default="models/codec")
    ap.add_argument("--images", help="a folder of images (default: the held-out test photos)")
    ap.add_argument("--size", default="240x320", help="HxW to resize to, or 'native'")
    ap.add_argument("--limit", type=int)
    ap.add_argument("--out", default="out/codec_eval")
    ap.add_argument("--points", help="operating point indices, e.g. 0,1 (default: all)")
    ap.add_argument("--tiny", action="store_true",
                    help="1 image at 96x128, points 0 and 1, 4-knob sweeps (smoke test)")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    t0 = time.time()
    sweeps = SWEEPS
    if args.tiny:
        args.size, args.limit, args.points = "96x128", 1, args.points or "0,1"
        sweeps = {c: v[2::3] for c, v in SWEEPS.items()}
    size = None if args.size == "native" else tuple(int(v) for v in args.size.split("x"))
    images = load_images(args.images, size, args.limit)
    points = [int(v) for v in args.points.split(",")] if args.points else None
    res = run(args.models, images, sweeps, point_indices=points)
    res["wall_s"] = round(time.time() - t0, 1)
    md = table_md(res)
    write_report(args.out, res, md, plot, "rd.png")
    print(md)
    print(f"wrote {args.out}/results.json, table.md, rd.png in {res['wall_s']} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
