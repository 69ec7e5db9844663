"""Build a scene spec (scene_spec.py) in Blender: table, objects, decals, materials, lights.

Blender works in metres (its physics defaults assume them); the spec and the labels in mm.
"""
from __future__ import annotations

import math
import os

import bpy
import mathutils
import numpy as np

from .. import sources
from ..families import Part

MM = 0.001
TABLE_SIZE_MM = (2000.0, 2000.0, 30.0)  # larger than any view: no table edge is ever seen


def clear_scene() -> None:
    bpy.ops.wm.read_factory_settings(use_empty=True)


def _image(path: str):
    if not os.path.isfile(path):
        try:
            hint = f"apt-get install --no-install-recommends {sources.package_of(path)}"
        except ValueError:
            hint = "it is in no photo source of training/render/sources.py"
        raise FileNotFoundError(f"texture {path} does not exist: {hint}")
    return bpy.data.images.load(path, check_existing=True)


def mesh_object(name: str, mesh_mm, smooth: bool):
    """An object whose mesh data is `mesh_mm` scaled to metres, origin at the mesh origin."""
    me = bpy.data.meshes.new(name)
    me.from_pydata((mesh_mm.vertices * MM).tolist(), [], mesh_mm.faces.tolist())
    # Repairs only what Blender itself cannot draw; the labels and the depth/mask use the
    # numpy mesh, not this copy.
    me.validate()
    if smooth:
        me.polygons.foreach_set("use_smooth", [True] * len(me.polygons))
        me.use_auto_smooth = True  # smooth curved sides, keep the rims' and caps' edges sharp
        me.auto_smooth_angle = math.radians(35)
    obj = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def _nodes(mat):
    mat.use_nodes = True
    nt = mat.node_tree
    bsdf = nt.nodes["Principled BSDF"]
    return nt, bsdf


def _textured_color(nt, bsdf, base_color, texture, projection, scale, *, location=(0, 0, 0),
                    rotation_z=0.0, blend="MIX", fac=1.0, repeat=True):
    """Base colour mixed with an image projected from object coordinates (no UVs needed)."""
    coord = nt.nodes.new("ShaderNodeTexCoord")
    mapping = nt.nodes.new("ShaderNodeMapping")
    mapping.inputs["Scale"].default_value = scale
    mapping.inputs["Location"].default_value = location
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, rotation_z)
    tex = nt.nodes.new("ShaderNodeTexImage")
    tex.image = _image(texture)
    tex.projection = projection
    tex.projection_blend = 0.2  # soft seams where box projection changes face
    tex.extension = "REPEAT" if repeat else "EXTEND"
    mixer = nt.nodes.new("ShaderNodeMixRGB")
    mixer.blend_type = blend
    mixer.inputs["Fac"].default_value = fac
    mixer.inputs["Color1"].default_value = (*base_color, 1.0)
    nt.links.new(coord.outputs["Object"], mapping.inputs["Vector"])
    nt.links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
    nt.links.new(tex.outputs["Color"], mixer.inputs["Color2"])
    nt.links.new(mixer.outputs["Color"], bsdf.inputs["Base Color"])


def object_material(name: str, spec: dict):
    mat = bpy.data.materials.new(name)
    nt, bsdf = _nodes(mat)
    bsdf.inputs["Roughness"].default_value = spec["roughness"]
    bsdf.inputs["Metallic"].default_value = spec["metallic"]
    if spec["texture"]:
        s = 1.0 / (spec["texture_tile_mm"] * MM)
        _textured_color(nt, bsdf, spec["base_color"], spec["texture"], "BOX", (s, s, s),
                        fac=spec["texture_mix"])
    else:
        bsdf.inputs["Base Color"].default_value = (*spec["base_color"], 1.0)
    return mat


def _table_material(spec: dict):
    mat = bpy.data.materials.new("table")
    nt, bsdf = _nodes(mat)
    bsdf.inputs["Roughness"].default_value = spec["roughness"]
    s = 1.0 / (spec["tile_mm"] * MM)
    if spec["kind"] == "photo":
        # A light tint multiplies the photo, so one photo gives many table colours.
        _textured_color(nt, bsdf, [0.5 + 0.5 * c for c in spec["base_color"]], spec["texture"],
                        "FLAT", (s, s, s), rotation_z=spec["rotation"], blend="MULTIPLY")
    elif spec["kind"] == "wood":
        coord = nt.nodes.new("ShaderNodeTexCoord")
        mapping = nt.nodes.new("ShaderNodeMapping")
        mapping.inputs["Rotation"].default_value = (0.0, 0.0, spec["rotation"])
        mapping.inputs["Scale"].default_value = (s, 8 * s, s)
        wave = nt.nodes.new("ShaderNodeTexWave")
        wave.inputs["Distortion"].default_value = 6.0
        wave.inputs["Detail"].default_value = 4.0
        ramp = nt.nodes.new("ShaderNodeValToRGB")
        dark = [0.35 * c for c in spec["base_color"]]
        ramp.color_ramp.elements[0].color = (*dark, 1.0)
        ramp.color_ramp.elements[1].color = (*spec["base_color"], 1.0)
        nt.links.new(coord.outputs["Object"], mapping.inputs["Vector"])
        nt.links.new(mapping.outputs["Vector"], wave.inputs["Vector"])
        nt.links.new(wave.outputs["Fac"], ramp.inputs["Fac"])
        nt.links.new(ramp.outputs["Color"], bsdf.inputs["Base Color"])
    else:
        noise = nt.nodes.new("ShaderNodeTexNoise")
        noise.inputs["Scale"].default_value = 40.0
        mixer = nt.nodes.new("ShaderNodeMixRGB")
        mixer.blend_type = "MULTIPLY"
        mixer.inputs["Fac"].default_value = 0.25
        mixer.inputs["Color1"].default_value = (*spec["base_color"], 1.0)
        nt.links.new(noise.outputs["Color"], mixer.inputs["Color2"])
        nt.links.new(mixer.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def table_object(spec: dict, table_mesh_mm):
    obj = mesh_object("table", table_mesh_mm, smooth=False)
    obj.data.materials.append(_table_material(spec))
    return obj


def decal_object(index: int, spec: dict, mesh_mm, pose_mm: np.ndarray):
    """A printed sheet: the photo spans it once (object coordinates mapped to [0, 1])."""
    obj = mesh_object(f"decal{index}", mesh_mm, smooth=False)
    mat = bpy.data.materials.new(f"decal{index}")
    nt, bsdf = _nodes(mat)
    bsdf.inputs["Roughness"].default_value = 0.7
    sx, sy = spec["dims"]["x"] * MM, spec["dims"]["y"] * MM
    _textured_color(nt, bsdf, (1.0, 1.0, 1.0), spec["texture"], "FLAT", (1 / sx, 1 / sy, 1.0),
                    location=(0.5, 0.5, 0.0), repeat=False)
    obj.data.materials.append(mat)
    obj.matrix_world = to_blender_matrix(pose_mm)
    return obj


def scene_object(obj_spec: dict, part: Part):
    obj = mesh_object(f"obj{obj_spec['id']}", part.mesh, smooth=part.family not in ("box", "pack"))
    obj.data.materials.append(object_material(f"obj{obj_spec['id']}", obj_spec["material"]))
    obj.matrix_world = to_blender_matrix(np.asarray(obj_spec["drop_pose"]))
    obj.pass_index = obj_spec["id"]
    return obj


def to_blender_matrix(pose_mm: np.ndarray) -> mathutils.Matrix:
    m = np.array(pose_mm, dtype=np.float64)
    m[:3, 3] *= MM
    return mathutils.Matrix(m.tolist())


def from_blender_matrix(matrix) -> np.ndarray:
    m = np.array(matrix, dtype=np.float64)
    m[:3, 3] /= MM
    return m


def lights(spec: dict) -> None:
    world = bpy.data.worlds.new("world")
    bpy.context.scene.world = world
    world.use_nodes = True
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (*spec["world_color"], 1.0)
    bg.inputs["Strength"].default_value = spec["world_strength"]
    sun = spec["sun"]
    data = bpy.data.lights.new("sun", "SUN")
    data.energy = sun["strength"]
    data.angle = math.radians(sun["angle_deg"])
    data.color = sun["color"]
    obj = bpy.data.objects.new("sun", data)
    # A sun shines along its local -Z.
    obj.rotation_euler = mathutils.Vector(sun["direction"]).to_track_quat("-Z", "Y").to_euler()
    bpy.context.scene.collection.objects.link(obj)
    area = spec["area"]
    if area:
        data = bpy.data.lights.new("area", "AREA")
        data.energy = area["power_w"]
        data.size = area["size_mm"] * MM
        data.color = area["color"]
        obj = bpy.data.objects.new("area", data)
        obj.location = [c * MM for c in area["position"]]
        obj.rotation_euler = (-obj.location).to_track_quat("-Z", "Y").to_euler()
        bpy.context.scene.collection.objects.link(obj)
