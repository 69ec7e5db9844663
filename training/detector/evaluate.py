"""Rectangle-metric accuracy of a model on a data set (Python side; the C++ evaluator is
detect/'s edgegrasp-eval-grasps)."""
from __future__ import annotations

import argparse
import json
import sys

import torch

from . import metric as M
from .postprocess import detect


@torch.no_grad()
def evaluate(model, dataset, limit: int | None = None) -> dict:
    was_training = model.training
    model.eval()
    n = len(dataset) if limit is None else min(limit, len(dataset))
    top1 = images = obj_ok = objs = 0
    for i in range(n):
        s = dataset[i]
        if len(s["grasps"]) == 0:
            continue
        out = detect(model, s["image"].unsqueeze(0))
        g = out["grasps"].double().numpy()
        sc = out["scores"].double().numpy()
        images += 1
        top1 += int(M.image_top1(g, sc, s["grasps"]))
        c, k = M.per_object(g, sc, s["grasps"], s["object_ids"])
        obj_ok, objs = obj_ok + c, objs + k
    model.train(was_training)
    return dict(images=images, image_top1=round(top1 / max(1, images), 4), objects=objs,
                per_object=round(obj_ok / max(1, objs), 4))


def main(argv=None):
    from .datasets import make_dataset
    from .train import load_checkpoint
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("checkpoint")
    ap.add_argument("--data", required=True, help="KIND:PATH (cornell | synthetic | ocid[@split])")
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--limit", type=int)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    kind, _, path = args.data.partition(":")
    split = "validation_0"
    if "@" in kind:
        kind, split = kind.split("@", 1)
    model, _ = load_checkpoint(args.checkpoint)
    print(json.dumps(evaluate(model, make_dataset(kind, path, split=split, scale=args.scale),
                              args.limit)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
