"""tilelight: a headless renderer of triangle meshes lit by the Phong reflection model, in
Vulkan compute shaders (or Vulkan's graphics pipeline, or on the CPU).

Scenes come from files (``load_scene``) or from numpy arrays (``Scene.add_mesh``); frames
come back as numpy arrays (``Renderer.render``). No display, EGL or OSMesa is needed: on a
machine without a GPU, Mesa's lavapipe runs the same Vulkan code on the CPU.

    import numpy as np, tilelight
    renderer = tilelight.Renderer()                       # compute backend, best device
    scene = tilelight.load_scene("examples/lecture.toml")
    gpu_scene = renderer.upload(scene)
    frame = renderer.render(gpu_scene, scene.camera, 800, 600, outputs=("color", "depth"))
    frame["color"].shape, frame["depth"].dtype            # (600, 800, 3), float32
"""

from ._errors import DeviceError, SceneError, TilelightError, UsageError
from ._native import (
    OUTPUTS,
    SHADER_COMPILER,
    Camera,
    Frames,
    GpuScene,
    Light,
    Material,
    Renderer,
    Scene,
    ambient_light,
    devices,
    directional_light,
    load_scene,
    point_light,
    read_cameras,
    spot_light,
    suite_scene,
)

__all__ = [
    "OUTPUTS",
    "SHADER_COMPILER",
    "Camera",
    "DeviceError",
    "Frames",
    "GpuScene",
    "Light",
    "Material",
    "Renderer",
    "Scene",
    "SceneError",
    "TilelightError",
    "UsageError",
    "ambient_light",
    "devices",
    "directional_light",
    "load_scene",
    "point_light",
    "read_cameras",
    "spot_light",
    "suite_scene",
]
