"""Train the two-stage grasp detector.

  nohup nice -n 19 env LD_PRELOAD=libtcmalloc_minimal.so.4 /usr/bin/python3 -m \
      training.detector.train --steps 20000 --resume > training/runs/detector.log 2>&1 &

Data: the synthetic sets (made by edgegrasp-scenes at fixed seeds, synthetic.py) unless
--data KIND:PATH is given (KIND = cornell | synthetic | render | ocid[@split]; `synthetic:NAME`
with a set name of synthetic.py makes it when missing). Progress goes to stdout; checkpoints
(weights + optimizer + step + training seconds) and the accuracy history go to --out
(training/checkpoints/detector by default).

Generalisation (the rendered scenes of training/render): --augment adds photometric augmentation
(augment.py) to the flips; --init CKPT starts from another run's weights (a fine-tune: fresh
optimizer and schedule); --rescan-every N re-lists the `render` sets every N steps, so a set that
is still being rendered joins as its views complete (each rescan's image count is logged).
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import random
import sys
import time

import numpy as np
import torch

from . import grasp as G
from . import synthetic
from .config import DetectorConfig
from .augment import photometric
from .datasets import flip_sample, make_dataset
from .evaluate import evaluate
from .losses import detector_loss
from .model import GraspDetector

DEFAULT_OUT = synthetic.REPO / "training" / "checkpoints" / "detector"


def parse_data(specs, scale, allow_missing_render=False):
    """KIND[@split][*N]:PATH specs -> data sets; *N repeats a set N times in the mix (a small
    rendered set weighed against thousands of generated images)."""
    sets = []
    for spec in specs:
        kind, _, path = spec.partition(":")
        repeat = 1
        if "*" in kind:
            kind, n = kind.split("*", 1)
            repeat = int(n)
        split = "training_0"
        if "@" in kind:
            kind, split = kind.split("@", 1)
        if not path:
            raise SystemExit(f"--data wants KIND:PATH, got {spec!r}")
        if kind == "synthetic" and path in synthetic.SETS:
            path = synthetic.ensure(path)
        try:
            ds = make_dataset(kind, path, split=split, scale=scale)
        except FileNotFoundError as e:
            if kind == "render" and allow_missing_render:
                print(f"{spec}: {e}; joins at a later rescan", flush=True)
                continue
            raise
        sets.extend([ds] * repeat)
    return sets


def targets_of(sample, cfg: DetectorConfig):
    g = sample["grasps"]
    return dict(boxes=torch.from_numpy(G.grasps_to_boxes(g)).float(),
                labels=torch.from_numpy(1 + G.angle_to_bin(g[:, 4], cfg.num_angle_bins)).long())


def compact_optimizer_state(state: dict) -> dict:
    """Adam moments as bfloat16 (half the bytes of the committed checkpoint); load_state_dict
    casts them back to the parameters' float32."""
    out = dict(state)
    out["state"] = {k: {n: (t.to(torch.bfloat16) if torch.is_tensor(t) and t.is_floating_point()
                            and t.numel() > 1 else t) for n, t in v.items()}
                    for k, v in state["state"].items()}
    return out


def write_history(path: pathlib.Path, history: list[dict]) -> None:
    """The run's whole evaluation history (the checkpoint's), replacing the file: a run started
    afresh beside an old history.jsonl (e.g. one committed without its last.pt) rewrites it
    instead of appending a second copy of the same steps."""
    tmp = path.with_suffix(".tmp")
    tmp.write_text("".join(json.dumps(row) + "\n" for row in history))
    tmp.replace(path)


def save_checkpoint(path: pathlib.Path, model, opt, step, train_seconds, history):
    tmp = path.with_suffix(".tmp")
    opt_state = opt if isinstance(opt, dict) else compact_optimizer_state(opt.state_dict())
    torch.save(dict(model=model.state_dict(), optimizer=opt_state, step=step,
                    train_seconds=train_seconds, config=json.loads(model.cfg.to_json()),
                    history=history), tmp)
    tmp.replace(path)


def load_checkpoint(path, device="cpu"):
    ck = torch.load(path, map_location=device)
    cfg = DetectorConfig.from_dict(ck["config"])
    model = GraspDetector(cfg)
    model.load_state_dict(ck["model"])
    return model, ck


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--data", action="append", default=[], help="KIND:PATH, repeatable")
    ap.add_argument("--eval-data", action="append", default=[], help="KIND:PATH, repeatable")
    ap.add_argument("--scale", type=float, default=1.0, help="resize factor (0.5 for 640x480 sets)")
    ap.add_argument("--out", type=pathlib.Path, default=DEFAULT_OUT)
    ap.add_argument("--steps", type=int, default=20000, help="total steps (the lr drops x0.1 at 80%%)")
    ap.add_argument("--batch", type=int, default=8)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--backbone", choices=["resnet18", "resnet50"], default="resnet18")
    ap.add_argument("--width", type=float, default=1.0, help="channel multiplier of resnet18")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--resume", action="store_true", help="continue from OUT/last.pt if present")
    ap.add_argument("--keep-evals", action="store_true",
                    help="also keep the weights of every evaluated step (OUT/step_NNNNNN.pt), so a "
                         "checkpoint can be chosen on the validation history afterwards")
    ap.add_argument("--smoke", action="store_true", help="3 steps, batch 2, no eval (for CI)")
    ap.add_argument("--log-every", type=int, default=20)
    ap.add_argument("--save-every", type=int, default=200)
    ap.add_argument("--eval-every", type=int, default=1000)
    ap.add_argument("--eval-images", type=int, default=100, help="per held-out set")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--init", type=pathlib.Path, help="start from this checkpoint's weights")
    ap.add_argument("--augment", action="store_true", help="photometric augmentation (augment.py)")
    ap.add_argument("--rescan-every", type=int, default=0,
                    help="re-list the render sets every N steps (0: never)")
    args = ap.parse_args(argv)
    if args.smoke:
        args.steps, args.batch, args.eval_every, args.log_every = 3, 2, 0, 1
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    random.seed(args.seed)
    gen = torch.Generator().manual_seed(args.seed)

    train_sets = parse_data(args.data, args.scale, bool(args.rescan_every)) if args.data else [
        make_dataset("synthetic", synthetic.ensure(n)) for n in synthetic.TRAIN_SETS]
    if args.eval_data:
        eval_sets = dict(zip(args.eval_data, parse_data(args.eval_data, args.scale)))
    elif args.data:
        eval_sets = {}
    else:
        eval_sets = {n: make_dataset("synthetic", synthetic.ensure(n)) for n in synthetic.TEST_SETS}
    dataset = torch.utils.data.ConcatDataset(train_sets)

    args.out.mkdir(parents=True, exist_ok=True)
    last = args.out / "last.pt"
    history, step, train_seconds = [], 0, 0.0
    if args.resume and last.exists():
        model, ck = load_checkpoint(last)
        step, train_seconds, history = ck["step"], ck["train_seconds"], ck.get("history", [])
        print(f"resumed from {last} at step {step} ({train_seconds / 60:.1f} min trained)", flush=True)
    elif args.init:
        ck = None
        model, _ = load_checkpoint(args.init)
        print(f"initialised from {args.init} ({model.cfg.backbone} width {model.cfg.width})",
              flush=True)
    else:
        ck = None
        model = GraspDetector(DetectorConfig(backbone=args.backbone, width=args.width))
    model.to(args.device)
    opt = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=1e-4)
    if ck is not None and "optimizer" in ck:
        opt.load_state_dict(ck["optimizer"])
    cfg = model.cfg
    n_params = sum(p.numel() for p in model.parameters())
    print(f"detector: {cfg.backbone} width {cfg.width}, {n_params / 1e6:.2f} M parameters, "
          f"{len(dataset)} training images, batch {args.batch}, device {args.device}", flush=True)

    order = []
    t_last = time.time()
    while step < args.steps:
        if args.rescan_every and args.data and step % args.rescan_every == 0 and step > 0:
            dataset = torch.utils.data.ConcatDataset(parse_data(args.data, args.scale, True))
            order = []
            print(f"rescan at step {step}: {len(dataset)} training images", flush=True)
        warm = min(1.0, (step + 1) / 200)
        lr = args.lr * warm * (0.1 if step >= 0.8 * args.steps else 1.0)
        for group in opt.param_groups:
            group["lr"] = lr
        if len(order) < args.batch:
            order += torch.randperm(len(dataset), generator=gen).tolist()
        batch = [dataset[order.pop()] for _ in range(args.batch)]
        batch = [flip_sample(s, horizontal=random.random() < 0.5) if random.random() < 0.5 else s
                 for s in batch]
        if args.augment:
            batch = [dict(s, image=photometric(s["image"], gen)) for s in batch]
        images = torch.stack([s["image"] for s in batch]).to(args.device)
        targets = [{k: v.to(args.device) for k, v in targets_of(s, cfg).items()} for s in batch]
        t0 = time.time()
        model.train()
        losses = detector_loss(model, images, targets, gen)
        opt.zero_grad(set_to_none=True)
        losses["total"].backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
        opt.step()
        step += 1
        train_seconds += time.time() - t0
        if not math.isfinite(float(losses["total"])):
            raise SystemExit(f"loss is not finite at step {step}: {losses}")
        if step % args.log_every == 0 or step == args.steps:
            now = time.time()
            parts = " ".join(f"{k} {float(v):.4f}" for k, v in losses.items())
            print(f"step {step} lr {lr:.2e} {parts} | {args.log_every / (now - t_last):.2f} steps/s "
                  f"| trained {train_seconds / 60:.1f} min", flush=True)
            t_last = now
        if step % args.save_every == 0 or step == args.steps:
            save_checkpoint(last, model, opt, step, train_seconds, history)
        if args.eval_every and eval_sets and (step % args.eval_every == 0 or step == args.steps):
            row = dict(step=step, train_minutes=round(train_seconds / 60, 2))
            for name, ds in eval_sets.items():
                r = evaluate(model, ds, limit=args.eval_images)
                row[name] = r
            history.append(row)
            write_history(args.out / "history.jsonl", history)
            print("eval " + json.dumps(row), flush=True)
            save_checkpoint(last, model, opt, step, train_seconds, history)
            if args.keep_evals:
                save_checkpoint(args.out / f"step_{step:06d}.pt", model, {}, step, train_seconds,
                                history)
    save_checkpoint(last, model, opt, step, train_seconds, history)
    print(f"done: step {step}, {train_seconds / 60:.1f} min trained, checkpoint {last}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
