"""Render settings and the frame loop: per frame and view one multilayer EXR and one PNG.

With ``render.final.enabled`` each view is rendered a second time with Cycles motion blur into
``final_XXXX.png`` (image only). The clean render stays unblurred: with motion blur on, the Vector
pass is all zeros, so flow, depth and masks always come from the clean EXR.
"""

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


def device_name(scene):
    """'CPU', or the GPU backend Cycles renders with (e.g. 'GPU (CUDA)')."""
    if scene.cycles.device == "CPU":
        return "CPU"
    return f"GPU ({bpy.context.preferences.addons['cycles'].preferences.compute_device_type})"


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
    render.motion_blur_shutter = settings["final"]["shutter"]
    render.motion_blur_position = "CENTER"  # the blur is centred on the frame time the labels are for
    layer = scene.view_layers[0]
    layer.use_pass_z = layer.use_pass_vector = layer.use_pass_object_index = True


def _save(image, scene, path, use_format):
    use_format(scene.render.image_settings)
    with atomic_write(path) as temp:
        image.save_render(str(temp), scene=scene)


def _render(scene, motion_blur):
    scene.render.use_motion_blur = motion_blur
    bpy.ops.render.render(write_still=False)
    scene.render.use_motion_blur = False
    return bpy.data.images["Render Result"]


def render_frames(scene, views, render_dir, log=print, final=False):
    """Render every frame of every view into render_dir/<view>/frame_XXXX.{exr,png} (and, with
    ``final``, the motion-blurred render_dir/<view>/final_XXXX.png)."""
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
            result = _render(scene, motion_blur=False)
            stem = folders[view] / conventions.frame_name(frame)
            _save(result, scene, stem.with_suffix(".exr"), compat.use_multilayer_exr)
            _save(result, scene, stem.with_suffix(".png"), compat.use_png)
            if final:
                result = _render(scene, motion_blur=True)
                _save(result, scene, folders[view] / conventions.final_name(frame), compat.use_png)
        per_frame = time.monotonic() - tic
        eta = (time.monotonic() - started) / done * (len(frames) - done)
        log(f"frame {done} of {len(frames)}  {per_frame:.2f} s/frame  ETA {eta:.0f} s")
    scene.camera = views["left"]
