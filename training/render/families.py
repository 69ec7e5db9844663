"""Procedural object families at real sizes (mm), each a builder with explicit dimensions and a
sampler that draws those dimensions.

Dimensions are drawn so that most objects have at least one span the 85 mm gripper can close on
(contact + 2 x 5 mm clearance); some (wide bowls, big tape rolls) only offer their walls.
Two families never appear in training: they test generalisation to unseen shapes.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from . import mesh as M

_SEGMENTS = 40  # lathe segments: 9 deg, a 0.3 % radius error, smooth under smooth shading


@dataclasses.dataclass
class Part:
    family: str
    mesh: M.Mesh    # object frame, mm, centred on its bounding box
    dims: dict      # the drawn dimensions, mm (written to meta.json)
    material: str   # material class: cardboard, metal, plastic, ceramic, fruit, rubber, paper
    convex: bool    # a convex hull is an exact collision shape (faster, stabler settling); a
                    # bottle's neck or a screwdriver's shaft would rest on an invisible hull


def _centred(mesh: M.Mesh) -> M.Mesh:
    lo, hi = mesh.bounds()
    return mesh.translated(-(lo + hi) / 2)


def _round(d: dict) -> dict:
    return {k: round(float(v), 2) for k, v in d.items()}


def make_box(sx, sy, sz, family="box", material="cardboard") -> Part:
    return Part(family, M.box(sx, sy, sz), _round(dict(x=sx, y=sy, z=sz)), material, True)


def make_can(radius, height, bevel=3.0) -> Part:
    prof = [(0, 0), (radius - bevel, 0), (radius, bevel), (radius, height - bevel),
            (radius - bevel, height), (0, height)]
    return Part("can", _centred(M.lathe(prof, _SEGMENTS)),
                _round(dict(radius=radius, height=height)), "metal", True)


def make_bottle(radius, height, neck_radius, neck_height) -> Part:
    shoulder = height - neck_height - 1.2 * (radius - neck_radius)
    cap = neck_radius + 1.5
    prof = [(0, 0), (radius - 4, 0), (radius, 4), (radius, shoulder),
            (0.5 * (radius + neck_radius), shoulder + 0.7 * (radius - neck_radius)),
            (neck_radius, height - neck_height), (neck_radius, height - 14),
            (cap, height - 14), (cap, height), (0, height)]
    return Part("bottle", _centred(M.lathe(prof, _SEGMENTS)),
                _round(dict(radius=radius, height=height, neck_radius=neck_radius,
                            neck_height=neck_height)), "plastic", False)


def make_mug(radius, height, wall, handle_tube, handle_reach) -> Part:
    """Hollow cylinder with a C-shaped handle of circular section `handle_tube` (radius) on +x."""
    bottom = wall + 2.0
    body = M.lathe([(0, 0), (radius, 0), (radius, height), (radius - wall, height),
                    (radius - wall, bottom), (0, bottom)], _SEGMENTS)
    # The handle's ends stop inside the wall, so its end caps are buried (no gap shows).
    z0, z1 = 0.22 * height, 0.82 * height
    t = np.linspace(0.0, np.pi, 17)
    root = radius - 0.5 * wall
    reach = radius + handle_reach - root
    path = np.stack([root + reach * np.sin(t), np.zeros_like(t),
                     0.5 * (z0 + z1) - 0.5 * (z1 - z0) * np.cos(t)], axis=1)
    handle = M.sweep(path, handle_tube, segments=16)
    return Part("mug", _centred(M.merge([body, handle])),
                _round(dict(radius=radius, height=height, wall=wall,
                            handle_section=2 * handle_tube, handle_reach=handle_reach)),
                "ceramic", False)


def make_bowl(radius, height, wall) -> Part:
    """Rounded bowl: an outer quarter-ellipse from a foot ring to the rim, the inside offset."""
    foot = 0.45 * radius
    theta = np.linspace(0.0, np.pi / 2, 9)
    outer = [(foot + (radius - foot) * np.sin(a), height * (1 - np.cos(a))) for a in theta]
    inner = [(max(0.0, foot + (radius - wall - foot) * np.sin(a)),
              wall + (height - wall) * (1 - np.cos(a))) for a in theta[::-1]]
    prof = [(0, 0)] + outer + inner + [(0, wall)]
    return Part("bowl", _centred(M.lathe(prof, _SEGMENTS)),
                _round(dict(radius=radius, height=height, wall=wall)), "ceramic", False)


def make_tape(inner_radius, thickness, width) -> Part:
    r0, r1 = inner_radius, inner_radius + thickness
    ring = M.lathe([(r0, 0), (r1, 0), (r1, width), (r0, width)], _SEGMENTS, closed_loop=True)
    return Part("tape", _centred(ring),
                _round(dict(inner_radius=r0, thickness=thickness, width=width)), "plastic", False)


def make_banana(arc_radius, arc_degrees, thickness) -> Part:
    """A tapered tube along a circular arc, a little flattened."""
    t = np.linspace(-0.5, 0.5, 15) * np.radians(arc_degrees)
    path = np.stack([arc_radius * np.sin(t), arc_radius * (1 - np.cos(t)), np.zeros_like(t)], 1)
    taper = np.sqrt(np.clip(np.cos(t * np.pi / np.radians(arc_degrees)), 0.0, 1.0))
    radii = 0.5 * thickness * np.clip(taper, 0.25, 1.0)
    return Part("banana", _centred(M.sweep(path, radii, segments=14, squash=0.85)),
                _round(dict(arc_radius=arc_radius, arc_degrees=arc_degrees, thickness=thickness)),
                "fruit", False)


def make_ball(radius) -> Part:
    return Part("ball", M.sphere(radius, rings=14, segments=28), _round(dict(radius=radius)),
                "rubber", True)


def make_marker(radius, length) -> Part:
    tip = 0.12 * length
    prof = [(0, 0), (radius + 0.8, 0), (radius + 0.8, 0.3 * length), (radius, 0.3 * length),
            (radius, length - tip), (0.35 * radius, length - 2), (0, length)]
    return Part("marker", _centred(M.lathe(prof, 24)),
                _round(dict(radius=radius, length=length)), "plastic", True)


def _handle_path(length: float) -> np.ndarray:
    x = np.linspace(0.0, length, 8)
    return np.stack([x, np.zeros_like(x), np.zeros_like(x)], 1)


def make_spoon(handle_length, handle_width, head_length, head_width) -> Part:
    """A flat handle and an ellipsoidal head (thin parts: only the handle's width is pinchable)."""
    handle = M.sweep(_handle_path(handle_length), 0.5 * handle_width, segments=12, squash=0.45)
    head = M.sphere(1.0, rings=10, segments=20)
    head = M.Mesh(head.vertices * [0.5 * head_length, 0.5 * head_width, 4.0], head.faces)
    head = head.translated([handle_length + 0.45 * head_length, 0, 0])
    return Part("spoon", _centred(M.merge([handle, head])),
                _round(dict(handle_length=handle_length, handle_width=handle_width,
                            head_length=head_length, head_width=head_width)), "metal", False)


def make_spatula(handle_length, handle_width, blade_length, blade_width) -> Part:
    handle = M.sweep(_handle_path(handle_length), 0.5 * handle_width, segments=12, squash=0.7)
    blade = M.box(blade_length, blade_width, 2.5).translated(
        [handle_length + 0.5 * blade_length - 4.0, 0, 0])
    return Part("spatula", _centred(M.merge([handle, blade])),
                _round(dict(handle_length=handle_length, handle_width=handle_width,
                            blade_length=blade_length, blade_width=blade_width)), "plastic", False)


def make_screwdriver(handle_radius, handle_length, shaft_radius, shaft_length) -> Part:
    prof = [(0, 0), (handle_radius - 2, 0), (handle_radius, 3), (handle_radius, handle_length - 6),
            (0.6 * handle_radius, handle_length), (shaft_radius, handle_length),
            (shaft_radius, handle_length + shaft_length - 4), (0.4 * shaft_radius,
                                                               handle_length + shaft_length),
            (0, handle_length + shaft_length)]
    return Part("screwdriver", _centred(M.lathe(prof, 20)),
                _round(dict(handle_radius=handle_radius, handle_length=handle_length,
                            shaft_radius=shaft_radius, shaft_length=shaft_length)),
                "plastic", False)


DECAL_THICKNESS_MM = 0.3


def make_decal(sx, sy) -> Part:
    """A printed sheet lying on the table: texture, not an object (no grasps, mask id 0)."""
    return Part("decal", M.box(sx, sy, DECAL_THICKNESS_MM), _round(dict(x=sx, y=sy)), "paper", True)


def _u(rng, lo, hi):
    return float(rng.uniform(lo, hi))


SAMPLERS = {
    "box": lambda r: make_box(_u(r, 30, 70), _u(r, 40, 150), _u(r, 25, 110)),
    "pack": lambda r: make_box(_u(r, 45, 80), _u(r, 80, 170), _u(r, 12, 35), family="pack"),
    "can": lambda r: make_can(_u(r, 24, 37), _u(r, 60, 130)),
    "bottle": lambda r: make_bottle(_u(r, 25, 36), _u(r, 150, 240), _u(r, 9, 14), _u(r, 20, 40)),
    "mug": lambda r: make_mug(_u(r, 36, 46), _u(r, 80, 105), _u(r, 5, 7), _u(r, 5, 7),
                              _u(r, 22, 32)),
    "bowl": lambda r: make_bowl(_u(r, 55, 85), _u(r, 40, 70), _u(r, 5, 7)),
    "tape": lambda r: make_tape(_u(r, 12, 38), _u(r, 6, 18), _u(r, 12, 48)),
    "banana": lambda r: make_banana(_u(r, 100, 160), _u(r, 55, 85), _u(r, 30, 38)),
    "ball": lambda r: make_ball(_u(r, 20, 36)),
    "marker": lambda r: make_marker(_u(r, 7, 10), _u(r, 110, 145)),
    "spoon": lambda r: make_spoon(_u(r, 100, 140), _u(r, 10, 14), _u(r, 40, 55), _u(r, 28, 38)),
    "spatula": lambda r: make_spatula(_u(r, 120, 180), _u(r, 14, 22), _u(r, 60, 85),
                                      _u(r, 50, 75)),
    "screwdriver": lambda r: make_screwdriver(_u(r, 11, 16), _u(r, 80, 110), _u(r, 3, 4.5),
                                              _u(r, 60, 120)),
}

# Held out of training entirely: a ring (grasped by its wall) and a handle with a thin blade.
LEAVE_OUT_FAMILIES = ("tape", "spatula")
TRAIN_FAMILIES = tuple(f for f in SAMPLERS if f not in LEAVE_OUT_FAMILIES)


def sample(family: str, rng: np.random.Generator) -> Part:
    try:
        sampler = SAMPLERS[family]
    except KeyError:
        raise ValueError(f"unknown object family {family!r} (known: {', '.join(SAMPLERS)})")
    return sampler(rng)


def sample_decal(rng: np.random.Generator) -> Part:
    return make_decal(_u(rng, 40, 150), _u(rng, 40, 150))
