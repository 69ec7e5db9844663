"""Writes the accuracy-against-training-time table of the detector's model card from the run's
own evaluation history, between the card's `<!-- history -->` and `<!-- /history -->` markers.

    /usr/bin/python3 -m training.detector.history_table --card models/detector/MODEL_CARD.md
"""
from __future__ import annotations

import argparse
import json
import re

BEGIN, END = "<!-- history -->", "<!-- /history -->"


def table(history_path: str, every: int) -> str:
    rows = [json.loads(line) for line in open(history_path) if line.strip()]
    keep = [r for i, r in enumerate(rows)
            if r["step"] < every or r["step"] % every == 0 or i == len(rows) - 1]
    out = ["| step | training min | single object, image-wise top-1 | clutter, image-wise top-1 | "
           "clutter, per object |", "|---|---|---|---|---|"]
    for r in keep:
        s, c = r["synth_test_single"], r["synth_test_clutter"]
        out.append(f"| {r['step']} | {r['train_minutes']:.1f} | {100 * s['image_top1']:.0f} % | "
                   f"{100 * c['image_top1']:.0f} % | {100 * c['per_object']:.2f} % "
                   f"({round(c['per_object'] * c['objects'])}/{c['objects']}) |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--card", default="models/detector/MODEL_CARD.md")
    ap.add_argument("--history", default="training/checkpoints/detector/history.jsonl")
    ap.add_argument("--every", type=int, default=600, help="keep evaluations at multiples of this step")
    args = ap.parse_args(argv)
    card = open(args.card).read()
    if BEGIN not in card or END not in card:
        raise SystemExit(f"{args.card}: no {BEGIN} ... {END} markers")
    new = re.sub(re.escape(BEGIN) + ".*?" + re.escape(END),
                 lambda _: f"{BEGIN}\n{table(args.history, args.every)}\n{END}", card, flags=re.S)
    open(args.card, "w").write(new)
    print(f"wrote the history table of {args.card}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
