"""Train the codec: QAT encoder, factorized rate, MS-SSIM + L1 distortion, DCGAN-like critic.

    nohup nice -n 19 env LD_PRELOAD=libtcmalloc_minimal.so.4 /usr/bin/python3 -m training.codec.train \\
        --resume > training/checkpoints/codec/train.out 2>&1 &
    /usr/bin/python3 -m training.codec.train --smoke            # CI: a few steps on tiny crops

One shared network serves every operating point: each step draws the latent step Δ from --deltas
(the exported operating points), so the rate knob is Δ alone (loss = bpp + λ(Δ)·D + w·adv with
λ(Δ) = --lam / Δ). Starts from the analytic KLT codec (model.init_from_klt). Checkpoints (small)
every --ckpt-every seconds to --ckpt-dir/latest.pt; --resume continues from it, step count and
training wall time included. The log (CSV) has train and held-out evaluation rows vs wall time.
"""

from __future__ import annotations

import argparse
import csv
import os
import random
import time

import cv2
import numpy as np
import torch
import torch.nn.functional as F

from . import model as M
from .metrics import ms_ssim

DEFAULT_DELTAS = "1.59,4.0,10.0,25.0"


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=0, help="stop after this many steps (0: never)")
    ap.add_argument("--batch", type=int, default=6)
    ap.add_argument("--crop", type=int, default=96)
    ap.add_argument("--deltas", default=DEFAULT_DELTAS)
    ap.add_argument("--lam", type=float, default=20.0, help="λ(Δ) = lam / Δ")
    ap.add_argument("--l1-weight", type=float, default=1.0)
    ap.add_argument("--adv-weight", type=float, default=0.002)
    ap.add_argument("--adv-start", type=int, default=300, help="step at which the critic joins")
    ap.add_argument("--lr", type=float, default=1e-4)
    ap.add_argument("--lr-d", type=float, default=2e-4)
    ap.add_argument("--ckpt-dir", default="training/checkpoints/codec")
    ap.add_argument("--ckpt-every", type=float, default=300.0, help="seconds")
    ap.add_argument("--eval-every", type=float, default=1800.0, help="seconds")
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--scenes", type=int, default=32,
                    help="synthetic grasp scenes added to the training photos (0: photos only)")
    ap.add_argument("--smoke", action="store_true", help="3 steps on 32² crops, into a temp dir")
    args = ap.parse_args(argv)
    if args.smoke:
        args.steps, args.batch, args.crop, args.adv_start = 3, 2, 32, 1
        args.eval_every = 0.0
        args.scenes = 0
    return args


class Crops:
    """Random crops of the training photos at random scales (0.5–1) with horizontal flips."""

    def __init__(self, images: list[np.ndarray], crop: int, seed: int):
        self.images = [im for im in images if min(im.shape[:2]) >= crop]
        self.crop = crop
        self.rng = random.Random(seed)

    def batch(self, n: int) -> torch.Tensor:
        out = []
        for _ in range(n):
            im = self.rng.choice(self.images)
            s = self.rng.uniform(max(0.5, self.crop / min(im.shape[:2])), 1.0)
            if s < 0.999:
                im = cv2.resize(im, (max(self.crop, round(im.shape[1] * s)),
                                     max(self.crop, round(im.shape[0] * s))),
                                interpolation=cv2.INTER_AREA)
            y = self.rng.randrange(im.shape[0] - self.crop + 1)
            x = self.rng.randrange(im.shape[1] - self.crop + 1)
            c = im[y:y + self.crop, x:x + self.crop]
            if self.rng.random() < 0.5:
                c = c[:, ::-1]
            out.append(np.ascontiguousarray(c))
        return torch.tensor(np.stack(out), dtype=torch.float32).permute(0, 3, 1, 2) / 255.0


class Codec(torch.nn.Module):
    def __init__(self):
        super().__init__()
        self.enc = M.Encoder()
        self.dec = M.Decoder()
        self.rate = M.RateModel()


def build(train_images) -> tuple[Codec, M.Discriminator, dict]:
    codec = Codec()
    info = M.init_from_klt(codec.enc, codec.dec, codec.rate, train_images)
    return codec, M.Discriminator(), info


def codec_forward(codec: Codec, x: torch.Tensor, delta: float, noise: bool = True):
    """(reconstruction, bpp estimate, symbols) for a batch x in [0, 1] (sizes multiples of 8)."""
    y = codec.enc(x)
    q = M.quantize_latent(y, delta)
    y_rate = y + (torch.rand_like(y) - 0.5) * delta if noise else q * delta
    bits = codec.rate.bits(y_rate, delta)
    codec.dec.delta.fill_(delta)
    x_hat = codec.dec(q)
    return x_hat, bits / (x.shape[0] * x.shape[2] * x.shape[3]), q


def evaluate(codec: Codec, images, deltas, crop: int = 256) -> list[dict]:
    """Held-out figures of the float (fake-quant) path on centre crops; bpp from the rate model."""
    codec.eval()
    rows = []
    with torch.no_grad():
        xs = []
        for im in images:
            h, w = im.shape[:2]
            c = min(crop, h, w) // 8 * 8
            t, l = (h - c) // 2, (w - c) // 2
            xs.append(torch.tensor(im[t:t + c, l:l + c] / 255.0, dtype=torch.float32).permute(2, 0, 1))
        for delta in deltas:
            bpp = psnr = mss = 0.0
            for x in xs:
                x = x[None]
                x_hat, b, _ = codec_forward(codec, x, delta, noise=False)
                x8 = torch.round(x_hat * 255) / 255
                mse = float(F.mse_loss(x8, x))
                bpp += float(b)
                psnr += 10 * np.log10(1.0 / max(mse, 1e-12))
                mss += float(ms_ssim(x8.double(), x.double())[0])
            n = len(xs)
            rows.append({"delta": delta, "bpp": bpp / n, "psnr": psnr / n, "ms_ssim": mss / n})
    codec.train()
    return rows


def save(path: str, codec, disc, opt_g, opt_d, step: int, wall: float, info: dict, args) -> None:
    tmp = path + ".tmp"
    torch.save({"codec": codec.state_dict(), "disc": disc.state_dict(), "opt_g": opt_g.state_dict(),
                "opt_d": opt_d.state_dict(), "step": step, "wall_s": wall, "info": info,
                "args": vars(args)}, tmp)
    os.replace(tmp, path)


def main(argv=None) -> int:
    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    device = torch.device(args.device)
    deltas = [float(d) for d in args.deltas.split(",")]

    from .photos import load_scenes, load_split
    if args.smoke and args.ckpt_dir == "training/checkpoints/codec":
        import tempfile
        args.ckpt_dir = tempfile.mkdtemp(prefix="codec_smoke_")  # never touch the real run
    train_images = [im for _, im in load_split("train")]
    test_images = [im for _, im in load_split("test")]
    scene_images = [im for _, im in load_scenes("train", args.scenes)]
    os.makedirs(args.ckpt_dir, exist_ok=True)
    ckpt_path = os.path.join(args.ckpt_dir, "latest.pt")
    log_path = os.path.join(args.ckpt_dir, "train_log.csv")

    codec, disc, info = build(train_images if not args.smoke else train_images[:4])
    codec.to(device)
    disc.to(device)
    opt_g = torch.optim.Adam(codec.parameters(), lr=args.lr)
    opt_d = torch.optim.Adam(disc.parameters(), lr=args.lr_d, betas=(0.5, 0.999))
    step, wall0 = 0, 0.0
    if args.resume and os.path.exists(ckpt_path):
        ck = torch.load(ckpt_path, map_location=device)
        codec.load_state_dict(ck["codec"])
        disc.load_state_dict(ck["disc"])
        opt_g.load_state_dict(ck["opt_g"])
        opt_d.load_state_dict(ck["opt_d"])
        step, wall0, info = ck["step"], ck["wall_s"], ck["info"]
        print(f"resumed from {ckpt_path} at step {step}, {wall0:.0f} s of training", flush=True)
    else:
        # Seed the activation ranges on whole batches before the first update.
        codec.train()
        with torch.no_grad():
            crops = Crops(train_images, args.crop, args.seed + 99)
            for _ in range(5):
                codec.enc(crops.batch(args.batch).to(device))

    # The KLT start is fitted on photos only (a resumed run keeps its basis); the crops mix in the
    # scenes, so each step draws a photo or a scene in proportion to their counts.
    crops = Crops(train_images + scene_images, args.crop, args.seed + step)
    new_log = not os.path.exists(log_path)
    log = open(log_path, "a", newline="")
    writer = csv.writer(log)
    if new_log:
        writer.writerow(["kind", "wall_s", "step", "delta", "bpp", "psnr", "ms_ssim", "loss", "adv"])
    start = time.time()
    logged_start = not new_log and any(r.startswith("eval,") for r in open(log_path))
    if not args.smoke and step == 0 and not logged_start:
        for r in evaluate(codec, test_images, deltas):
            writer.writerow(["eval", f"{wall0:.0f}", step, r["delta"], f"{r['bpp']:.4f}",
                             f"{r['psnr']:.3f}", f"{r['ms_ssim']:.5f}", "", ""])
        log.flush()
        # Count training time from here: the evaluation is not training, and the next
        # evaluation and checkpoint are due a full period after the first step.
        start = time.time()
    last_ckpt = last_eval = start
    bce = torch.nn.BCEWithLogitsLoss()
    acc = {"bpp": 0.0, "psnr": 0.0, "ms": 0.0, "loss": 0.0, "adv": 0.0, "n": 0}
    codec.train()
    disc.train()
    while args.steps == 0 or step < args.steps:
        x = crops.batch(args.batch).to(device)
        delta = random.Random(args.seed * 1000003 + step).choice(deltas)
        x_hat, bpp, _ = codec_forward(codec, x, delta)
        mss = ms_ssim(x_hat, x).mean()
        l1 = (x_hat - x).abs().mean()
        dist = (1 - mss) + args.l1_weight * l1
        loss = bpp + args.lam / delta * dist
        adv = torch.zeros(())
        use_adv = args.adv_weight > 0 and step >= args.adv_start
        if use_adv:
            logits = disc(x_hat)
            adv = bce(logits, torch.ones_like(logits))
            loss = loss + args.adv_weight * args.lam / delta * adv
        opt_g.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(codec.parameters(), 5.0)
        opt_g.step()
        if use_adv or args.smoke:
            real = disc(x)
            fake = disc(x_hat.detach())
            loss_d = bce(real, torch.ones_like(real)) + bce(fake, torch.zeros_like(fake))
            opt_d.zero_grad(set_to_none=True)
            loss_d.backward()
            opt_d.step()
        step += 1
        with torch.no_grad():
            mse = float(F.mse_loss(x_hat, x))
        acc["bpp"] += float(bpp)
        acc["psnr"] += 10 * np.log10(1 / max(mse, 1e-12))
        acc["ms"] += float(mss)
        acc["loss"] += float(loss)
        acc["adv"] += float(adv)
        acc["n"] += 1
        now = time.time()
        wall = wall0 + now - start
        if step % 50 == 0 or args.smoke:
            n = acc["n"]
            writer.writerow(["train", f"{wall:.0f}", step, "mixed", f"{acc['bpp'] / n:.4f}",
                             f"{acc['psnr'] / n:.3f}", f"{acc['ms'] / n:.5f}",
                             f"{acc['loss'] / n:.4f}", f"{acc['adv'] / n:.4f}"])
            log.flush()
            print(f"step {step} wall {wall:.0f}s bpp {acc['bpp'] / n:.3f} psnr {acc['psnr'] / n:.2f} "
                  f"ms-ssim {acc['ms'] / n:.4f} loss {acc['loss'] / n:.3f}", flush=True)
            acc = dict.fromkeys(acc, 0.0)
            acc["n"] = 0
        if not np.isfinite(float(loss)):
            raise FloatingPointError(f"loss is {float(loss)} at step {step}")
        if now - last_ckpt >= args.ckpt_every:  # before a (long) evaluation, never after
            save(ckpt_path, codec, disc, opt_g, opt_d, step, wall, info, args)
            last_ckpt = time.time()
        if args.eval_every > 0 and now - last_eval >= args.eval_every:
            for r in evaluate(codec, test_images, deltas):
                writer.writerow(["eval", f"{wall:.0f}", step, r["delta"], f"{r['bpp']:.4f}",
                                 f"{r['psnr']:.3f}", f"{r['ms_ssim']:.5f}", "", ""])
            log.flush()
            last_eval = time.time()
    save(ckpt_path, codec, disc, opt_g, opt_d, step, wall0 + time.time() - start, info, args)
    log.close()
    print(f"done: {step} steps, checkpoint {ckpt_path}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
