"""Render settings and the frame loop: per frame and view one multilayer EXR and one PNG."""

import sys
import time
from pathlib import Path

import bpy

from blendgen import conventions
from blendgen.atomic import atomic_write
from blendgen.blender import compat


def warn(message):
    print(f"blendgen: warning: {message}", file=sys.stderr)


def _use_gpu(scene):
    """Switch Cycles to the first available GPU backend; False when there is none."""
    prefs = bpy.context.preferences.addons["cycles"].preferences
    for backend in ("OPTIX", "CUDA", "HIP", "ONEAPI", "METAL"):
        try:
            prefs.compute_device_type = backend
        except TypeError:
            continue
        prefs.get_devices()
        gpus = [d for d in prefs.devices if d.type == backend]
        if gpus:
            for device in prefs.devices:
                device.use = device in gpus
            scene.cycles.device = "GPU"
            return True
    return False


def configure(scene, recipe):
    settings = recipe["render"]
    width, height = recipe["resolution"]
    render = scene.render
    render.engine = "CYCLES"
    render.resolution_x, render.resolution_y = width, height
    render.resolution_percentage = 100
    render.fps = round(recipe["fps"])  # integer fps for Blender's UI; timing uses the recipe's fps
    render.use_motion_blur = False  # the Vector pass is all zeros with motion blur on
    render.use_persistent_data = settings["persistent_data"]
    render.film_transparent = settings["film_transparent"]
    scene.frame_start, scene.frame_end = conventions.FRAME_START, recipe["frames"]
    cycles = scene.cycles
    cycles.samples = settings["samples"]
    cycles.seed = recipe["seed"]
    cycles.use_animated_seed = True
    cycles.use_denoising = settings["denoise"]
    cycles.device = "CPU"
    if settings["device"] == "gpu" and not _use_gpu(scene):
        warn("render.device is 'gpu' but no GPU is available; rendering on the CPU")
    scene.view_settings.view_transform = settings["view_transform"]
    scene.view_settings.look = "None"
    scene.view_settings.exposure = settings["exposure"]
    layer = scene.view_layers[0]
    layer.use_pass_z = layer.use_pass_vector = layer.use_pass_object_index = True


def _save(image, scene, path, use_format):
    use_format(scene.render.image_settings)
    with atomic_write(path) as temp:
        image.save_render(str(temp), scene=scene)


def render_frames(scene, views, render_dir, log=print):
    """Render every frame of every view into render_dir/<view>/frame_XXXX.{exr,png}."""
    folders = {view: Path(render_dir) / view for view in views}
    for folder in folders.values():
        folder.mkdir(parents=True, exist_ok=True)
    frames = range(scene.frame_start, scene.frame_end + 1)
    started = time.monotonic()
    for done, frame in enumerate(frames, start=1):
        tic = time.monotonic()
        scene.frame_set(frame)
        for view, camera in views.items():
            scene.camera = camera
            bpy.ops.render.render(write_still=False)
            result = bpy.data.images["Render Result"]
            stem = folders[view] / conventions.frame_name(frame)
            _save(result, scene, stem.with_suffix(".exr"), compat.use_multilayer_exr)
            _save(result, scene, stem.with_suffix(".png"), compat.use_png)
        per_frame = time.monotonic() - tic
        eta = (time.monotonic() - started) / done * (len(frames) - done)
        log(f"frame {done} of {len(frames)}  {per_frame:.2f} s/frame  ETA {eta:.0f} s")
    scene.camera = views["left"]
