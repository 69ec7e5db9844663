"""The synthetic data sets, made by the edgegrasp-scenes CLI at fixed seeds.

Held-out sets use seeds that no training set uses, so they are never trained on.
"""
from __future__ import annotations

import os
import pathlib
import subprocess

from training.common.binaries import find_binary

REPO = pathlib.Path(__file__).resolve().parents[2]
CACHE = REPO / "training" / "data" / "cache"

# name: (count, seed, objects)
SETS = {
    "synth_train_few": (1500, 1001, "1-3"),
    "synth_train_clutter": (2500, 1002, "3-10"),
    "synth_test_single": (200, 9001, "1-1"),
    "synth_test_clutter": (200, 9002, "5-10"),
}
TRAIN_SETS = ("synth_train_few", "synth_train_clutter")
TEST_SETS = ("synth_test_single", "synth_test_clutter")


def find_scenes_binary() -> str:
    return find_binary("edgegrasp-scenes", "EDGEGRASP_SCENES")


def generate(out: pathlib.Path, count: int, seed: int, objects: str, binary: str | None = None,
             width: int = 320, height: int = 240) -> pathlib.Path:
    binary = binary or find_scenes_binary()
    # The trainers preload tcmalloc; a sanitizer build of the generator must not inherit it.
    env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
    subprocess.run([binary, "--out", str(out), "--count", str(count), "--seed", str(seed),
                    "--objects", objects, "--width", str(width), "--height", str(height)],
                   check=True, stdout=subprocess.DEVNULL, env=env)
    return out


def ensure(name: str) -> pathlib.Path:
    """The folder of a named set, generated on first use (a complete set has `count` images)."""
    count, seed, objects = SETS[name]
    out = CACHE / name
    if len(list(out.glob("pcd*r.png"))) != count:
        generate(out, count, seed, objects)
    return out
