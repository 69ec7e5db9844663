"""Pack rendered sets into committed archives, and unpack them on a fresh machine.

  /usr/bin/python3 -m training.render.pack            # cache -> training/data/render/<set>/*.tar.xz
  /usr/bin/python3 -m training.render.pack --unpack   # training/data/render -> cache

One archive per complete chunk (writer.SCENES_PER_CHUNK scenes, every view present), named
<set>_c<chunk>.tar.xz; an existing archive is never rewritten, so packing again only adds new
chunks. Archives are byte-reproducible (sorted members, zero times and owners). After unpacking,
render_sets.py resumes: the unpacked views count as complete.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import tarfile

from . import sets, writer
from .render_sets import DEFAULT_OUT, SETTINGS_FILE, scenes_missing

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_ARCHIVES = REPO / "training" / "data" / "render"


def _set_names(root: pathlib.Path, wanted: str) -> list[str]:
    names = sorted(p.name for p in root.iterdir() if (p / SETTINGS_FILE).exists()) \
        if root.is_dir() else []
    return names if wanted == "all" else [n for n in wanted.split(",") if n in names]


def _reproducible(info: tarfile.TarInfo) -> tarfile.TarInfo:
    info.mtime, info.uid, info.gid, info.uname, info.gname = 0, 0, 0, "", ""
    return info


def pack_set(cache: pathlib.Path, archives: pathlib.Path, name: str) -> list[pathlib.Path]:
    src = cache / name
    views = json.loads((src / SETTINGS_FILE).read_text())["views"]
    size = sets.get(name).scenes if name in sets.SETS else None
    dst = archives / name
    dst.mkdir(parents=True, exist_ok=True)
    (dst / SETTINGS_FILE).write_bytes((src / SETTINGS_FILE).read_bytes())
    written = []
    for chunk in sorted(p for p in src.glob("c[0-9]*") if p.is_dir()):
        c = int(chunk.name[1:])
        first = c * writer.SCENES_PER_CHUNK
        last = first + writer.SCENES_PER_CHUNK if size is None else min(
            first + writer.SCENES_PER_CHUNK, size)
        target = dst / f"{name}_{chunk.name}.tar.xz"
        if target.exists() or scenes_missing(src, first, last, views):
            continue
        # meta.json marks a view complete: it goes last, so a cut-off unpack leaves no false mark.
        files = sorted((p for p in chunk.iterdir() if p.name.startswith("pcd")),
                       key=lambda p: (p.name.endswith("meta.json"), p.name))
        tmp = target.with_name("." + target.name + ".tmp")
        with tarfile.open(tmp, "w:xz") as tar:
            for f in files:
                tar.add(f, arcname=f"{chunk.name}/{f.name}", filter=_reproducible)
        os.replace(tmp, target)
        written.append(target)
    return written


def _safe_members(tar: tarfile.TarFile, archive: pathlib.Path):
    for m in tar.getmembers():
        parts = pathlib.PurePosixPath(m.name).parts
        if m.name.startswith("/") or ".." in parts or not (m.isfile() or m.isdir()):
            raise ValueError(f"{archive}: unsafe member {m.name!r}")
        yield m


def unpack_set(archives: pathlib.Path, cache: pathlib.Path, name: str) -> int:
    src, dst = archives / name, cache / name
    dst.mkdir(parents=True, exist_ok=True)
    settings = (src / SETTINGS_FILE).read_bytes()
    if (dst / SETTINGS_FILE).exists() and (dst / SETTINGS_FILE).read_bytes() != settings:
        raise SystemExit(f"{dst} holds views rendered with other settings than {src}")
    (dst / SETTINGS_FILE).write_bytes(settings)
    count = 0
    for archive in sorted(src.glob(f"{name}_c*.tar.xz")):
        with tarfile.open(archive, "r:xz") as tar:
            members = sorted(_safe_members(tar, archive),
                             key=lambda m: m.name.endswith("meta.json"))
            for m in members:
                out = dst / m.name
                if m.isdir() or out.exists():
                    continue
                out.parent.mkdir(parents=True, exist_ok=True)
                data = tar.extractfile(m).read()
                tmp = out.with_name("." + out.name + ".tmp")
                tmp.write_bytes(data)
                os.replace(tmp, out)
                count += 1
    return count


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--unpack", action="store_true", help="archives -> cache")
    ap.add_argument("--cache", type=pathlib.Path, default=DEFAULT_OUT)
    ap.add_argument("--archives", type=pathlib.Path, default=DEFAULT_ARCHIVES)
    ap.add_argument("--sets", default="all", help="'all' or a comma list")
    args = ap.parse_args(argv)
    if args.unpack:
        for name in _set_names(args.archives, args.sets):
            print(f"{name}: {unpack_set(args.archives, args.cache, name)} files unpacked")
        return
    for name in _set_names(args.cache, args.sets):
        written = pack_set(args.cache, args.archives, name)
        mb = sum(p.stat().st_size for p in written) / 1e6
        print(f"{name}: {len(written)} new archives, {mb:.1f} MB")


if __name__ == "__main__":
    main()
