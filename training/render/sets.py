"""The named rendered sets: disjoint seed ranges, which families and texture sources each uses.

Scene i of a set has seed seed_base + i; the ranges never overlap, so no held-out scene can be a
training scene. Test sets use training families and textures with unseen seeds (in-domain),
except leave_out, made only of the held-out families and the held-out texture package.
"""
from __future__ import annotations

import dataclasses

from . import families

_SEED_STRIDE = 1_000_000  # scenes per set at most (also the file naming range)


@dataclasses.dataclass(frozen=True)
class RenderSet:
    name: str
    seed_base: int
    scenes: int             # default size; a run renders any [start, end) of it
    single_per_10: int      # of every 10 consecutive scenes, how many hold one object
    families: tuple[str, ...]
    texture_split: str

    def seed(self, index: int) -> int:
        if not 0 <= index < _SEED_STRIDE:
            raise ValueError(f"{self.name}: scene index {index} outside [0, {_SEED_STRIDE})")
        return self.seed_base + index

    def variant(self, index: int) -> str:
        return "single" if index % 10 < self.single_per_10 else "clutter"


SETS = {s.name: s for s in (
    RenderSet("train", 1 * _SEED_STRIDE, 3000, 3, families.TRAIN_FAMILIES, "train"),
    RenderSet("val", 2 * _SEED_STRIDE, 50, 3, families.TRAIN_FAMILIES, "train"),
    RenderSet("test_single", 3 * _SEED_STRIDE, 100, 10, families.TRAIN_FAMILIES, "train"),
    RenderSet("test_clutter", 4 * _SEED_STRIDE, 100, 0, families.TRAIN_FAMILIES, "train"),
    RenderSet("leave_out", 5 * _SEED_STRIDE, 100, 5, families.LEAVE_OUT_FAMILIES, "leave_out"),
)}
# "all" renders the small held-out sets first, so they exist early in a long background run.
RENDER_ORDER = ("val", "test_single", "test_clutter", "leave_out", "train")


def custom_set(scenes: int, single_per_10: int = 3) -> RenderSet:
    """User meshes (--meshes): objects come from the folder, textures from the training split."""
    return RenderSet("custom", 6 * _SEED_STRIDE, scenes, single_per_10, (), "train")


def get(name: str) -> RenderSet:
    try:
        return SETS[name]
    except KeyError:
        raise ValueError(f"unknown set {name!r} (known: {', '.join(SETS)})") from None
