"""Render scenes [start, end) of a set into OUT/<set>/ (run by Blender; the driver is
training/render/render_sets.py):

  blender -b --factory-startup --python training/render/blender/render_scenes.py -- \
      --out training/data/cache/render --set train --start 0 --end 10 [--samples 32 ...]

Per scene: build, settle, find antipodal grasps on the settled meshes, then per missing view:
render, post-process, depth and mask by BVH ray casting, label, write. Views already complete are
skipped, so a killed run resumes where it stopped.
"""
from __future__ import annotations

import argparse
import dataclasses
import pathlib
import sys
import tempfile
import time

REPO = pathlib.Path(__file__).resolve().parents[3]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402

from training.render import (antipodal, camera as C, labels, mesh_io, scene_spec,  # noqa: E402
                             sensor, settings as S, sets, writer)
from training.render.gripper import DEFAULT as GRIPPER  # noqa: E402
from training.render.mesh import box  # noqa: E402
from training.render.blender import build, cycles, settle  # noqa: E402
from training.render.blender.bvh import BVHCaster, BVHSceneCaster  # noqa: E402

OUT_W, OUT_H = 320, 240
GRASP_SAMPLES = 1500  # surface points per object: ~400-1300 candidate grasps after the tests


def _table_mesh():
    """The table slab, its top on z = 0."""
    sx, sy, sz = build.TABLE_SIZE_MM
    return box(sx, sy, sz).translated([0, 0, -sz / 2])


def _meta(spec, view, cam, settled, settings, timing, n_rects, set_name, index):
    n_cam = cam.rotation @ np.array([0.0, 0.0, 1.0])
    d_cam = -n_cam @ cam.world_to_cam[:3, 3]  # plane n.x + d = 0 in camera coordinates
    return dict(
        set=set_name, scene_index=index, view=view["index"], seed=spec["seed"],
        variant=spec["variant"], texture_split=spec["texture_split"],
        image_size=[OUT_W, OUT_H], depth_unit_mm=1.0, depth_invalid=0,
        K=np.round(cam.K, 6).tolist(), world_to_cam=np.round(cam.world_to_cam, 6).tolist(),
        table_plane_world=[0.0, 0.0, 1.0, 0.0],
        table_plane_camera=[*np.round(n_cam, 6).tolist(), round(float(d_cam), 4)],
        objects=[dict(id=o["id"], family=o["family"], dims=o["dims"], material=o["material"],
                      pose=np.round(settled[o["id"]], 5).tolist())
                 for o in spec["objects"] if o["id"] in settled],
        decals=spec["decals"], table=spec["table"], lights=spec["lights"],
        camera_effects=dict(exposure_ev=view["exposure_ev"], blur_sigma_px=view["blur_sigma_px"],
                            noise_sigma=view["noise_sigma"], K_sensor=view["K_sensor"]),
        render=dict(samples=settings.samples, max_bounces=settings.max_bounces,
                    supersample=settings.supersample, threads=settings.threads,
                    cycles_seed=view["cycles_seed"], seconds=timing),
        gripper=dataclasses.asdict(GRIPPER), selection=dataclasses.asdict(labels.SelectParams()),
        rectangles=n_rects,
    )


def render_scene(set_def, index, settings, root: pathlib.Path, mesh_paths, tmp: pathlib.Path):
    todo = [v for v in range(settings.views) if not writer.view_complete(root, index, v)]
    if not todo:
        return
    seed = set_def.seed(index)
    spec = scene_spec.sample_scene(seed, set_def.variant(index), set_def.families,
                                   set_def.texture_split, settings.views, mesh_paths)
    t0 = time.monotonic()
    build.clear_scene()
    table_mesh = _table_mesh()
    table = build.table_object(spec["table"], table_mesh)
    parts = {o["id"]: scene_spec.part_of(o) for o in spec["objects"]}
    objs = {o["id"]: (build.scene_object(o, parts[o["id"]]), parts[o["id"]])
            for o in spec["objects"]}
    decal_meshes = []
    for k, d in enumerate(spec["decals"]):
        pose = scene_spec.decal_pose(d)
        mesh = scene_spec.decal_part(d).mesh
        build.decal_object(k, d, mesh, pose)
        decal_meshes.append(mesh.transformed(pose))
    build.lights(spec["lights"])
    settled = settle.settle(table, objs, spec["settle_s"])
    t_settle = time.monotonic() - t0

    t0 = time.monotonic()
    world = {i: parts[i].mesh.transformed(p) for i, p in settled.items()}
    rng = np.random.default_rng([seed, 1])  # a stream of its own, apart from the spec's
    grasps = [(i, antipodal.antipodal_grasps(m, BVHCaster(m), GRIPPER, rng, GRASP_SAMPLES))
              for i, m in world.items()]
    scene_caster = BVHSceneCaster([table_mesh, *decal_meshes, *world.values()],
                                  [0] * (1 + len(decal_meshes)) + list(world))
    t_grasps = time.monotonic() - t0

    scale = 1.0 if settings.supersample else 0.5
    width, height = round(scene_spec.SENSOR_WIDTH * scale), round(scene_spec.SENSOR_HEIGHT * scale)
    cycles.configure(settings, width, height)
    for v in todo:
        view = spec["views"][v]
        sensor_cam = C.Camera(view["K_sensor"], view["world_to_cam"], scene_spec.SENSOR_WIDTH,
                              scene_spec.SENSOR_HEIGHT)
        render_cam = sensor_cam.scaled(scale)
        out_cam = sensor_cam.scaled(scene_spec.OUTPUT_SCALE)
        t0, c0 = time.monotonic(), time.process_time()
        cycles.place_camera(render_cam.K, render_cam.world_to_cam, width, height)
        raw = cycles.render(view["exposure_ev"], view["cycles_seed"], tmp / "frame.png")
        # CPU seconds (all threads) next to wall seconds: on a shared machine the CPU time is
        # what the render costs, the wall time what it took.
        t_render, c_render = time.monotonic() - t0, time.process_time() - c0
        t0 = time.monotonic()
        bgr = sensor.apply(raw, view["blur_sigma_px"] * scale, view["noise_sigma"], (OUT_W, OUT_H),
                           np.random.default_rng(view["cycles_seed"]))
        depth, label = C.depth_and_labels(out_cam, scene_caster)
        mask = np.maximum(label, 0)
        rects, ids = labels.view_rectangles(grasps, out_cam, depth, mask, 0.0, GRIPPER)
        t_label = time.monotonic() - t0
        timing = dict(settle=round(t_settle, 3), grasps=round(t_grasps, 3),
                      render=round(t_render, 3), render_cpu=round(c_render, 3),
                      label=round(t_label, 3))
        meta = _meta(spec, view, out_cam, settled, settings, timing, len(rects),
                     set_def.name, index)
        writer.write_view(root, index, v, bgr, depth, mask, rects, ids, meta)
        print(f"{set_def.name} scene {index} view {v}: {len(settled)} objects, {len(rects)} "
              f"rectangles, settle {t_settle:.1f} s, grasps {t_grasps:.1f} s, render {t_render:.1f} s "
              f"({c_render:.1f} s CPU), label {t_label:.1f} s", flush=True)


def main(argv):
    ap = argparse.ArgumentParser(prog="render_scenes.py")
    ap.add_argument("--out", type=pathlib.Path, required=True, help="root; the set goes in OUT/SET")
    ap.add_argument("--set", required=True, help=f"one of {', '.join(sets.SETS)} or custom")
    ap.add_argument("--start", type=int, required=True)
    ap.add_argument("--end", type=int, required=True)
    ap.add_argument("--meshes", type=pathlib.Path, help="folder of .obj/.ply/.stl in mm (custom)")
    S.add_arguments(ap)
    args = ap.parse_args(argv)
    settings = S.from_args(args)
    if args.set == "custom":
        if not args.meshes:
            ap.error("--set custom needs --meshes DIR")
        mesh_paths = [str(p.resolve()) for p in mesh_io.find_meshes(args.meshes)]
        for p in mesh_paths:
            mesh_io.load_mesh(p)  # fail now, naming the file, not mid-run
        set_def = sets.custom_set(args.end)
    else:
        mesh_paths = None
        set_def = sets.get(args.set)
    root = args.out / set_def.name
    with tempfile.TemporaryDirectory(prefix="edgegrasp-render-") as tmp:
        for index in range(args.start, args.end):
            render_scene(set_def, index, settings, root, mesh_paths, pathlib.Path(tmp))


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    try:
        main(argv)
    except Exception:
        import traceback
        traceback.print_exc()
        sys.exit(1)  # Blender would exit 0 after a failed --python script
