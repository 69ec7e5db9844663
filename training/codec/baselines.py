"""Classical codecs at a byte budget: JPEG (libjpeg-turbo, optimized Huffman), WebP, JPEG 2000
(OpenJPEG) through OpenCV, AVIF through libavif's avifenc/avifdec (Debian `libavif-bin`).

Every codec exposes one monotone knob; `at_budget` searches it so the file size lands within ±5 %
of a byte budget (the closest size wins; a miss is reported, never hidden).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass

import cv2
import numpy as np


@dataclass
class Coded:
    codec: str
    knob: int
    data_bytes: int
    decoded: np.ndarray  # uint8 RGB


def _cv2(ext: str, params: list[int], rgb: np.ndarray) -> tuple[int, np.ndarray]:
    ok, buf = cv2.imencode(ext, np.ascontiguousarray(rgb[:, :, ::-1]), params)
    if not ok:
        raise RuntimeError(f"cv2 failed to encode {ext}")
    dec = cv2.imdecode(buf, cv2.IMREAD_COLOR)
    if dec is None:
        raise RuntimeError(f"cv2 failed to decode {ext}")
    return len(buf), np.ascontiguousarray(dec[:, :, ::-1])


def jpeg(rgb, quality):
    return _cv2(".jpg", [cv2.IMWRITE_JPEG_QUALITY, quality, cv2.IMWRITE_JPEG_OPTIMIZE, 1], rgb)


def webp(rgb, quality):
    return _cv2(".webp", [cv2.IMWRITE_WEBP_QUALITY, quality], rgb)


def jpeg2000(rgb, x1000):
    # OpenCV's OpenJPEG writer: compression ratio = 1000 / x1000 (x1000 in 1 … 1000).
    return _cv2(".jp2", [cv2.IMWRITE_JPEG2000_COMPRESSION_X1000, x1000], rgb)


def avif(rgb, quality):
    """quality 0 … 63 maps to quantizer 63 − quality (higher is better), speed 6, 4:2:0."""
    if shutil.which("avifenc") is None:
        raise RuntimeError("avifenc not found: apt-get install libavif-bin")
    q = 63 - quality
    with tempfile.TemporaryDirectory() as d:
        src, enc, out = (os.path.join(d, n) for n in ("in.png", "out.avif", "out.png"))
        cv2.imwrite(src, np.ascontiguousarray(rgb[:, :, ::-1]))
        subprocess.run(["avifenc", "-s", "6", "-j", "1", "-y", "420", "--min", str(q), "--max",
                        str(q), "--minalpha", "0", "--maxalpha", "0", src, enc],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        subprocess.run(["avifdec", "-d", "8", enc, out], check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        dec = cv2.imread(out, cv2.IMREAD_COLOR)
        return os.path.getsize(enc), np.ascontiguousarray(dec[:, :, ::-1])


CODECS = {"jpeg": (jpeg, 1, 100), "webp": (webp, 1, 100), "jpeg2000": (jpeg2000, 1, 1000),
          "avif": (avif, 0, 63)}


def at_budget(codec: str, rgb: np.ndarray, budget: int, tolerance: float = 0.05) -> tuple[Coded, bool]:
    """Binary-search the knob for the size closest to `budget`; (result, within tolerance)."""
    fn, lo, hi = CODECS[codec]
    cache: dict[int, tuple[int, np.ndarray]] = {}

    def run(k):
        if k not in cache:
            cache[k] = fn(rgb, k)
        return cache[k]

    a, b = lo, hi
    while a < b:  # smallest knob whose size ≥ budget
        mid = (a + b) // 2
        if run(mid)[0] >= budget:
            b = mid
        else:
            a = mid + 1
    candidates = [k for k in (a - 1, a) if lo <= k <= hi]
    best = min(candidates, key=lambda k: abs(run(k)[0] - budget))
    size, dec = run(best)
    return Coded(codec, best, size, dec), abs(size - budget) <= tolerance * budget


def sweep(codec: str, rgb: np.ndarray, knobs: list[int]) -> list[tuple[int, int, np.ndarray]]:
    fn = CODECS[codec][0]
    return [(k, *fn(rgb, k)) for k in knobs]
