"""Rate–distortion of the shipped codec (full path) against JPEG, WebP, JPEG 2000 and AVIF.

    /usr/bin/python3 -m training.codec.evaluate --models models/codec --size 240x320 --out out/codec_eval
    /usr/bin/python3 -m training.codec.evaluate --models models/codec_v2 --images unseen \
        --size 150x210 --out models/codec_v2/eval_unseen_150x210
    /usr/bin/python3 -m training.codec.evaluate --tiny --out /tmp/eval      # smoke (tests)

--size is H×W. Images: the held-out test photos (default), `unseen` (photos.UNSEEN, the
lomiri-wallpapers photos no codec trains on) or a folder. Fit rule: the test photos and folders
are resized to H×W (INTER_AREA, aspect not kept, as v1's published figures were made); the unseen
photos are scaled (INTER_AREA) by the smallest factor that covers H×W, then centre-cropped to
exactly H×W, so nothing is distorted (`--fit` overrides either default).

For every image and operating point: our bytes on the wire (the bitstream only, as FRAME carries
it: v1 int8 encoder → rANS; v2 the whole v2 FRAME data, ẑ and y streams and their header),
bpp, PSNR, SSIM, MS-SSIM on RGB and MS-SSIM on luma (BT.601 Y') after the TorchScript decoder;
each baseline searched to the same byte budget (±5 %; misses are flagged). Knob sweeps give the
baselines' RD curves; BD-rates (PSNR, MS-SSIM RGB, MS-SSIM luma) over 0.1–0.5 bpp against every
baseline: Bjøntegaard delta rate with log-rate interpolated as a function of quality by monotone
piecewise cubic Hermite (PCHIP) interpolation, averaged over the common quality range (BD_INTERP).
Writes results.json, table.md (equal-bytes table, paper-layout table, BD-rates) and rd.png.

A models folder whose manifest.json says "codec": "v2" holds v2 bundles (per point "bundle" and
"decoder_torchscript"); its full path is pipeline_v2.encode(bundle.read_bundle(...), rgb) and
pipeline_v2.decode. v1 folders need neither module.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import cv2
import numpy as np
import torch

from training.common.report import write_report

from . import baselines, pipeline
from .metrics import quality_u8
from .model_file import read_model
from .photos import UNSEEN_SOURCE, load_rgb, load_split

SWEEPS = {"jpeg": [3, 5, 8, 12, 18, 25, 35, 50, 65, 80, 90],
          "webp": [1, 3, 6, 10, 18, 28, 40, 55, 70, 85, 95],
          "jpeg2000": [1, 2, 3, 5, 8, 12, 18, 27, 40, 60, 90],
          "avif": [0, 6, 12, 18, 24, 30, 36, 42, 48, 54]}
METRICS = ("psnr", "ssim", "ms_ssim", "ms_ssim_luma")
BD_METRICS = ("psnr", "ms_ssim", "ms_ssim_luma")
BD_WINDOW = (0.1, 0.5)
BD_INTERP = ("Bjøntegaard delta rate: log(rate) as a function of quality, monotone piecewise cubic "
             "Hermite (PCHIP, scipy PchipInterpolator) through each curve's points, averaged over "
             "the quality range both curves cover; curves first clipped to 0.1–0.5 bpp (window ends "
             "linearly interpolated in log-rate)")
FITS = ("stretch", "crop")


def fit_image(rgb: np.ndarray, size: tuple[int, int], fit: str) -> np.ndarray:
    """rgb at exactly size (H, W): "stretch" resizes (aspect not kept); "crop" scales by the
    smallest factor that covers H×W (INTER_AREA down, INTER_CUBIC up) and centre-crops."""
    h, w = size
    if h < 1 or w < 1:
        raise ValueError(f"size: {h}x{w} is not a positive HxW")
    if fit == "stretch":
        return cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA)
    if fit != "crop":
        raise ValueError(f"fit: {fit!r} is not one of {FITS}")
    ih, iw = rgb.shape[:2]
    f = max(h / ih, w / iw)
    sh, sw = max(h, round(ih * f)), max(w, round(iw * f))
    scaled = cv2.resize(rgb, (sw, sh), interpolation=cv2.INTER_AREA if f < 1 else cv2.INTER_CUBIC)
    y0, x0 = (sh - h) // 2, (sw - w) // 2
    return np.ascontiguousarray(scaled[y0:y0 + h, x0:x0 + w])


def load_images(folder: str | None, size: tuple[int, int] | None, limit: int | None,
                fit: str | None = None):
    """[(name, rgb)]: folder None = the held-out test photos, "unseen" = photos.UNSEEN, else a
    folder of images; fit None = "crop" for unseen, "stretch" otherwise (see the module doc)."""
    if folder == "unseen":
        images = load_split("unseen")
    elif folder:
        names = sorted(n for n in os.listdir(folder) if n.lower().endswith((".png", ".jpg", ".ppm")))
        images = [(n, load_rgb(os.path.join(folder, n))) for n in names]
    else:
        images = load_split("test")
    if limit:
        images = images[:limit]
    if fit is None:
        fit = "crop" if folder == "unseen" else "stretch"
    if size:
        images = [(n, fit_image(im, size, fit)) for n, im in images]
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


def codec_version(manifest: dict) -> str:
    """"v1" (no "codec" field, models/codec) or "v2"; anything else is refused."""
    version = manifest.get("codec", "v1")
    if version not in ("v1", "v2"):
        raise ValueError(f"manifest.json: codec {version!r} is not 'v1' or 'v2'")
    return version


def _point_file(models_dir: str, p: dict, field: str) -> str:
    if field not in p:
        raise ValueError(f"manifest.json: operating point {p.get('index')} has no {field!r}")
    path = os.path.join(models_dir, p[field])
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path} (manifest.json operating point {p.get('index')} {field})")
    return path


def load_codec(models_dir: str, manifest: dict, p: dict):
    """One operating point as (encode(rgb) → (data, latent hw), decode(data, hw, out_hw) → rgb,
    latent channels), v1 or v2 by the manifest."""
    dec = torch.jit.load(_point_file(models_dir, p, "decoder_torchscript"))
    if codec_version(manifest) == "v2":
        from . import pipeline_v2
        from .bundle import read_bundle

        b = read_bundle(open(_point_file(models_dir, p, "bundle"), "rb").read())
        return (lambda rgb: pipeline_v2.encode(b, rgb),
                lambda data, hw, out_hw: pipeline_v2.decode(b, dec, data, hw, out_hw),
                b.encoder.latent_channels)
    model = read_model(open(_point_file(models_dir, p, "encoder"), "rb").read())
    return (lambda rgb: pipeline.encode(model, rgb),
            lambda data, hw, out_hw: pipeline.decode(model, dec, data, hw, out_hw),
            model.latent_channels)


def run(models_dir: str, images, sweeps=SWEEPS, codecs=tuple(baselines.CODECS),
        point_indices: list[int] | None = None) -> dict:
    manifest = json.load(open(os.path.join(models_dir, "manifest.json")))
    version = codec_version(manifest)
    points = []
    for p in manifest["operating_points"]:
        if point_indices is not None and p["index"] not in point_indices:
            continue
        encode, decode, channels = load_codec(models_dir, manifest, p)
        rows = []
        for name, rgb in images:
            stream, hw = encode(rgb)
            out = decode(stream, hw, rgb.shape[:2])
            pixels = rgb.shape[0] * rgb.shape[1]
            row = {"image": name, "bytes": len(stream), "bpp": len(stream) * 8 / pixels,
                   "byte_ratio": len(stream) / (3 * pixels),
                   "element_ratio": hw[0] * hw[1] * channels / (3 * pixels),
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
        for m in BD_METRICS:
            bd[f"{m}_vs_{c}"] = bd_rate(ours["bpp"], ours[m], [v["bpp"] for v in curves[c]],
                                        [v[m] for v in curves[c]], BD_WINDOW)
    return {"models": models_dir, "codec": version,
            "model_manifest": {k: manifest.get(k) for k in ("step", "train_wall_s", "checkpoint")},
            "images": [n for n, _ in images],
            "size_hw": list(images[0][1].shape[:2]) if images else None,
            "operating_points": points, "baseline_curves": curves, "bd_rate_percent": bd,
            "bd_window_bpp": list(BD_WINDOW), "bd_interpolation": BD_INTERP}


def _fmt(v, f="{:.3f}"):
    return "n/a" if v is None else f.format(v)


def table_md(res: dict) -> str:
    codecs = list(res["baseline_curves"])
    ours = "**ours v2**" if res.get("codec") == "v2" else "**ours**"
    lines = [f"Images: {len(res['images'])} ({', '.join(res['images'])}), size {res['size_hw']}"
             + (f"; source: {res['source']}" if res.get("source") else "")
             + (f"; fit: {res['fit']}" if res.get("fit") else ""),
             "", "### Equal bytes (means over the images; baselines searched to our bytes ±5 %)", "",
             "| point | Δ | bytes | bpp | codec | PSNR dB | SSIM | MS-SSIM | MS-SSIM (Y') | within ±5 % |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for p in res["operating_points"]:
        m = p["mean"]
        lines.append(f"| {p['index']} | {p['delta']} | {m['bytes']:.0f} | {m['bpp']:.3f} | {ours} | "
                     f"{m['psnr']:.2f} | {m['ssim']:.4f} | {m['ms_ssim']:.4f} | "
                     f"{_fmt(m.get('ms_ssim_luma'), '{:.4f}')} | — |")
        for c in codecs:
            b = p["baselines_at_equal_bytes"][c]
            lines.append(f"| | | {b['bytes']:.0f} | {b['bpp']:.3f} | {c} | {b['psnr']:.2f} | "
                         f"{b['ssim']:.4f} | {b['ms_ssim']:.4f} | {_fmt(b.get('ms_ssim_luma'), '{:.4f}')} | "
                         f"{'yes' if b['all_within_5pct'] else 'NO (closest size used)'} |")
    lines += ["", "### The paper's layout (rows by ratio; element ratio = C·h·w / (3·H·W), "
              "byte ratio = bytes / (3·H·W))", "",
              "| element ratio | byte ratio | bpp | SSIM | MS-SSIM | PSNR dB |", "|---|---|---|---|---|---|"]
    for p in res["operating_points"]:
        m = p["mean"]
        lines.append(f"| {100 * m['element_ratio']:.2f} % | {100 * m['byte_ratio']:.3f} % | "
                     f"{m['bpp']:.3f} | {m['ssim']:.4f} | {m['ms_ssim']:.4f} | {m['psnr']:.2f} |")
    lo, hi = res.get("bd_window_bpp", BD_WINDOW)
    lines += ["", f"### BD-rate of ours (negative = fewer bytes at equal quality), {lo}–{hi} bpp", "",
              f"Interpolation: {res.get('bd_interpolation', BD_INTERP)}.", "",
              "| anchor | PSNR | MS-SSIM (RGB) | MS-SSIM (Y') |", "|---|---|---|---|"]
    bd = res["bd_rate_percent"]
    for c in codecs:
        lines.append(f"| {c} | " + " | ".join(_fmt(bd.get(f"{m}_vs_{c}"), "{:+.1f} %") for m in BD_METRICS)
                     + " |")
    return "\n".join(lines) + "\n"


def plot(res: dict, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    ours = "ours v2 (int8 + hyperprior rANS)" if res.get("codec") == "v2" else "ours (int8+rANS)"
    for ax, m, label in ((axes[0], "psnr", "PSNR (dB)"), (axes[1], "ms_ssim", "MS-SSIM (RGB)"),
                         (axes[2], "ms_ssim_luma", "MS-SSIM (luma Y')")):
        for c, curve in res["baseline_curves"].items():
            ax.plot([v["bpp"] for v in curve], [v[m] for v in curve], "o-", ms=3, label=c)
        ax.plot([p["mean"]["bpp"] for p in res["operating_points"]],
                [p["mean"][m] for p in res["operating_points"]], "k*-", ms=9, label=ours)
        ax.set_xscale("log")
        ax.set_xlim(0.03, 2.0)
        ax.set_xlabel("bits per pixel")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    src = res.get("source") or "held-out photos"
    fig.suptitle(f"{src} at {res['size_hw'][0]}x{res['size_hw'][1]} (HxW)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--models", default="models/codec")
    ap.add_argument("--images", help="'unseen' (photos.UNSEEN) or a folder of images (default: the "
                    "held-out test photos)")
    ap.add_argument("--size", default="240x320", help="HxW to resize to, or 'native'")
    ap.add_argument("--fit", choices=FITS, help="how to reach --size (default: crop for unseen, "
                    "stretch otherwise)")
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
    images = load_images(args.images, size, args.limit, args.fit)
    if not images:
        raise SystemExit(f"--images {args.images}: no images")
    points = [int(v) for v in args.points.split(",")] if args.points else None
    res = run(args.models, images, sweeps, point_indices=points)
    res["source"] = (UNSEEN_SOURCE if args.images == "unseen" else args.images
                     or "held-out test photos (photos.TEST)")
    res["fit"] = None if size is None else (args.fit or ("crop" if args.images == "unseen" else "stretch"))
    res["command"] = "python3 -m training.codec.evaluate " + " ".join(argv if argv is not None
                                                                       else sys.argv[1:])
    res["wall_s"] = round(time.time() - t0, 1)
    md = table_md(res)
    write_report(args.out, res, md, plot, "rd.png")
    print(md)
    print(f"wrote {args.out}/results.json, table.md, rd.png in {res['wall_s']} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
