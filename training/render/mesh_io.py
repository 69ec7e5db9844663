"""Reading user meshes (.obj, .ply, .stl; millimetres) for `--meshes DIR`.

Only triangles/polygons and positions are read (polygons are fanned). A mesh must be closed for
the antipodal labels to mean anything; its winding is made outward if the whole mesh is inside
out (negative signed volume). Errors name the file and what is wrong.
"""
from __future__ import annotations

import pathlib
import struct

import numpy as np

from .mesh import Mesh, flipped

MESH_SUFFIXES = (".obj", ".ply", ".stl")


def _fan(polygon):
    return [(polygon[0], polygon[i], polygon[i + 1]) for i in range(1, len(polygon) - 1)]


def _read_obj(path: pathlib.Path):
    verts, faces = [], []
    for line_no, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            verts.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f":
            idx = [int(tok.split("/")[0]) for tok in parts[1:]]
            # OBJ indices are 1-based; negative ones count back from the latest vertex.
            idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
            if len(idx) < 3:
                raise ValueError(f"{path}:{line_no}: face with fewer than 3 vertices")
            faces += _fan(idx)
    return verts, faces


def _read_stl(path: pathlib.Path):
    data = path.read_bytes()
    if len(data) >= 84:
        (count,) = struct.unpack_from("<I", data, 80)
        if 84 + 50 * count == len(data):  # binary: the size is exact
            rec = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                                      ("attr", "<u2")]), count=count, offset=84)
            tri = rec["v"].astype(np.float64).reshape(-1, 3)
            return tri, np.arange(len(tri)).reshape(-1, 3)
    lines = data.decode(errors="replace").splitlines()
    verts = [[float(x) for x in ln.split()[1:4]] for ln in lines if ln.strip().startswith("vertex")]
    if len(verts) % 3:
        raise ValueError(f"{path}: ASCII STL with {len(verts)} vertices, not whole triangles")
    return verts, np.arange(len(verts)).reshape(-1, 3)


_PLY_TYPES = {"char": "i1", "uchar": "u1", "short": "i2", "ushort": "u2", "int": "i4",
              "uint": "u4", "float": "f4", "double": "f8", "int8": "i1", "uint8": "u1",
              "int16": "i2", "uint16": "u2", "int32": "i4", "uint32": "u4", "float32": "f4",
              "float64": "f8"}


def _read_ply(path: pathlib.Path):
    data = path.read_bytes()
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise ValueError(f"{path}: not a PLY file")
    header = data[:end].decode(errors="replace").splitlines()
    body = data[data.index(b"\n", end) + 1:]
    fmt = next((h.split()[1] for h in header if h.startswith("format")), None)
    elements = []  # [name, count, [(prop name, type, list count type or None)]]
    for h in header:
        t = h.split()
        if t[:1] == ["element"]:
            elements.append([t[1], int(t[2]), []])
        elif t[:1] == ["property"]:
            if t[1] == "list":
                elements[-1][2].append((t[4], t[3], t[2]))
            else:
                elements[-1][2].append((t[2], t[1], None))
    if fmt == "ascii":
        return _ply_ascii(path, elements, body.decode(errors="replace").split())
    if fmt not in ("binary_little_endian", "binary_big_endian"):
        raise ValueError(f"{path}: unsupported PLY format {fmt!r}")
    order = "<" if fmt == "binary_little_endian" else ">"
    verts, faces, pos = None, [], 0
    for name, count, props in elements:
        if all(lc is None for _, _, lc in props):
            dt = np.dtype([(p, order + _PLY_TYPES[t]) for p, t, _ in props])
            rec = np.frombuffer(body, dtype=dt, count=count, offset=pos)
            pos += dt.itemsize * count
            if name == "vertex":
                verts = np.stack([rec["x"], rec["y"], rec["z"]], 1).astype(np.float64)
            continue
        for _ in range(count):  # elements with lists (faces) are read one by one
            poly = None
            for p, t, lc in props:
                if lc is None:
                    pos += np.dtype(_PLY_TYPES[t]).itemsize
                    continue
                n = int(np.frombuffer(body, order + _PLY_TYPES[lc], 1, pos)[0])
                pos += np.dtype(_PLY_TYPES[lc]).itemsize
                vals = np.frombuffer(body, order + _PLY_TYPES[t], n, pos)
                pos += vals.nbytes
                if p in ("vertex_indices", "vertex_index"):
                    poly = vals.astype(np.int64).tolist()
            if name == "face" and poly:
                faces += _fan(poly)
    return verts, faces


def _ply_ascii(path, elements, tokens):
    verts, faces, pos = None, [], 0
    for name, count, props in elements:
        rows = []
        for _ in range(count):
            row = {}
            for p, _, lc in props:
                if lc is None:
                    row[p] = float(tokens[pos])
                    pos += 1
                else:
                    n = int(tokens[pos])
                    row[p] = [int(x) for x in tokens[pos + 1:pos + 1 + n]]
                    pos += 1 + n
            rows.append(row)
        if name == "vertex":
            verts = [[r["x"], r["y"], r["z"]] for r in rows]
        elif name == "face":
            for r in rows:
                faces += _fan(r.get("vertex_indices", r.get("vertex_index", [])))
    if verts is None:
        raise ValueError(f"{path}: PLY without vertices")
    return verts, faces


def load_mesh(path) -> Mesh:
    """A closed mesh in mm, centred on its bounding box, winding outward."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"mesh file {path} does not exist")
    suffix = path.suffix.lower()
    readers = {".obj": _read_obj, ".stl": _read_stl, ".ply": _read_ply}
    if suffix not in readers:
        raise ValueError(f"{path}: unsupported mesh type {suffix!r} ({', '.join(MESH_SUFFIXES)})")
    try:
        verts, faces = readers[suffix](path)
    except (ValueError, IndexError, KeyError, struct.error) as e:
        raise ValueError(f"{path}: malformed {suffix[1:].upper()} file: {e}") from e
    verts = np.asarray(verts, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if len(faces) == 0:
        raise ValueError(f"{path}: no faces")
    if not np.isfinite(verts).all():
        raise ValueError(f"{path}: non-finite vertex coordinates")
    if faces.min() < 0 or faces.max() >= len(verts):
        raise ValueError(f"{path}: face index out of range (0..{len(verts) - 1})")
    mesh = _welded(Mesh(verts, faces))
    lo, hi = mesh.bounds()
    mesh = mesh.translated(-(lo + hi) / 2)
    if not _is_closed(mesh):
        raise ValueError(f"{path}: mesh is not closed (every edge must join exactly two faces); "
                         "grasps are found by casting rays through the solid")
    return flipped(mesh) if mesh.signed_volume() < 0 else mesh


def _welded(mesh: Mesh) -> Mesh:
    """Coincident vertices merged (STL stores each triangle's corners separately; shared
    vertices let Blender smooth-shade and let the closedness test see shared edges)."""
    verts, remap = np.unique(np.round(mesh.vertices, 6), axis=0, return_inverse=True)
    return Mesh(verts, remap.reshape(-1)[mesh.faces])


def _is_closed(mesh: Mesh) -> bool:
    """Every undirected edge used by exactly two faces."""
    f = mesh.faces
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return bool((counts == 2).all())


def find_meshes(folder) -> list[pathlib.Path]:
    folder = pathlib.Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"mesh folder {folder} does not exist")
    found = sorted(p for p in folder.iterdir() if p.suffix.lower() in MESH_SUFFIXES)
    if not found:
        raise FileNotFoundError(f"no {'/'.join(MESH_SUFFIXES)} files in {folder}")
    return found
