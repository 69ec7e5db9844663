"""User meshes: OBJ, binary/ASCII STL and PLY read back the same solid; bad files fail clearly."""
import struct

import numpy as np
import pytest

from training.render import mesh as M, mesh_io


def _write_obj(path, mesh):
    lines = [f"v {x} {y} {z}" for x, y, z in mesh.vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in mesh.faces]
    path.write_text("\n".join(lines) + "\n")


def _write_stl(path, mesh):
    tri = mesh.triangles.astype("<f4")
    body = b"".join(struct.pack("<3f", 0, 0, 0) + t.tobytes() + b"\0\0" for t in tri)
    path.write_bytes(b"\0" * 80 + struct.pack("<I", len(tri)) + body)


def _write_ply(path, mesh):
    head = (f"ply\nformat ascii 1.0\nelement vertex {len(mesh.vertices)}\nproperty float x\n"
            f"property float y\nproperty float z\nelement face {len(mesh.faces)}\n"
            "property list uchar int vertex_indices\nend_header\n")
    body = "".join(f"{x} {y} {z}\n" for x, y, z in mesh.vertices)
    body += "".join(f"3 {a} {b} {c}\n" for a, b, c in mesh.faces)
    path.write_text(head + body)


def _write_ply_binary(path, mesh):
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(mesh.vertices)}\n"
            "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
            f"element face {len(mesh.faces)}\nproperty list uchar uint vertex_indices\n"
            "end_header\n").encode()
    verts = b"".join(struct.pack("<3fB", *v, 7) for v in mesh.vertices)
    faces = b"".join(struct.pack("<B3I", 3, *f) for f in mesh.faces)
    path.write_bytes(head + verts + faces)


@pytest.mark.parametrize("writer,suffix", [(_write_obj, ".obj"), (_write_stl, ".stl"),
                                           (_write_ply, ".ply"), (_write_ply_binary, ".ply")])
def test_mesh_io_reads_a_cylinder_in_every_format(tmp_path, writer, suffix):
    cyl = M.cylinder(20, 50, 24)
    writer(tmp_path / f"c{suffix}", cyl)
    back = mesh_io.load_mesh(tmp_path / f"c{suffix}")
    assert back.signed_volume() == pytest.approx(cyl.signed_volume(), rel=1e-5)
    lo, hi = back.bounds()
    np.testing.assert_allclose(lo, [-20, -20, -25], atol=0.2)  # centred on its bounds


def test_mesh_io_turns_an_inside_out_mesh_outward(tmp_path):
    _write_obj(tmp_path / "inv.obj", M.flipped(M.box(10, 20, 30)))
    assert mesh_io.load_mesh(tmp_path / "inv.obj").signed_volume() == pytest.approx(6000)


def test_mesh_io_rejects_open_and_broken_files(tmp_path):
    box = M.box(10, 20, 30)
    _write_obj(tmp_path / "open.obj", M.Mesh(box.vertices, box.faces[:-1]))
    with pytest.raises(ValueError, match="not closed"):
        mesh_io.load_mesh(tmp_path / "open.obj")
    (tmp_path / "bad.obj").write_text("v 0 0 0\nf 1 2 3\n")
    with pytest.raises(ValueError, match="out of range"):
        mesh_io.load_mesh(tmp_path / "bad.obj")
    (tmp_path / "x.glb").write_text("")
    with pytest.raises(ValueError, match="unsupported"):
        mesh_io.load_mesh(tmp_path / "x.glb")
    with pytest.raises(FileNotFoundError):
        mesh_io.find_meshes(tmp_path / "none")
