"""Seconds per view and bytes per view at several render settings, on the same validation scenes.

  nice -n 19 /usr/bin/python3 -m training.render.bench_speed --first 2 --scenes 2 --views 2 \
      --configs 640:8,640:16,320:16,320:32,320:64

A config is RESOLUTION:SAMPLES (640 = 640x480 downsampled to 320x240, 320 = rendered directly).
Per view: Cycles time, labelling time (depth + mask rays, rectangles), and the scene's settle and
grasp search amortised over its views; the load average is printed, since the machine is shared.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import resource
import subprocess
import tempfile
import time

import numpy as np

from . import settings as S
from .render_sets import blender_command


def measure(root: pathlib.Path, settings: S.RenderSettings, first: int, scenes: int,
            blender: str) -> dict:
    cmd = blender_command(blender, root, "val", first, first + scenes, settings)
    t0, cpu0 = time.monotonic(), resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    wall, cpu1 = time.monotonic() - t0, resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (cpu1.ru_utime + cpu1.ru_stime) - (cpu0.ru_utime + cpu0.ru_stime)
    metas = [json.loads(p.read_text()) for p in sorted((root / "val").rglob("pcd*meta.json"))]
    sec = [m["render"]["seconds"] for m in metas]
    per_scene = {}
    for m, s in zip(metas, sec):
        per_scene[m["scene_index"]] = s["settle"] + s["grasps"]
    files = [p for p in (root / "val").rglob("pcd*") if p.is_file()]
    n = max(1, len(metas))
    return dict(views=len(metas), render=float(np.mean([s["render"] for s in sec])),
                render_cpu=float(np.mean([s["render_cpu"] for s in sec])), cpu=cpu / n,
                label=float(np.mean([s["label"] for s in sec])),
                setup=sum(per_scene.values()) / n, wall=wall / n,
                kb=sum(p.stat().st_size for p in files) / 1e3 / n,
                rgb_kb=sum(p.stat().st_size for p in files if p.name.endswith("r.png")) / 1e3 / n)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--first", type=int, default=2, help="first validation scene (2: single)")
    ap.add_argument("--scenes", type=int, default=2, help="how many (3 onwards: clutter)")
    ap.add_argument("--views", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--configs", default="640:8,640:16,320:16,320:32,320:64")
    ap.add_argument("--blender", default="blender")
    args = ap.parse_args(argv)
    print(f"load average before: {os.getloadavg()[0]:.2f}", flush=True)
    # render: Cycles wall (CPU) s per view; setup: settle + grasp search per scene / views;
    # total: the whole Blender process (start-up included) per view, wall and CPU.
    print("config    views  render s (CPU)  label s  setup s  total s (CPU)  KB/view  RGB KB")
    for config in args.configs.split(","):
        res, samples = (int(x) for x in config.split(":"))
        if res not in (320, 640):
            raise SystemExit(f"config {config}: resolution must be 320 or 640")
        settings = S.RenderSettings(samples=samples, supersample=res == 640, threads=args.threads,
                                    views=args.views)
        with tempfile.TemporaryDirectory(prefix="edgegrasp-bench-") as tmp:
            r = measure(pathlib.Path(tmp), settings, args.first, args.scenes, args.blender)
        print(f"{config:9s} {r['views']:5d} {r['render']:8.2f} ({r['render_cpu']:5.2f}) "
              f"{r['label']:8.2f} {r['setup']:8.2f} {r['wall']:7.2f} ({r['cpu']:5.2f}) "
              f"{r['kb']:8.0f} {r['rgb_kb']:7.0f}  load {os.getloadavg()[0]:.2f}", flush=True)


if __name__ == "__main__":
    main()
