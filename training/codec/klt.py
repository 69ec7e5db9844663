"""An analytic block transform codec: the KLT (PCA) of b×b RGB blocks fitted on training photos.

It initialises the networks (the untrained model is this codec) and is the baseline that chose the
downsampling factor (`python3 -m training.codec.klt` prints the comparison). Patch vectors are in
(colour, y, x) order, the order of a torch conv weight [out, in, k_h, k_w].
"""

from __future__ import annotations

import argparse

import numpy as np

from .photos import load_split


def blocks(rgb: np.ndarray, b: int) -> np.ndarray:
    """uint8 [H, W, 3] → float [n, 3·b·b] in [0, 1] (whole blocks only), (c, y, x) order."""
    h, w, _ = rgb.shape
    x = rgb[: h // b * b, : w // b * b].astype(np.float64) / 255.0
    x = x.reshape(h // b, b, w // b, b, 3).transpose(0, 2, 4, 1, 3)
    return x.reshape(-1, 3 * b * b)


def unblocks(v: np.ndarray, h: int, w: int, b: int) -> np.ndarray:
    x = v.reshape(h // b, w // b, 3, b, b).transpose(0, 3, 1, 4, 2)
    return x.reshape(h // b * b, w // b * b, 3)


def fit(images: list[np.ndarray], b: int, max_blocks: int = 200_000, seed: int = 0):
    """(basis U [d, d] with columns by decreasing variance, variances [d], mean_rgb [3])."""
    rng = np.random.default_rng(seed)
    data = np.concatenate([blocks(im, b) for im in images])
    if len(data) > max_blocks:
        data = data[rng.choice(len(data), max_blocks, replace=False)]
    mean_rgb = data.reshape(len(data), 3, b * b).mean(axis=(0, 2))
    centred = data - np.repeat(mean_rgb, b * b)[None, :]
    cov = centred.T @ centred / len(centred)
    var, u = np.linalg.eigh(cov)
    order = np.argsort(var)[::-1]
    u = u[:, order]
    # Deterministic sign: the largest-magnitude entry of each basis vector is positive.
    signs = np.sign(u[np.argmax(np.abs(u), axis=0), np.arange(u.shape[1])])
    return u * signs[None, :], var[order], mean_rgb


def _entropy_bits(q: np.ndarray) -> float:
    _, counts = np.unique(q, return_counts=True)
    p = counts / counts.sum()
    return float(-(counts * np.log2(p)).sum())


def probe(b: int, deltas: list[float], train, test) -> list[tuple[float, float, float]]:
    """(Δ, bpp, PSNR) of the plain KLT codec on the test photos (ideal per-coefficient entropy)."""
    u, _, mean_rgb = fit(train, b)
    m = np.repeat(mean_rgb, b * b)[None, :]
    rows = []
    for delta in deltas:
        bits = 0.0
        sq = 0.0
        pixels = 0
        coefs = []
        recs = []
        for im in test:
            h, w = im.shape[0] // b * b, im.shape[1] // b * b
            c = (blocks(im, b) - m) @ u
            q = np.round(c / delta)
            coefs.append(q)
            rec = np.clip(unblocks(q * delta @ u.T + m, h, w, b), 0, 1)
            sq += float(((rec * 255 - im[:h, :w].astype(np.float64)) ** 2).sum())
            pixels += h * w
        allq = np.concatenate(coefs)
        bits = sum(_entropy_bits(allq[:, k]) for k in range(allq.shape[1]))
        mse = sq / (pixels * 3)
        rows.append((delta, bits / pixels, 10 * np.log10(255.0**2 / mse)))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--deltas", default="0.02,0.04,0.08,0.16,0.32")
    args = ap.parse_args()
    train = [im for _, im in load_split("train")]
    test = [im for _, im in load_split("test")]
    deltas = [float(d) for d in args.deltas.split(",")]
    for b in (4, 8):
        for delta, bpp, psnr in probe(b, deltas, train, test):
            print(f"block {b}  delta {delta:.3f}  bpp {bpp:.3f}  PSNR {psnr:.2f} dB")


if __name__ == "__main__":
    main()
