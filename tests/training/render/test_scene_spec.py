"""Scene specs: one seed gives one scene; sets use disjoint seeds and their own families."""
import json

import numpy as np

from training.render import families, scene_spec, sets, sources


def test_scene_spec_same_seed_same_scene_and_json():
    a = scene_spec.sample_scene(7, "clutter", families.TRAIN_FAMILIES, "train", 4)
    b = scene_spec.sample_scene(7, "clutter", families.TRAIN_FAMILIES, "train", 4)
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
    c = scene_spec.sample_scene(8, "clutter", families.TRAIN_FAMILIES, "train", 4)
    assert json.dumps(a) != json.dumps(c)
    assert 5 <= len(a["objects"]) <= 12 and len(a["views"]) == 4


def test_scene_spec_objects_rebuild_identically_from_their_entries():
    spec = scene_spec.sample_scene(11, "clutter", families.TRAIN_FAMILIES, "train", 1)
    for obj in spec["objects"]:
        m1, m2 = scene_spec.part_of(obj).mesh, scene_spec.part_of(obj).mesh
        np.testing.assert_array_equal(m1.vertices, m2.vertices)
        assert scene_spec.part_of(obj).dims == obj["dims"]


def test_scene_spec_views_look_down_within_30_degrees_from_450_to_750_mm():
    spec = scene_spec.sample_scene(3, "single", families.TRAIN_FAMILIES, "train", 16)
    for v in spec["views"]:
        w2c = np.asarray(v["world_to_cam"])
        eye = -w2c[:3, :3].T @ w2c[:3, 3]
        forward = w2c[2, :3]
        assert 450 <= eye[2] <= 750
        assert np.degrees(np.arccos(-forward[2])) <= 30.5


def test_sets_have_disjoint_seeds_and_leave_out_uses_only_held_out_sources():
    ranges = sorted((s.seed(0), s.seed(0) + 10 ** 6) for s in sets.SETS.values())
    assert all(a[1] <= b[0] for a, b in zip(ranges, ranges[1:]))
    held = set(families.LEAVE_OUT_FAMILIES)
    for s in sets.SETS.values():
        if s.name == "leave_out":
            assert set(s.families) == held and s.texture_split == "leave_out"
        else:
            assert not held & set(s.families) and s.texture_split == "train"
    leave = sets.get("leave_out")
    spec = scene_spec.sample_scene(leave.seed(5), leave.variant(5), leave.families,
                                   leave.texture_split, 2)
    textures = [o["material"]["texture"] for o in spec["objects"]] + [spec["table"]["texture"]]
    textures += [d["texture"] for d in spec["decals"]]
    assert {sources.package_of(t) for t in textures if t} <= set(sources.SPLIT["leave_out"])
    assert {o["family"] for o in spec["objects"]} <= held
