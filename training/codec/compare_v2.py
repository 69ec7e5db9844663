"""Codec v2 against v1 on v1's held-out photos, from the rate models (no rANS bytes yet).

    /usr/bin/python3 -m training.codec.compare_v2 --v1 training/checkpoints/codec/latest.pt \\
        --v2 training/checkpoints/codec_v2/latest.pt

For each operating point Δ: the mean estimated bits per pixel (v1: the factorized model of y; v2:
y given the hyperprior's scale index plus the factorized z), PSNR and MS-SSIM (RGB) of the
reconstruction, over the centre 256 × 256 crop of every photo of photos.TEST. The estimate is the
model's ideal code length; the shipped v1 rANS stream is within a few per cent of it
(models/codec/MODEL_CARD.md), v2's tables are not built yet, so this says what the hyperprior buys,
not what a bitstream costs.
"""

from __future__ import annotations

import argparse

import numpy as np
import torch
import torch.nn.functional as F

from . import hyperprior as H
from .metrics import ms_ssim
from .photos import load_split
from .train import DEFAULT_DELTAS, Codec, codec_forward


def crops(size: int = 256) -> list[torch.Tensor]:
    out = []
    for _, im in load_split("test"):
        h, w = im.shape[:2]
        c = min(size, h, w) // 32 * 32
        t, l = (h - c) // 2, (w - c) // 2
        out.append(torch.tensor(im[t:t + c, l:l + c] / 255.0, dtype=torch.float32).permute(2, 0, 1)[None])
    return out


def figures(x: torch.Tensor, x_hat: torch.Tensor) -> tuple[float, float]:
    x8 = torch.round(x_hat * 255) / 255
    psnr = 10 * np.log10(1.0 / max(float(F.mse_loss(x8, x)), 1e-12))
    return psnr, float(ms_ssim(x8.double(), x.double())[0])


@torch.no_grad()
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--v1", default="training/checkpoints/codec/latest.pt")
    ap.add_argument("--v2", default="training/checkpoints/codec_v2/latest.pt")
    ap.add_argument("--deltas", default=DEFAULT_DELTAS)
    a = ap.parse_args(argv)
    v1 = Codec()
    v1.load_state_dict(torch.load(a.v1, map_location="cpu")["codec"])
    v2 = H.HyperCodec()
    ck = torch.load(a.v2, map_location="cpu")
    v2.load_state_dict(ck["codec"])
    v1.eval()
    v2.eval()
    xs = crops()
    print(f"v2 checkpoint: step {ck['step']}, {ck['wall_s'] / 60:.0f} min of training; "
          f"{len(xs)} held-out photos (photos.TEST), centre crops")
    print("| Δ | v1 bpp | v1 PSNR | v1 MS-SSIM | v2 bpp (y + z) | v2 PSNR | v2 MS-SSIM |")
    print("|---|---|---|---|---|---|---|")
    for delta in (float(d) for d in a.deltas.split(",")):
        r1, r2 = np.zeros(3), np.zeros(3)
        for x in xs:
            x_hat, bpp, _ = codec_forward(v1, x, delta, noise=False)
            r1 += [float(bpp), *figures(x, x_hat)]
            x_hat, bpp_y, bpp_z, _, _ = v2(x, delta, noise=False)
            r2 += [float(bpp_y + bpp_z), *figures(x, x_hat)]
        r1, r2 = r1 / len(xs), r2 / len(xs)
        print(f"| {delta:g} | {r1[0]:.3f} | {r1[1]:.2f} | {r1[2]:.4f} | {r2[0]:.3f} | {r2[1]:.2f} | "
              f"{r2[2]:.4f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
