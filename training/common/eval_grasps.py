"""Runs the project's C++ grasp evaluator (`edgegrasp-eval-grasps`) on a Cornell-format folder and
reads its summary into numbers: the one place the training tools parse its output."""
from __future__ import annotations

import os
import pathlib
import re
import subprocess

from training.common.binaries import find_binary

_PATTERNS = {
    "images": r"images: (\d+)",
    "objects": r"objects: (\d+)",
    "top1": r"image-wise top-1: ([\d.]+) %",
    "top5": r"image-wise top-5: ([\d.]+) %",
    "no_grasp": r"images with no grasp: ([\d.]+) %",
    "per_object": r"per-object: ([\d.]+) %",
}
_COUNTS = {"top1_n": r"image-wise top-1: [\d.]+ % \((\d+/\d+)\)",
           "per_object_n": r"per-object: [\d.]+ % \((\d+/\d+)\)"}
FAILURES = ("no grasp", "on background", "wrong angle", "size", "wrong position")


def find_evaluator() -> str:
    return find_binary("edgegrasp-eval-grasps", "EDGEGRASP_EVAL_GRASPS")


def parse_output(text: str) -> dict:
    """The evaluator's summary lines as numbers; raises when one is missing."""
    row: dict = {}
    for key, pattern in {**_PATTERNS, **_COUNTS}.items():
        m = re.search(pattern, text)
        if not m:
            raise RuntimeError(f"evaluator output has no '{key}':\n{text}")
        row[key] = m.group(1) if key in _COUNTS else float(m.group(1))
    row["failures"] = {}
    for name in FAILURES:
        m = re.search(rf"{name} (\d+) \(", text)
        row["failures"][name] = int(m.group(1)) if m else 0
    return row


def evaluate(binary: str, folder: pathlib.Path | str, model: str) -> dict:
    """`binary --data folder --model model`, parsed (sanitizer builds: LD_PRELOAD is dropped)."""
    env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
    out = subprocess.run([binary, "--data", str(folder), "--model", model], check=True,
                         capture_output=True, text=True, env=env).stdout
    return parse_output(out)
