"""The capacity study's accuracy half: backbones trained from scratch on the same data, steps,
batch, learning rate and seed, compared on their validation histories (never on a test set) by
choose's rule (the mean image-wise top-1 over the validation sets the runs evaluated).

    /usr/bin/python3 -m training.detector.capacity \
      --run "width 0.25=training/checkpoints/capacity/w0.25" \
      --run "width 0.5=training/checkpoints/capacity/w0.5" --card models/detector/MODEL_CARD.md

Each run is a train.py --out folder with a history.jsonl; the table has one row per run and
evaluated step (`NAME=DIR@STEP`: that step's row only, e.g. the shipped checkpoint's). With --card, the table replaces the text between the card's `<!-- capacity -->`
and `<!-- /capacity -->` markers; otherwise it is printed.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import re

from training.detector.choose import score

BEGIN, END = "<!-- capacity -->", "<!-- /capacity -->"


def _short(name: str) -> str:
    """A validation set's column name: its folder (`render:.../render/val` → `render/val`)."""
    path = name.split(":", 1)[-1].rstrip("/")
    parts = path.split("/")
    return "/".join(parts[-2:]) if parts[-1] == "val" else parts[-1]


def history(run: pathlib.Path) -> list[dict]:
    path = run / "history.jsonl"
    if not path.exists():
        raise FileNotFoundError(f"{path} missing: the run must evaluate (--eval-data)")
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    if not rows:
        raise ValueError(f"{path} holds no evaluation")
    return rows


def table(runs: list[tuple[str, pathlib.Path]]) -> str:
    histories = []
    for name, path in runs:
        text = str(path)
        step = None
        if "@" in text:
            text, _, at = text.rpartition("@")
            step = int(at)
        rows = history(pathlib.Path(text))
        if step is not None:
            rows = [r for r in rows if r["step"] == step]
            if not rows:
                raise ValueError(f"{name}: {text} has no evaluation at step {step}")
        histories.append((name, rows))
    sets = [k for k, v in histories[0][1][0].items() if isinstance(v, dict) and "image_top1" in v]
    for name, rows in histories:
        for row in rows:
            have = [k for k, v in row.items() if isinstance(v, dict) and "image_top1" in v]
            if have != sets:
                raise ValueError(f"{name} step {row['step']}: evaluated {have}, not {sets}: "
                                 "the runs must share their validation sets")
    head = ["backbone", "step", "training min"] + [f"{_short(s)} top-1" for s in sets] + [
        "mean (choose's rule)"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name, rows in histories:
        for row in rows:
            cells = [name, str(row["step"]), f"{row['train_minutes']:.1f}"]
            cells += [f"{100 * row[s]['image_top1']:.1f} %" for s in sets]
            cells.append(f"{100 * score(row):.2f} %")
            out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--run", action="append", required=True, help="NAME=DIR, repeatable")
    ap.add_argument("--card", type=pathlib.Path, help="write the table into this model card")
    args = ap.parse_args(argv)
    runs = []
    for spec in args.run:
        name, sep, path = spec.partition("=")
        if not sep or not name or not path:
            raise SystemExit(f"--run {spec!r}: expected NAME=DIR")
        runs.append((name, pathlib.Path(path)))
    text = table(runs)
    if args.card is None:
        print(text)
        return 0
    card = args.card.read_text()
    if BEGIN not in card or END not in card:
        raise SystemExit(f"{args.card}: no {BEGIN} ... {END} markers")
    args.card.write_text(re.sub(re.escape(BEGIN) + ".*?" + re.escape(END),
                                lambda _: f"{BEGIN}\n{text}\n{END}", card, flags=re.S))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
