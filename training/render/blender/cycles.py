"""Cycles configuration and the rendering of one camera view.

The Blender camera reproduces the spec's pinhole camera exactly: focal length from fx, the
principal point through the lens shift (in units of the larger image side), and the OpenCV axes
(x right, y down, z forward) turned into Blender's (x right, y up, looking along -z).
"""
from __future__ import annotations

import pathlib

import bpy
import cv2
import mathutils
import numpy as np

from ..settings import RenderSettings
from .build import MM

_SENSOR_WIDTH_MM = 36.0  # arbitrary: only lens / sensor width matters


def configure(settings: RenderSettings, width: int, height: int) -> None:
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = settings.samples
    c.use_adaptive_sampling = False  # a fixed budget per pixel: predictable time per view
    c.use_denoising = False          # Debian's Blender 3.4 has no OpenImageDenoise
    c.max_bounces = settings.max_bounces
    c.diffuse_bounces = min(2, settings.max_bounces)
    c.glossy_bounces = min(2, settings.max_bounces)
    c.transmission_bounces = min(2, settings.max_bounces)
    c.transparent_max_bounces = 4
    c.volume_bounces = 0
    c.caustics_reflective = False
    c.caustics_refractive = False
    c.blur_glossy = 1.0              # fewer fireflies from glossy paths at low sample counts
    scene.render.threads_mode = "FIXED"
    scene.render.threads = settings.threads
    scene.render.use_persistent_data = True  # keep the BVH and textures between the views
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.view_settings.view_transform = "Standard"  # sRGB like a camera, not Filmic's curve
    scene.view_settings.look = "None"
    img = scene.render.image_settings
    img.file_format, img.color_mode, img.color_depth, img.compression = "PNG", "RGB", "8", 15


def _camera():
    scene = bpy.context.scene
    if scene.camera is None:
        data = bpy.data.cameras.new("camera")
        data.sensor_fit = "HORIZONTAL"
        data.sensor_width = _SENSOR_WIDTH_MM
        data.clip_start, data.clip_end = 0.01, 10.0
        obj = bpy.data.objects.new("camera", data)
        scene.collection.objects.link(obj)
        scene.camera = obj
    return scene.camera


def place_camera(K: np.ndarray, world_to_cam_mm: np.ndarray, width: int, height: int) -> None:
    """K at (width, height) pixels; world_to_cam in mm, OpenCV axes."""
    if abs(K[0, 0] - K[1, 1]) > 1e-6 * K[0, 0]:
        raise ValueError("Blender cameras have square pixels: fx must equal fy")
    cam = _camera()
    big = max(width, height)
    cam.data.lens = K[0, 0] * _SENSOR_WIDTH_MM / width
    cam.data.shift_x = (0.5 * width - K[0, 2]) / big
    cam.data.shift_y = (K[1, 2] - 0.5 * height) / big
    cam_to_world = np.linalg.inv(world_to_cam_mm)
    m = cam_to_world.copy()
    m[:3, :3] = cam_to_world[:3, :3] @ np.diag([1.0, -1.0, -1.0])
    m[:3, 3] *= MM
    cam.matrix_world = mathutils.Matrix(m.tolist())


def render(exposure_ev: float, cycles_seed: int, path: pathlib.Path) -> np.ndarray:
    """Render the current camera to `path` and return it as BGR uint8."""
    scene = bpy.context.scene
    scene.view_settings.exposure = exposure_ev
    scene.cycles.seed = cycles_seed
    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise RuntimeError(f"Cycles wrote no image to {path}")
    return bgr
