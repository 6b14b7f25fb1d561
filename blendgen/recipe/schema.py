"""The recipe schema, in one place: every key, its type, range, default and meaning.

The README's "Recipe reference" documents the same keys. The ``finish_*`` hooks resolve what
depends on several keys (camera presets and fov/focal length, trajectory files and offsets,
built-in vs library drone models, stereo-only outputs).
"""

from __future__ import annotations

import math

from .validate import Bool, File, Int, List, Map, Num, Str, Vec

NAME = r"[A-Za-z0-9_-]+"
DEFAULT_RESOLUTION = [320, 240]
DEFAULT_FOV = 60.0          # horizontal, degrees, when neither focal_length, fov nor a preset
DEFAULT_SENSOR_WIDTH = 36.0  # mm

# Camera presets resolve into explicit values; keys given in the recipe win.
CAMERA_PRESETS = {
    # ZED stereo camera: f = 2.94 / 5.376 * 1280 = 700 px at 1280 px wide, 12 cm baseline.
    "zed": {"sensor_width": 5.376, "focal_length": 2.94, "baseline": 0.12},
    # Parrot AR.Drone front camera: 92 deg horizontal fov, mono, 1280x720.
    "ardrone_front": {"fov": 92.0, "baseline": None, "resolution": [1280, 720]},
}
DRONE_MODELS = ["micro_quad", "large_quad"]
OUTPUTS = ["flow", "backward_flow", "depth", "radial_depth", "disparity", "stereo_matching",
           "masks", "coco", "yolo", "mot", "visdrone", "localisation"]
STEREO_OUTPUTS = ["disparity", "stereo_matching"]  # default true for stereo, false for mono

XYZ = Vec(Num(), 3)
RGB = Vec(Num(0, 1), 3)
POINTS = List(XYZ, min_len=2, what="[x, y, z] points")


def _check_points(points, path, ctx):
    for i in range(1, len(points)):
        if points[i] == points[i - 1]:
            raise ctx.expected(path + (i,), "a point different from the previous one", points[i])
    return points


def finish_trajectory(out, given, path, ctx):
    _check_points(out["points"], path + ("points",), ctx)
    return out


# A trajectory file: `points:` (required) and optionally `smooth:`.
TRAJECTORY = Map({
    "points": POINTS.replace(required=True, doc="[x, y, z] points in metres"),
    "smooth": Bool(doc="smooth curve through the points (true) or polyline (false)"),
}, finish=finish_trajectory, what="a mapping with 'points:' (a trajectory file)")


def finish_flight(out, given, path, ctx):
    smooth = out["smooth"]
    if out["path"] is not None:
        traj = ctx.load_document(out["path"], TRAJECTORY, via=path + ("path",))
        points = traj["points"]
        if "smooth" not in given and traj["smooth"] is not None:
            smooth = traj["smooth"]
    else:
        points = _check_points(out["points"], path + ("points",), ctx)
    dx, dy, dz = out["offset"]
    return {
        "points": [[round(x + dx, 9), round(y + dy, 9), round(z + dz, 9)] for x, y, z in points],
        "smooth": smooth,
        "speed": out["speed"],
        "start": out["start"],
        "end": None if out["speed"] is not None else out["end"],
        "easing": out["easing"],
    }


FLIGHT = Map({
    "path": File(suffixes=(".yaml", ".yml"), doc="trajectory file (points:, optional smooth:)"),
    "points": POINTS.replace(doc="inline [x, y, z] points in metres"),
    "smooth": Bool(default=True, doc="smooth curve through the points, else a polyline"),
    "offset": Vec(Num(), 3, default=[0.0, 0.0, 0.0], doc="added to every point, metres"),
    "speed": Num(0, lo_open=True, doc="constant speed along the path (m/s) from `start`"),
    "start": Num(0, 1, default=0.0, doc="path fraction at the first frame"),
    "end": Num(0, 1, default=1.0, doc="path fraction at the last frame (< start: backwards)"),
    "easing": Str(choices=["linear", "ease_in_out"], default="linear"),
}, exclusive=[("path", "points"), ("speed", "end")], one_of=[("path", "points")],
    finish=finish_flight, what="a flight mapping (path: or points:, ...)")


def finish_camera(out, given, path, ctx):
    preset = CAMERA_PRESETS.get(out["preset"], {})
    sensor = out["sensor_width"] if "sensor_width" in given else preset.get("sensor_width", DEFAULT_SENSOR_WIDTH)
    focal = fov = None
    if "focal_length" in given:
        focal = out["focal_length"]
    elif "fov" in given:
        fov = out["fov"]
    elif "focal_length" in preset:
        focal = preset["focal_length"]
    else:
        fov = preset.get("fov", DEFAULT_FOV)
    if focal is None:
        focal = sensor / 2.0 / math.tan(math.radians(fov) / 2.0)
    else:
        fov = math.degrees(2.0 * math.atan(sensor / 2.0 / focal))
        if not 1.0 <= fov <= 179.0:
            raise ctx.expected(path + ("focal_length",),
                               f"a focal length giving a horizontal fov in [1, 179] deg with "
                               f"sensor_width {sensor:g} mm (this gives {fov:.2f} deg)", focal)
    near, far = out["clip"]
    if not near < far:
        raise ctx.expected(path + ("clip",), "[near, far] with near < far", out["clip"])
    flight = out["flight"]
    return {
        "preset": out["preset"],
        "focal_length": focal,
        "sensor_width": sensor,
        "fov": fov,
        "baseline": out["baseline"] if "baseline" in given else preset.get("baseline"),
        "clip": out["clip"],
        "position": None if flight is not None else out["position"],
        "look_at": None if "rotation" in given or (flight is not None and "look_at" not in given)
        else out["look_at"],
        "rotation": out["rotation"],
        "flight": flight,
    }


CAMERA = Map({
    "preset": Str(choices=list(CAMERA_PRESETS), nullable=True, doc="zed | ardrone_front | null"),
    "focal_length": Num(0, lo_open=True, doc="mm; exclusive with fov"),
    "sensor_width": Num(0, lo_open=True, doc="mm; default 36 (or the preset's)"),
    "fov": Num(1, 179, doc="horizontal field of view, degrees; exclusive with focal_length"),
    "baseline": Num(0, lo_open=True, nullable=True, doc="stereo baseline, m; null = mono"),
    "clip": Vec(Num(0, lo_open=True), 2, default=[0.05, 1000.0], doc="[near, far], m"),
    "position": XYZ.replace(default=[0.0, -8.0, 1.5], doc="[x, y, z], m"),
    "look_at": XYZ.replace(default=[0.0, 0.0, 1.5], doc="[x, y, z] target; exclusive with rotation"),
    "rotation": XYZ.replace(doc="Blender Euler XYZ, degrees; exclusive with look_at (with flight: a fixed orientation)"),
    "flight": FLIGHT.replace(doc="the camera flies this path, looking along it unless look_at"),
}, exclusive=[("focal_length", "fov"), ("look_at", "rotation"), ("position", "flight")],
    finish=finish_camera, default={})


def finish_drone(out, given, path, ctx):
    if out["library"] is not None:
        out["model"] = None
    return out


DRONE = Map({
    "name": Str(pattern=NAME, required=True, doc="unique in the recipe"),
    "model": Str(choices=DRONE_MODELS, default="micro_quad", doc="built-in model; exclusive with library"),
    "library": File(suffixes=(".blend",), doc="a user .blend file; requires collection"),
    "collection": Str(pattern=r"(?s).+", what="a collection name", doc="collection inside library"),
    "color": RGB.replace(default=[0.8, 0.1, 0.1], doc="[r, g, b] 0..1, built-in models"),
    "rpm": Num(0, default=9000, doc="propeller speed"),
    "flight": FLIGHT.replace(required=True),
}, exclusive=[("model", "library")], requires={"library": "collection", "collection": "library"},
    finish=finish_drone, what="a drone mapping (name:, flight:, ...)")

# A static object placed in any scene: an occluder, a calibration target, a backdrop.
SCENE_OBJECT = Map({
    "shape": Str(choices=["box", "plane"], required=True, doc="unit box or plane (local XY), scaled by size"),
    "size": XYZ.replace(required=True, doc="[x, y, z] m (a plane uses x and y)"),
    "position": XYZ.replace(required=True, doc="[x, y, z] of the centre, m"),
    "rotation": XYZ.replace(default=[0.0, 0.0, 0.0], doc="Blender Euler XYZ, degrees"),
    "color": RGB.replace(default=[0.6, 0.6, 0.6]),
    "texture": Str(choices=["noise", "none"], default="noise", doc="aperiodic noise or a plain colour"),
    "texture_scale": Num(0, lo_open=True, default=4.0, doc="noise features per metre"),
}, what="an object mapping (shape:, size:, position:, ...)")

SCENE = Map({
    "kind": Str(choices=["field", "empty"], default="field", doc="built-in scene"),
    "objects": List(SCENE_OBJECT, default=[], what="objects", doc="static boxes and planes"),
    "ground_size": Num(0, lo_open=True, default=200.0, doc="m"),
    "sun_elevation": Num(-90, 90, default=40.0, doc="deg"),
    "sun_azimuth": Num(0, 360, default=135.0, doc="deg"),
    "sun_strength": Num(0, default=3.0),
    "sky_strength": Num(0, default=1.0),
    "ground_color": RGB.replace(default=[0.18, 0.22, 0.12]),
}, default={})

RENDER = Map({
    "engine": Str(choices=["cycles"], default="cycles", doc="fixed"),
    "samples": Int(1, 100000, default=16),
    "device": Str(choices=["cpu", "gpu"], default="cpu"),
    "denoise": Bool(default=False),
    "persistent_data": Bool(default=True),
    "view_transform": Str(choices=["Standard", "AgX", "Filmic"], default="Standard"),
    "exposure": Num(-10, 10, default=0.0),
    "film_transparent": Bool(default=False),
}, default={})


def finish_recipe(out, given, path, ctx):
    camera = out["camera"]
    if out["resolution"] is None:
        preset = CAMERA_PRESETS.get(camera["preset"], {})
        out["resolution"] = list(preset.get("resolution", DEFAULT_RESOLUTION))
    stereo = camera["baseline"] is not None
    for key in STEREO_OUTPUTS:
        if out["outputs"][key] is None:
            out["outputs"][key] = stereo
        elif out["outputs"][key] and not stereo:
            raise ctx.fail(("outputs", key), "expected false for a mono camera (camera.baseline "
                           "is null), got true")
    return out


RECIPE = Map({
    "name": Str(pattern=NAME, required=True, doc="sequence name"),
    "seed": Int(0, 2**31 - 1, default=0),
    "fps": Num(0, lo_open=True, default=24),
    "frames": Int(2, default=24, doc="frame count; frames are numbered from 1"),
    "resolution": Vec(Int(8, 8192), 2, doc="[W, H] px; default [320, 240] (or the preset's)"),
    "scene": SCENE,
    "camera": CAMERA,
    "drones": List(DRONE, min_len=1, max_len=64, unique="name", required=True, what="drones"),
    "render": RENDER,
    "outputs": Map({k: Bool(default=None if k in STEREO_OUTPUTS else True) for k in OUTPUTS},
                   default={}),
}, finish=finish_recipe, what="a mapping (the recipe)")

# What load_recipe(..., overrides=) accepts; checked by the same specs as the recipe keys.
OVERRIDES = Map({
    "frames": RECIPE.fields["frames"].replace(default=None),
    "resolution": RECIPE.fields["resolution"],
    "samples": RENDER.fields["samples"].replace(default=None),
}, what="a mapping of overrides")
