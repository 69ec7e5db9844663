"""Train codec v2 (hyperprior.py): the v1 encoder and decoder with an int8 scale hyperprior.

    setsid nohup nice -n 19 env LD_PRELOAD=libtcmalloc_minimal.so.4 /usr/bin/python3 -m \\
        training.codec.train_v2 --init training/checkpoints/codec/latest.pt --resume \\
        > training/checkpoints/codec_v2/train.out 2>&1 &
    /usr/bin/python3 -m training.codec.train_v2 --smoke      # CI: a few steps on tiny crops

loss = bpp(y | ẑ) + bpp(ẑ) + λ(Δ)·D + w·adv, D = (1 − MS-SSIM on RGB) + L1 on RGB + c·L1 on the
chroma planes (Cb, Cr of BT.601): the chroma term is what v1 lacked (grey skies came back tinted).
As in v1, one network serves every operating point: each step draws Δ from --deltas.

Data: v1's training photos (photos.TRAIN) and the wider set (photos.WIDER, ukui-wallpapers, since
step 18300), synthetic grasp scenes, and the rendered training views
of training/render (complete views only) when they exist: the images a robot sends. v1's held-out
photos (photos.TEST) and the unseen evaluation set (photos.UNSEEN) are never trained on. --init starts the encoder and decoder from a v1
checkpoint (the hyper networks start fresh); --resume continues this run's own checkpoint.
"""

from __future__ import annotations

import argparse
import csv
import os
import pathlib
import random
import time

import numpy as np
import torch

from . import hyperprior as H
from . import model as M
from .metrics import ms_ssim
from .train import DEFAULT_DELTAS, Crops, save

REPO = pathlib.Path(__file__).resolve().parents[2]
RENDER_TRAIN = REPO / "training" / "data" / "cache" / "render" / "train"


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--steps", type=int, default=0, help="stop after this many steps (0: never)")
    ap.add_argument("--batch", type=int, default=4)
    ap.add_argument("--crop", type=int, default=128)
    ap.add_argument("--deltas", default=DEFAULT_DELTAS)
    ap.add_argument("--lam", type=float, default=20.0, help="λ(Δ) = lam / Δ")
    ap.add_argument("--l1-weight", type=float, default=1.0)
    ap.add_argument("--chroma-weight", type=float, default=2.0)
    ap.add_argument("--adv-weight", type=float, default=0.002)
    ap.add_argument("--adv-start", type=int, default=2000)
    ap.add_argument("--lr", type=float, default=1e-4)
    ap.add_argument("--lr-hyper", type=float, default=5e-4)
    ap.add_argument("--init", default="", help="a v1 checkpoint (training/checkpoints/codec)")
    ap.add_argument("--ckpt-dir", default="training/checkpoints/codec_v2")
    ap.add_argument("--ckpt-every", type=float, default=300.0, help="seconds")
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--scenes", type=int, default=32)
    ap.add_argument("--renders", type=int, default=400, help="rendered views at most (0: none)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--smoke", action="store_true", help="3 steps on 64² crops, into a temp dir")
    args = ap.parse_args(argv)
    if args.smoke:
        args.steps, args.batch, args.crop, args.adv_start = 3, 2, 64, 1
        args.scenes, args.renders = 0, 0
    return args


def chroma(x: torch.Tensor) -> torch.Tensor:
    """The Cb and Cr planes (BT.601, full range) of RGB in [0, 1]: [N, 2, H, W]."""
    r, g, b = x[:, 0], x[:, 1], x[:, 2]
    cb = -0.168736 * r - 0.331264 * g + 0.5 * b
    cr = 0.5 * r - 0.418688 * g - 0.081312 * b
    return torch.stack([cb, cr], 1)


def rendered_views(limit: int) -> list[np.ndarray]:
    """Up to `limit` complete rendered training views (RGB), evenly over what exists."""
    from .photos import load_rgb

    if limit <= 0 or not RENDER_TRAIN.is_dir():
        return []
    views = sorted(m.with_name(m.name[: -len("meta.json")] + "r.png")
                   for m in RENDER_TRAIN.rglob("pcd*meta.json"))
    step = max(1, len(views) // limit)
    return [load_rgb(str(v)) for v in views[::step][:limit]]


def loss_terms(codec: H.HyperCodec, x: torch.Tensor, delta: float, args) -> dict:
    x_hat, bpp_y, bpp_z, _, _ = codec(x, delta)
    mss = ms_ssim(x_hat, x).mean()
    l1 = (x_hat - x).abs().mean()
    l1c = (chroma(x_hat) - chroma(x)).abs().mean()
    dist = (1 - mss) + args.l1_weight * l1 + args.chroma_weight * l1c
    return {"x_hat": x_hat, "bpp_y": bpp_y, "bpp_z": bpp_z, "ms_ssim": mss, "dist": dist,
            "loss": bpp_y + bpp_z + args.lam / delta * dist}


def main(argv=None) -> int:
    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    deltas = [float(d) for d in args.deltas.split(",")]
    from .photos import load_scenes, load_split

    if args.smoke and args.ckpt_dir == "training/checkpoints/codec_v2":
        import tempfile
        args.ckpt_dir = tempfile.mkdtemp(prefix="codec_v2_smoke_")
    os.makedirs(args.ckpt_dir, exist_ok=True)
    ckpt_path = os.path.join(args.ckpt_dir, "latest.pt")
    log_path = os.path.join(args.ckpt_dir, "train_log.csv")

    photos = [im for _, im in load_split("train") + load_split("wider")]
    images = photos + [im for _, im in load_scenes("train", args.scenes)] + rendered_views(args.renders)
    codec, disc = H.HyperCodec(), M.Discriminator()
    hyper = [p for n, p in codec.named_parameters() if n.split(".")[0] in ("h_a", "h_s", "z_rate")]
    base = [p for n, p in codec.named_parameters() if n.split(".")[0] not in ("h_a", "h_s", "z_rate")]
    opt_g = torch.optim.Adam([{"params": base, "lr": args.lr}, {"params": hyper, "lr": args.lr_hyper}])
    opt_d = torch.optim.Adam(disc.parameters(), lr=2e-4, betas=(0.5, 0.999))
    step, wall0 = 0, 0.0
    if args.resume and os.path.exists(ckpt_path):
        ck = torch.load(ckpt_path, map_location="cpu")
        codec.load_state_dict(ck["codec"])
        disc.load_state_dict(ck["disc"])
        opt_g.load_state_dict(ck["opt_g"])
        opt_d.load_state_dict(ck["opt_d"])
        step, wall0 = ck["step"], ck["wall_s"]
        print(f"resumed from {ckpt_path} at step {step}, {wall0:.0f} s of training", flush=True)
    elif args.init:
        v1 = torch.load(args.init, map_location="cpu")["codec"]
        mine = codec.state_dict()
        taken = {k: v for k, v in v1.items() if (k.startswith("enc.") or k.startswith("dec.")) and k in mine}
        mine.update(taken)
        codec.load_state_dict(mine)
        disc.load_state_dict(torch.load(args.init, map_location="cpu")["disc"])
        print(f"encoder and decoder from {args.init} ({len(taken)} tensors)", flush=True)
    crops = Crops(images, args.crop, args.seed + step)
    if step == 0:  # seed the hyper networks' activation ranges before the first update
        codec.train()
        with torch.no_grad():
            for _ in range(3):
                codec(crops.batch(args.batch), deltas[0])
    print(f"codec v2: {len(images)} training images ({len(photos)} photos), "
          f"{sum(p.numel() for p in hyper) / 1e3:.0f} k hyper parameters", flush=True)
    new_log = not os.path.exists(log_path)
    log = open(log_path, "a", newline="")
    writer = csv.writer(log)
    if new_log:
        writer.writerow(["wall_s", "step", "bpp_y", "bpp_z", "ms_ssim", "loss"])
    bce = torch.nn.BCEWithLogitsLoss()
    start = last_ckpt = time.time()
    acc = {"bpp_y": 0.0, "bpp_z": 0.0, "ms_ssim": 0.0, "loss": 0.0, "n": 0}
    codec.train()
    while args.steps == 0 or step < args.steps:
        x = crops.batch(args.batch)
        delta = random.Random(args.seed * 1000003 + step).choice(deltas)
        t = loss_terms(codec, x, delta, args)
        loss = t["loss"]
        use_adv = args.adv_weight > 0 and step >= args.adv_start
        if use_adv:
            logits = disc(t["x_hat"])
            loss = loss + args.adv_weight * args.lam / delta * bce(logits, torch.ones_like(logits))
        opt_g.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(codec.parameters(), 5.0)
        opt_g.step()
        if use_adv:
            real, fake = disc(x), disc(t["x_hat"].detach())
            loss_d = bce(real, torch.ones_like(real)) + bce(fake, torch.zeros_like(fake))
            opt_d.zero_grad(set_to_none=True)
            loss_d.backward()
            opt_d.step()
        if not np.isfinite(float(loss)):
            raise FloatingPointError(f"loss is {float(loss)} at step {step}")
        step += 1
        for k in ("bpp_y", "bpp_z", "ms_ssim"):
            acc[k] += float(t[k])
        acc["loss"] += float(loss)
        acc["n"] += 1
        wall = wall0 + time.time() - start
        if step % 50 == 0 or args.smoke:
            n = acc["n"]
            writer.writerow([f"{wall:.0f}", step] + [f"{acc[k] / n:.5f}" for k in
                                                      ("bpp_y", "bpp_z", "ms_ssim", "loss")])
            log.flush()
            print(f"step {step} wall {wall:.0f}s bpp y {acc['bpp_y'] / n:.4f} z {acc['bpp_z'] / n:.4f} "
                  f"ms-ssim {acc['ms_ssim'] / n:.4f} loss {acc['loss'] / n:.3f}", flush=True)
            acc = dict.fromkeys(acc, 0.0)
            acc["n"] = 0
        if time.time() - last_ckpt >= args.ckpt_every:
            save(ckpt_path, codec, disc, opt_g, opt_d, step, wall, {}, args)
            last_ckpt = time.time()
    save(ckpt_path, codec, disc, opt_g, opt_d, step, wall0 + time.time() - start, {}, args)
    log.close()
    print(f"done: {step} steps, checkpoint {ckpt_path}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
