"""Render settings and the frame loop: per frame and view a multilayer EXR and a PNG.

Two view layers: ``beauty`` (the recipe's samples; Combined, the image) and ``data`` (one sample,
a trivial override material; Depth, Vector and Object Index). Cycles accumulates the Vector pass over
all samples and the pixel filter, so at an edge a many-sample Vector mixes the motions of both sides,
while Depth and Object Index come from the first sample alone; a one-sample layer gives all three
from the same ray, through the pixel centre (Cycles' first sample of a pixel goes there whatever the
pixel filter; tests/test_exact_ground_truth.py checks edges against the pixel-centre rule), so they
agree at every pixel. Both layers render in the same call and land in one EXR.

With ``ground_truth.supersample`` k > 1 the data layer is rendered again at k times the resolution
(``superres_XXXX.exr``): each sub-pixel's centre sampled once. For odd k its central sub-pixels are
the pixel centres, so the standard-resolution data layer is not rendered (see
``conventions.standard_data_rendered``).

With ``render.final.enabled`` each view's beauty layer is rendered once more with Cycles motion blur
into ``final_XXXX.png`` (image only): with motion blur on, the Vector pass is all zeros. With
``render.sensor.enabled`` that render is ``final_XXXX.exr`` instead, its Combined pass in linear light
(what the exporter's sensor model takes), with Cycles depth of field when ``render.sensor.defocus`` has an
f-number: the clean render and the data layer stay pinhole and sharp.
"""

import time
import warnings
from contextlib import contextmanager
from pathlib import Path

import bpy

from blendgen import conventions
from blendgen.atomic import WriteFailed, atomic_write
from blendgen.blender import compat
from blendgen.formats import integrity
from blendgen.errors import BlendgenWarning

BEAUTY, DATA = "beauty", "data"  # view layer names, also the layer prefixes of the EXR channels
DATA_MATERIAL = "blendgen_data"  # the data layer's override material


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
        warnings.warn("render.device is 'gpu' but no GPU is available; rendering on the CPU", BlendgenWarning)
    scene.view_settings.view_transform = settings["view_transform"]
    scene.view_settings.look = "None"
    scene.view_settings.exposure = settings["exposure"]
    render.motion_blur_shutter = settings["final"]["shutter"]
    render.motion_blur_position = "CENTER"  # the blur is centred on the frame time the labels are for
    for stamp in (p.identifier for p in render.bl_rna.properties if p.identifier.startswith("use_stamp")):
        setattr(render, stamp, False)  # no dates or timings in the files: same recipe, same bytes
    beauty = scene.view_layers[0]
    beauty.name = BEAUTY
    data = scene.view_layers.new(DATA)
    data.use_pass_z = data.use_pass_vector = data.use_pass_object_index = True
    data.samples = 1
    data.cycles.use_denoising = False
    data.material_override = _data_material()
    compat.keep_motion_vectors(beauty)
    cycles.use_layer_samples = "USE"


@contextmanager
def blender_writes(path):
    """Blender's own file writers fail with a bare OSError or RuntimeError (``Error: Success``); name the
    file instead, as a WriteFailed."""
    try:
        yield
    except (OSError, RuntimeError) as e:
        raise WriteFailed(f"{path}: Blender could not write it ({' '.join(str(e).split())}): is the disk full?") \
            from None


def _data_material():
    """Black emission: no light is sampled and nothing bounces, the data layer's shading costs ~nothing."""
    material = compat.node_material(DATA_MATERIAL)
    nodes = material.node_tree.nodes
    nodes.clear()
    emission = nodes.new("ShaderNodeEmission")
    emission.inputs["Strength"].default_value = 0.0
    material.node_tree.links.new(emission.outputs[0], nodes.new("ShaderNodeOutputMaterial").inputs["Surface"])
    return material


def _save(image, scene, path, use_format):
    use_format(scene.render.image_settings)
    with atomic_write(path) as temp:
        with blender_writes(path):
            image.save_render(str(temp), scene=scene)
        integrity.finish(temp, path)


def render_layers(scene, layers, scale=1, motion_blur=False):
    """Render the named view layers at ``scale`` times the resolution; returns the Render Result."""
    for layer in scene.view_layers:
        layer.use = layer.name in layers
    scene.render.resolution_percentage = 100 * scale
    scene.render.use_motion_blur = motion_blur
    bpy.ops.render.render(write_still=False)
    scene.render.use_motion_blur = False
    scene.render.resolution_percentage = 100
    return bpy.data.images["Render Result"]


@contextmanager
def _defocus(cameras, defocus):
    """Depth of field on ``cameras`` while the block runs, when ``defocus`` has an f-number."""
    if defocus is None or defocus["f_number"] is None:
        yield
        return
    for camera in cameras:
        dof = camera.data.dof
        dof.use_dof, dof.aperture_fstop, dof.focus_distance = True, defocus["f_number"], defocus["focus_distance"]
    try:
        yield
    finally:
        for camera in cameras:
            camera.data.dof.use_dof = False


def render_frames(scene, views, render_dir, frames, log=print, final=None, supersample=1, on_frame=None):
    """Render ``frames`` of every view into render_dir/<view>/: frame_XXXX.{exr,png}, with
    ``supersample`` > 1 superres_XXXX.exr, with ``final`` (the recipe's ``render`` block, its final pass
    enabled) the motion-blurred final_XXXX.png, or with its sensor final_XXXX.exr in linear light;
    ``on_frame(frame, seconds)`` is called after each frame."""
    sensor = final["sensor"] if final is not None and final["sensor"]["enabled"] else None
    final_format, final_suffix = (compat.use_rgb_exr, ".exr") if sensor else (compat.use_png, ".png")
    folders = {view: Path(render_dir) / view for view in views}
    for folder in folders.values():
        folder.mkdir(parents=True, exist_ok=True)
    layers = [BEAUTY, DATA] if conventions.standard_data_rendered(supersample) else [BEAUTY]
    started = time.monotonic()
    for done, frame in enumerate(frames, start=1):
        tic = time.monotonic()
        scene.frame_set(frame)
        for view, camera in views.items():
            scene.camera = camera
            result = render_layers(scene, layers)
            stem = folders[view] / conventions.frame_name(frame)
            _save(result, scene, stem.with_suffix(".exr"), compat.use_multilayer_exr)
            _save(result, scene, stem.with_suffix(".png"), compat.use_png)
            if supersample > 1:
                result = render_layers(scene, [DATA], scale=supersample)
                _save(result, scene, folders[view] / conventions.superres_name(frame), compat.use_multilayer_exr)
            if final is not None:
                with _defocus([camera], sensor and sensor["defocus"]):
                    result = render_layers(scene, [BEAUTY], motion_blur=True)
                _save(result, scene, folders[view] / conventions.final_name(frame, final_suffix), final_format)
        per_frame = time.monotonic() - tic
        eta = (time.monotonic() - started) / done * (len(frames) - done)
        log(f"frame {done} of {len(frames)}  {per_frame:.2f} s/frame  ETA {eta:.0f} s")
        if on_frame is not None:
            on_frame(frame, per_frame)
    scene.camera = views["left"]
