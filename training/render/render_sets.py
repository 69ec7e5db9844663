"""Render named sets (sets.py) with Blender, resumably: scenes are handed to Blender in batches,
batches whose views are all complete are skipped, and Blender itself skips complete views.

  # everything, in the background, leaving a core for builds (children inherit the niceness):
  nohup nice -n 19 /usr/bin/python3 -m training.render.render_sets --sets all \
      > training/data/cache/render.log 2>&1 &
  # one range of one set:
  /usr/bin/python3 -m training.render.render_sets --sets train --start 0 --end 100
  # your own meshes (mm):
  /usr/bin/python3 -m training.render.render_sets --sets custom --meshes DIR --end 200

A set's render settings are recorded in OUT/<set>/render_settings.json on its first run; a later
run with other settings is refused, so one set never mixes two sample counts.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import pathlib
import shutil
import subprocess
import sys
import time

from . import settings as S, sets, writer

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_OUT = REPO / "training" / "data" / "cache" / "render"
SCRIPT = REPO / "training" / "render" / "blender" / "render_scenes.py"
SETTINGS_FILE = "render_settings.json"


def scenes_missing(set_root: pathlib.Path, start: int, end: int, views: int) -> list[int]:
    return [i for i in range(start, end)
            if not all(writer.view_complete(set_root, i, v) for v in range(views))]


def check_settings(set_root: pathlib.Path, settings: S.RenderSettings) -> None:
    """Record the set's settings, or refuse settings that differ from the recorded ones."""
    path = set_root / SETTINGS_FILE
    mine = dataclasses.asdict(settings)
    mine.pop("threads")  # threads change the speed, not the images
    if path.exists():
        theirs = json.loads(path.read_text())
        if theirs != mine:
            raise SystemExit(f"{set_root} was rendered with {theirs}, not {mine}: render into "
                             "another --out or delete it")
        return
    set_root.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(mine, indent=1, sort_keys=True) + "\n")


def blender_command(blender: str, out: pathlib.Path, set_name: str, start: int, end: int,
                    settings: S.RenderSettings, meshes=None) -> list[str]:
    cmd = [blender, "-b", "--factory-startup", "--python", str(SCRIPT), "--",
           "--out", str(out), "--set", set_name, "--start", str(start), "--end", str(end)]
    cmd += settings.cli()
    return cmd + (["--meshes", str(meshes)] if meshes else [])


def render_set(set_def, start, end, settings, out, blender, batch, meshes, keep_going, quiet):
    root = out / set_def.name
    check_settings(root, settings)
    missing = scenes_missing(root, start, end, settings.views)
    print(f"{set_def.name}: scenes [{start}, {end}), {len(missing)} to render", flush=True)
    t0, done = time.monotonic(), 0
    while missing:
        first = missing[0]
        last = first + 1
        while last < end and last - first < batch and last in missing:
            last += 1
        cmd = blender_command(blender, out, set_def.name, first, last, settings, meshes)
        # Blender's stdout carries Cycles' progress (~40 lines a view): pass on only the
        # script's one line per view. Errors arrive on stderr, untouched.
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
        for line in proc.stdout:
            if not quiet and line.startswith(f"{set_def.name} scene "):
                print(line, end="", flush=True)
        if proc.wait() != 0:
            msg = f"{set_def.name}: blender failed on scenes [{first}, {last}): {' '.join(cmd)}"
            if not keep_going:
                raise SystemExit(msg)
            print(msg, file=sys.stderr, flush=True)
        done += last - first
        missing = [i for i in missing if i >= last]
        rate = (time.monotonic() - t0) / done
        print(f"{set_def.name}: {done} scenes in {time.monotonic() - t0:.0f} s "
              f"({rate:.1f} s/scene), {len(missing)} left, ETA {rate * len(missing) / 3600:.1f} h",
              flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sets", required=True,
                    help=f"'all' ({', '.join(sets.RENDER_ORDER)}), a comma list, or 'custom'")
    ap.add_argument("--out", type=pathlib.Path, default=DEFAULT_OUT)
    ap.add_argument("--start", type=int, default=0)
    ap.add_argument("--end", type=int, help="default: the set's size (needed for custom)")
    ap.add_argument("--batch", type=int, default=5, help="scenes per Blender process")
    ap.add_argument("--meshes", type=pathlib.Path, help="custom: folder of .obj/.ply/.stl in mm")
    ap.add_argument("--blender", default="blender")
    ap.add_argument("--keep-going", action="store_true", help="log a failed batch and go on")
    ap.add_argument("--quiet", action="store_true", help="no line per view, only per batch")
    S.add_arguments(ap)
    args = ap.parse_args(argv)
    settings = S.from_args(args)
    if shutil.which(args.blender) is None:
        raise SystemExit(f"{args.blender} not found: "
                         "apt-get install --no-install-recommends blender")
    if args.sets == "custom":
        if not args.meshes or args.end is None:
            ap.error("--sets custom needs --meshes DIR and --end N")
        todo = [sets.custom_set(args.end)]
    else:
        names = sets.RENDER_ORDER if args.sets == "all" else args.sets.split(",")
        todo = [sets.get(n) for n in names]
        if args.meshes:
            ap.error("--meshes goes with --sets custom")
    if len(todo) > 1 and (args.start or args.end is not None):
        ap.error("--start/--end need a single set")
    for set_def in todo:
        end = set_def.scenes if args.end is None else args.end
        render_set(set_def, args.start, end, settings, args.out, args.blender, args.batch,
                   args.meshes.resolve() if args.meshes else None, args.keep_going, args.quiet)


if __name__ == "__main__":
    main()
