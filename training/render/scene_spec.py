"""Everything random about a scene, drawn from its seed alone: objects, drop poses, materials,
table, decals, lights and the camera views. Plain numpy, so a scene is reproducible (and
testable) without Blender; the spec is JSON and goes into every view's meta.json.

Units: mm and radians; colours are linear RGB in [0, 1].
"""
from __future__ import annotations

import colorsys
import dataclasses
import math

import numpy as np

from . import camera as C
from . import families, mesh_io, sources
from .mesh import pose_matrix, rotation_matrix

# Intrinsics are drawn for a 640 x 480 sensor; images and labels are at half that, 320 x 240.
SENSOR_WIDTH, SENSOR_HEIGHT = 640, 480
OUTPUT_SCALE = 0.5

_UPRIGHT_PROB = 0.5  # real tables show standing cans and mugs more often than tumbling implies

# Material classes: (roughness range, metallic range, probability of a photo texture).
_MATERIALS = {
    "cardboard": ((0.55, 0.9), (0.0, 0.0), 0.85),
    "metal": ((0.12, 0.45), (0.6, 1.0), 0.5),
    "plastic": ((0.2, 0.6), (0.0, 0.0), 0.35),
    "ceramic": ((0.05, 0.3), (0.0, 0.0), 0.3),
    "fruit": ((0.35, 0.7), (0.0, 0.0), 0.0),
    "rubber": ((0.5, 0.9), (0.0, 0.0), 0.35),
}


@dataclasses.dataclass(frozen=True)
class Variant:
    """How many objects and decals, how widely they are dropped."""
    name: str
    objects: tuple[int, int]  # inclusive range
    decals: tuple[int, int]

    def spread_mm(self, n: int) -> float:
        return 15.0 if n == 1 else 110.0 + 10.0 * n


VARIANTS = {
    "single": Variant("single", (1, 1), (0, 2)),
    "clutter": Variant("clutter", (5, 12), (0, 3)),
}


def _u(rng, lo, hi) -> float:
    return float(rng.uniform(lo, hi))


def _srgb_to_linear(c):
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _colour(rng, hue=None, sat=(0.2, 0.95), val=(0.25, 0.95)) -> list:
    h = _u(rng, 0, 1) if hue is None else (hue + _u(rng, -0.04, 0.04)) % 1.0
    rgb = colorsys.hsv_to_rgb(h, _u(rng, *sat), _u(rng, *val))
    return [round(float(x), 4) for x in _srgb_to_linear(rgb)]


def _material(rng, cls: str, prints: list[str]) -> dict:
    (r0, r1), (m0, m1), p_tex = _MATERIALS[cls]
    textured = bool(rng.random() < p_tex)
    hue = _u(rng, 0.11, 0.2) if cls == "fruit" else None  # bananas: yellow to green-yellow
    return dict(
        cls=cls,
        base_color=_colour(rng, hue=hue, sat=(0.5, 0.9) if hue is not None else (0.2, 0.95)),
        roughness=round(_u(rng, r0, r1), 3),
        metallic=round(_u(rng, m0, m1), 3),
        texture=str(prints[rng.integers(len(prints))]) if textured else None,
        texture_tile_mm=round(_u(rng, 40, 200), 1),
        texture_mix=round(_u(rng, 0.6, 1.0), 3),
    )


def _random_rotation(rng) -> np.ndarray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


_USER_MESH_CLASSES = ("cardboard", "plastic", "ceramic", "metal", "rubber")


def part_of(obj: dict) -> families.Part:
    """The object's mesh and dimensions, rebuilt from its spec entry (a user mesh's material
    class is drawn from its seed; its dimensions are its bounding box)."""
    family = obj["family"]
    if family.startswith("mesh:"):
        mesh = mesh_io.load_mesh(obj["mesh_path"])
        lo, hi = mesh.bounds()
        cls = _USER_MESH_CLASSES[obj["seed"] % len(_USER_MESH_CLASSES)]
        dims = {k: round(float(v), 2) for k, v in zip("xyz", hi - lo)}
        return families.Part(family, mesh, dims, cls, False)
    return families.sample(family, np.random.default_rng(obj["seed"]))


def decal_part(decal: dict) -> families.Part:
    return families.make_decal(decal["dims"]["x"], decal["dims"]["y"])


def decal_pose(decal: dict) -> np.ndarray:
    """4x4 world pose (mm): lying on the table, 0.1 mm clear of it so the two never z-fight."""
    return pose_matrix(rotation_matrix([0.0, 0.0, 1.0], decal["yaw"]),
                       [decal["position"][0], decal["position"][1],
                        0.5 * families.DECAL_THICKNESS_MM + 0.1])


def _drop_poses(rng, radii: list[float], spread: float) -> list[np.ndarray]:
    """4x4 poses above the table (z = 0) that do not overlap: an object above others in its
    footprint starts above them."""
    placed, poses = [], []
    for r in radii:
        ang, rad = _u(rng, 0, 2 * math.pi), spread * math.sqrt(rng.random())
        xy = np.array([rad * math.cos(ang), rad * math.sin(ang)])
        z = r + 10.0 + _u(rng, 0, 60)
        for pxy, pz, pr in placed:
            if np.linalg.norm(xy - pxy) < r + pr:
                z = max(z, pz + pr + r + 5.0)
        placed.append((xy, z, r))
        if rng.random() < _UPRIGHT_PROB:
            rot = rotation_matrix([0.0, 0.0, 1.0], _u(rng, 0, 2 * math.pi))
        else:
            rot = _random_rotation(rng)
        poses.append(pose_matrix(rot, [xy[0], xy[1], z]))
    return poses


def _view(rng, index: int, seed: int) -> dict:
    """A camera 450-750 mm above the table looking down at the pile, tilted up to 30 deg."""
    height = _u(rng, 450, 750)
    tilt = math.radians(_u(rng, 0, 30))
    azimuth, roll = _u(rng, 0, 2 * math.pi), _u(rng, -math.pi, math.pi)
    target = np.array([rng.normal(0, 20), rng.normal(0, 20), 0.0])
    eye = target + height * np.array([math.tan(tilt) * math.cos(azimuth),
                                      math.tan(tilt) * math.sin(azimuth), 1.0])
    f = _u(rng, 540, 640)  # 640 x 480 RGB-D sensors: 53-61 deg horizontal field of view
    K = C.intrinsics(f, f, SENSOR_WIDTH / 2 + _u(rng, -8, 8), SENSOR_HEIGHT / 2 + _u(rng, -8, 8))
    return dict(
        index=index,
        K_sensor=np.round(K, 4).tolist(),
        world_to_cam=C.look_at(eye, target, roll).tolist(),
        exposure_ev=round(_u(rng, -0.7, 0.7), 3),
        blur_sigma_px=round(_u(rng, 0.3, 1.2), 3) if rng.random() < 0.5 else 0.0,
        noise_sigma=round(_u(rng, 0.5, 3.0), 3),  # 8-bit levels at 320 x 240
        cycles_seed=(seed * 31 + index) % (2 ** 31),
    )


def _table(rng, surfaces: list[str]) -> dict:
    kind = ["photo", "wood", "plain"][rng.choice(3, p=[0.6, 0.25, 0.15])]
    return dict(kind=kind,
                texture=str(surfaces[rng.integers(len(surfaces))]) if kind == "photo" else None,
                tile_mm=round(_u(rng, 150, 600), 1),
                rotation=round(_u(rng, 0, math.pi), 4),
                base_color=_colour(rng, sat=(0.05, 0.6), val=(0.3, 0.9)),
                roughness=round(_u(rng, 0.3, 0.9), 3))


def _lights(rng) -> dict:
    elev, az = math.radians(_u(rng, 35, 85)), _u(rng, 0, 2 * math.pi)
    warm = _u(rng, -0.08, 0.08)  # colour temperature tint
    tint = [round(1.0 + warm, 3), 1.0, round(1.0 - warm, 3)]
    lights = dict(
        world_color=_colour(rng, sat=(0.0, 0.15), val=(0.6, 1.0)),
        world_strength=round(_u(rng, 0.1, 0.6), 3),
        sun=dict(direction=[round(-math.cos(elev) * math.cos(az), 4),
                            round(-math.cos(elev) * math.sin(az), 4), round(-math.sin(elev), 4)],
                 strength=round(_u(rng, 1.0, 3.0), 3), angle_deg=round(_u(rng, 1, 25), 2),
                 color=tint),
        area=None)
    if rng.random() < 0.6:
        a = _u(rng, 0, 2 * math.pi)
        lights["area"] = dict(position=[round(_u(rng, 100, 600) * math.cos(a), 1),
                                        round(_u(rng, 100, 600) * math.sin(a), 1),
                                        round(_u(rng, 800, 1500), 1)],
                              size_mm=round(_u(rng, 300, 1000), 1),
                              power_w=round(_u(rng, 5, 30), 1), color=tint)
    return lights


def sample_scene(seed: int, variant: str, families_pool, texture_split: str, views: int,
                 mesh_paths=None) -> dict:
    """The full spec of scene `seed`. families_pool: family names to draw from (ignored when
    mesh_paths, user meshes, are given)."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown scene variant {variant!r} (known: {', '.join(VARIANTS)})")
    var = VARIANTS[variant]
    rng = np.random.default_rng(seed)
    prints = sources.resolve(texture_split, "prints")
    surfaces = sources.resolve(texture_split, "surfaces")
    n = int(rng.integers(var.objects[0], var.objects[1] + 1))
    objects, radii = [], []
    for k in range(n):
        obj = dict(id=k + 1, seed=int(rng.integers(2 ** 31)))
        if mesh_paths:
            path = str(mesh_paths[rng.integers(len(mesh_paths))])
            obj.update(family="mesh:" + path.rsplit("/", 1)[-1], mesh_path=path)
        else:
            obj["family"] = str(families_pool[rng.integers(len(families_pool))])
        part = part_of(obj)
        obj["material"] = _material(rng, part.material, prints)
        obj["dims"] = part.dims
        lo, hi = part.mesh.bounds()
        radii.append(0.5 * float(np.linalg.norm(hi - lo)))
        objects.append(obj)
    for obj, pose in zip(objects, _drop_poses(rng, radii, var.spread_mm(n))):
        obj["drop_pose"] = np.round(pose, 6).tolist()
    decals = []
    for _ in range(int(rng.integers(var.decals[0], var.decals[1] + 1))):
        d = families.sample_decal(rng)
        spread = var.spread_mm(n) + 60
        decals.append(dict(dims=d.dims, yaw=round(_u(rng, 0, math.pi), 4),
                           position=[round(_u(rng, -spread, spread), 1),
                                     round(_u(rng, -spread, spread), 1)],
                           texture=str(prints[rng.integers(len(prints))])))
    drop_top = max(o["drop_pose"][2][3] for o in objects)
    fall_s = math.sqrt(2 * drop_top / 9810.0)
    return dict(
        seed=int(seed), variant=variant, texture_split=texture_split,
        objects=objects, decals=decals, table=_table(rng, surfaces), lights=_lights(rng),
        settle_s=round(min(3.0, fall_s + 1.2), 3),
        # Drawn last: view k is the same whatever the number of views.
        views=[_view(rng, i, seed) for i in range(views)],
    )
