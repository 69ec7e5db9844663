"""Choose a training run's checkpoint on its validation history (never on a test set).

    /usr/bin/python3 -m training.detector.choose training/checkpoints/detector_v3

The run must have been trained with --keep-evals (one OUT/step_NNNNNN.pt per evaluated step). The
rule: the highest mean image-wise top-1 over the validation sets the run evaluated (rendered
views, generated photo tables, generated single and clutter: each set counts once, so no one domain
decides alone); a tie goes to the earlier step. Prints the chosen checkpoint's path on the last
line, and the ranking above it.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys


def score(row: dict) -> float:
    sets = [v for v in row.values() if isinstance(v, dict) and "image_top1" in v]
    if not sets:
        raise ValueError(f"step {row.get('step')} has no validation results")
    return sum(s["image_top1"] for s in sets) / len(sets)


def ranking(run: pathlib.Path) -> list[tuple[float, int, pathlib.Path]]:
    history = run / "history.jsonl"
    if not history.exists():
        raise FileNotFoundError(f"{history} missing: train with --eval-data and --keep-evals")
    rows = [json.loads(line) for line in history.read_text().splitlines() if line.strip()]
    ranked = []
    for row in rows:
        path = run / f"step_{row['step']:06d}.pt"
        if path.exists():
            ranked.append((score(row), row["step"], path))
    if not ranked:
        raise FileNotFoundError(f"no step_NNNNNN.pt beside {history}: train with --keep-evals")
    return sorted(ranked, key=lambda r: (-r[0], r[1]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("run", type=pathlib.Path, help="the training run's --out folder")
    args = ap.parse_args(argv)
    ranked = ranking(args.run)
    for s, step, _ in ranked:
        print(f"step {step}: mean validation top-1 {100 * s:.2f} %", file=sys.stderr)
    print(ranked[0][2])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
