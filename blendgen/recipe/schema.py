"""The recipe schema, in one place: every key, its type, range, default and meaning.

The README's "Recipe reference" documents the same keys. The ``finish_*`` hooks resolve what
depends on several keys (camera presets and fov/focal length, trajectory files and offsets,
built-in vs library drone models, stereo-only outputs).
"""

from __future__ import annotations

import copy
import math

from . import aircraft, birds, built, family, hdri
from .encounters import ENCOUNTER, resolve_flights
from .paths import path_length
from .validate import Bool, File, FileOr, Int, List, Map, Num, Str, Variants, Vec

NAME = r"[A-Za-z0-9_-]{1,64}"  # names become file and folder names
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
# body finishes of the built-in material (blendgen/blender/drone_models.py MATERIALS)
DRONE_MATERIALS = ["plastic", "matte", "metallic", "carbon"]
OUTPUTS = ["flow", "backward_flow", "depth", "radial_depth", "disparity", "stereo_matching",
           "masks", "coco", "yolo", "mot", "visdrone", "localisation", "torchvision", "preview"]
STEREO_OUTPUTS = ["disparity", "stereo_matching"]  # default true for stereo, false for mono
OPT_IN_OUTPUTS = ["preview"]  # default false

# what the files a recipe names start with: plain, gzip- or zstd-compressed .blend
BLEND_MAGIC = (b"BLENDER", b"\x1f\x8b", b"\x28\xb5\x2f\xfd")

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
    if out["encounter"] is not None or out["csv"] is not None:
        # resolved by finish_recipe (encounters.resolve_flights), which knows fps, frames and the observer,
        # and applies (and drops) the offset
        return {"points": None, "smooth": False, "speed": None, "start": None, "end": None, "easing": None,
                "profile": None, "yaw": out["yaw"], "encounter": out["encounter"], "csv": out["csv"],
                "offset": out["offset"]}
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
        "profile": None,
        "yaw": out["yaw"],  # a fixed heading: made per-frame by resolve_flights
        "encounter": None,
        "csv": None,
    }


FLIGHT_SOURCES = ("path", "points", "encounter", "csv")
FLIGHT = Map({
    "path": File(suffixes=(".yaml", ".yml"), doc="trajectory file (points:, optional smooth:)"),
    "points": POINTS.replace(doc="inline [x, y, z] points in metres"),
    "smooth": Bool(default=True, doc="smooth curve through the points, else a polyline"),
    "offset": Vec(Num(), 3, default=[0.0, 0.0, 0.0], doc="added to every point, metres"),
    "speed": Num(0, 1000, lo_open=True, doc="constant speed along the path (m/s) from `start`"),
    "start": Num(0, 1, default=0.0, doc="path fraction at the first frame"),
    "end": Num(0, 1, default=1.0, doc="path fraction at the last frame (< start: backwards)"),
    "easing": Str(choices=["linear", "ease_in_out"], default="linear"),
    "encounter": ENCOUNTER.replace(doc="an encounter relative to the observer (kind: head_on, ...)"),
    "csv": File(suffixes=(".csv",), doc="recorded flight: header time,x,y,z[,yaw], resampled to fps"),
    "yaw": Num(-360, 360, doc="fixed heading, deg (0: nose along +y, counter-clockwise); default: along the "
               "path (or the csv's yaw column, or facing the observer for a hover)"),
}, exclusive=[(a, b) for i, a in enumerate(FLIGHT_SOURCES) for b in FLIGHT_SOURCES[i + 1:]]
    + [("speed", "end")]
    + [(a, b) for a in ("encounter", "csv") for b in ("smooth", "speed", "start", "end", "easing")],
    one_of=[FLIGHT_SOURCES], finish=finish_flight,
    what="a flight mapping (path:, points:, encounter: or csv:, ...)")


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
    looks = "look_at" in given or ("rotation" not in given and flight is None)
    if looks:  # Track To from where the camera is (or passes) to the point it looks at needs a direction
        places = [out["position"]] if flight is None else flight["points"] or []
        if any(math.dist(place, out["look_at"]) < 1e-6 for place in places):
            raise ctx.expected(path + ("look_at",), "a point away from where the camera is (it would look "
                               "nowhere)", out["look_at"])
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
        "lens": out["lens"],
    }


def _coefficient(doc):
    return Num(-100, 100, default=0.0, doc=doc)


# camera.lens: OpenCV's lens models (blendgen/lens.py); null is the ideal pinhole camera
LENS = Variants("model", {
    "brown_conrady": Map({
        "model": Str(choices=["brown_conrady"]),
        "k1": _coefficient("radial, r^2"), "k2": _coefficient("radial, r^4"), "k3": _coefficient("radial, r^6"),
        "p1": _coefficient("tangential"), "p2": _coefficient("tangential"),
    }),
    "fisheye": Map({
        "model": Str(choices=["fisheye"]),
        "k1": _coefficient("theta^3"), "k2": _coefficient("theta^5"), "k3": _coefficient("theta^7"),
        "k4": _coefficient("theta^9"),
    }),
}, fallback=None, nullable=True, what="a lens mapping (model: brown_conrady or fisheye, its coefficients)",
    doc="lens distortion (OpenCV's models); null: an ideal pinhole camera")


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
    "lens": LENS,
}, exclusive=[("focal_length", "fov"), ("look_at", "rotation"), ("position", "flight")],
    finish=finish_camera, default={})


def finish_flyer(out, given, path, ctx):
    if out["attitude"] == "level" and out["attitude_jitter"] > 0:
        raise ctx.fail(path + ("attitude_jitter",), "expected 0 with attitude level (jitter turns a "
                       f"dynamic attitude), got {out['attitude_jitter']:g}")
    return out


def finish_drone(out, given, path, ctx):
    if out["library"] is not None:
        out["model"] = None
    return finish_flyer(out, given, path, ctx)


def _check_heading(entry, path, what, ctx):
    """A flyer that banks (fixed-wing, bird, airplane, glider) with a dynamic attitude points its nose along
    its velocity, so takes no yaw."""
    if family.DYNAMICS.get(entry["design"]["kind"]) == "bank" and entry["attitude"] == "dynamic" \
            and entry["flight"]["yaw"] is not None:
        raise ctx.fail(path + ("flight",), f"expected no yaw (a fixed yaw, a csv yaw column or a hover's) for {what} "
                       "with attitude dynamic: it flies nose along its velocity (attitude: level keys the yaw)")


def _check_names(recipe, ctx):
    """Every flyer's name differs from those of the lists before its own (each list checks its own: unique);
    all name objects in the labels."""
    seen = {}
    for key in FLYERS:
        for i, entry in enumerate(recipe[key]):
            if entry["name"] in seen:
                other, j = seen[entry["name"]]
                raise ctx.fail((key, i, "name"), f"expected a name no {FLYERS[other]} has, got {entry['name']!r} "
                               f"(already used by {other}[{j}])")
        seen.update({entry["name"]: (key, i) for i, entry in enumerate(recipe[key])})


def _resolve_designs(recipe, ctx):
    """Every family drone's complete design (random ones seeded by the recipe seed and the drone name)."""
    for i, drone in enumerate(recipe["drones"]):
        if drone["model"] is None:
            continue
        path = ("drones", i)
        drone["design"] = family.resolve_design(drone["model"], drone["design"],
                                                f"{recipe['seed']}/{drone['name']}/design", path + ("design",), ctx)
        _check_heading(drone, path, "a fixed-wing drone", ctx)


def _resolve_birds(recipe, ctx):
    """Every bird's complete design, and its model's habits where it leaves them unset."""
    for i, bird in enumerate(recipe["birds"]):
        path = ("birds", i)
        bird["design"] = birds.resolve_design(bird["model"], bird["design"], path + ("design",), ctx)
        for key, value in birds.HABITS[bird["model"]].items():
            if bird[key] is None:
                bird[key] = copy.deepcopy(value)
        _check_heading(bird, path, "a bird", ctx)


def _resolve_aircraft(recipe, ctx):
    """Every aircraft's complete design, and its model's habits where it leaves them unset."""
    for i, craft in enumerate(recipe["aircraft"]):
        path = ("aircraft", i)
        design = craft["design"] = aircraft.resolve_design(craft["model"], craft["design"], path + ("design",), ctx)
        kind = design["kind"]
        if craft["rpm"] and not aircraft.has_rotors(design):
            raise ctx.fail(path + ("rpm",), f"expected 0 or no rpm for a {kind} of model {craft['model']} (nothing "
                           f"on it turns), got {craft['rpm']:g}")
        for key, value in aircraft.HABITS[craft["model"]].items():
            if craft[key] is None:
                craft[key] = copy.deepcopy(value)
        _check_heading(craft, path, f"a {kind}", ctx)


DRONE = Map({
    "name": Str(pattern=NAME, required=True, doc="unique in the recipe"),
    "model": Str(choices=family.MODELS, default="micro_quad",
                 doc="a preset of the drone family, or random; exclusive with library"),
    "design": family.DesignKeys(doc="design keys that override the model's (docs/recipe.md, \"Drone models\")"),
    "library": File(suffixes=(".blend",), magic=BLEND_MAGIC, doc="a user .blend file; requires collection"),
    "collection": Str(pattern=r"(?s).+", what="a collection name", doc="collection inside library"),
    "color": RGB.replace(default=[0.8, 0.1, 0.1], doc="[r, g, b] 0..1, built-in and imported models"),
    "accent": RGB.replace(default=[0.05, 0.05, 0.05], doc="[r, g, b] 0..1 of the arms, motors, gear and "
                          "boxes, built-in models"),
    "material": Str(choices=DRONE_MATERIALS, default="plastic", doc="body finish, built-in and imported models"),
    "rpm": Num(0, 100000, default=9000, doc="propeller speed"),
    "attitude": Str(choices=["dynamic", "level"], default="dynamic",
                    doc="dynamic: tilts into its acceleration (multirotors) or banks into turns (fixed-wing); "
                    "level: upright, nose along the path"),
    "max_tilt": Num(1, 89, default=45.0, doc="deg, the largest tilt (multirotors) or bank (fixed-wing)"),
    "attitude_jitter": Num(0, 10, default=0.0, doc="deg, amplitude of a seeded smooth wobble of roll, pitch, yaw"),
    "flight": FLIGHT.replace(required=True),
}, exclusive=[("model", "library"), ("design", "library")], requires={"library": "collection", "collection": "library"},
    finish=finish_drone, what="a drone mapping (name:, flight:, ...)")

BIRD = Map({
    "name": Str(pattern=NAME, required=True, doc="unique among the recipe's drones and birds"),
    "model": Str(choices=birds.MODELS, default="pigeon", doc="a bird preset (docs/recipe.md, \"Birds\")"),
    "design": family.DesignKeys(example="wingspan:, length:, ...", section="Birds",
                                doc="design keys that override the model's"),
    "color": RGB.replace(doc="[r, g, b] 0..1 of the plumage; default the model's"),
    "accent": RGB.replace(doc="[r, g, b] 0..1 of the wing tips (primaries) and the beak; default the model's"),
    "flap_hz": Num(0, 30, doc="wing beats per second; 0 glides with the wings spread level; default the model's"),
    "flap_amplitude": Num(0, 80, doc="deg, each arm's beat from level, up and down; default the model's"),
    "attitude": DRONE.fields["attitude"].replace(doc="dynamic: nose along its velocity, banking into turns; "
                                                 "level: upright, nose along the path"),
    "max_tilt": DRONE.fields["max_tilt"].replace(doc="deg, the largest bank"),
    "attitude_jitter": DRONE.fields["attitude_jitter"],
    "flight": FLIGHT.replace(required=True),
}, finish=finish_flyer, what="a bird mapping (name:, flight:, ...)")

AIRCRAFT = Map({
    "name": Str(pattern=NAME, required=True, doc="unique among the recipe's drones, birds and aircraft"),
    "model": Str(choices=aircraft.MODELS, default="light_aircraft",
                 doc="an aircraft preset (docs/recipe.md, \"Aircraft\"); its kind is the object class"),
    "design": family.DesignKeys(example="wingspan:, length:, ...", section="Aircraft",
                                doc="design keys that override the model's"),
    "color": RGB.replace(doc="[r, g, b] 0..1 of the paint (a balloon's every other gore); default the model's"),
    "accent": RGB.replace(doc="[r, g, b] 0..1 of the trim (engines, rotors' hubs, the other gores, a kite's "
                          "sticks); default the model's"),
    "material": DRONE.fields["material"],
    "rpm": Num(0, 100000, doc="main rotor or propeller speed (0: stopped); default the model's; 0 or none for "
               "models without"),
    "attitude": DRONE.fields["attitude"].replace(doc="dynamic: airplanes and gliders bank into turns, helicopters "
                                                 "tilt into their acceleration, balloons and kites hang upright; "
                                                 "level: upright, nose along the path"),
    "max_tilt": DRONE.fields["max_tilt"].replace(doc="deg, the largest bank or tilt"),
    "attitude_jitter": DRONE.fields["attitude_jitter"],
    "flight": FLIGHT.replace(required=True),
}, finish=finish_flyer, what="an aircraft mapping (name:, model:, flight:, ...)")

# A static object placed in any scene: an occluder, a calibration target, a backdrop.
SCENE_OBJECT = Map({
    "shape": Str(choices=["box", "plane"], required=True, doc="unit box or plane (local XY), scaled by size"),
    "size": XYZ.replace(required=True, doc="[x, y, z] m (a plane uses x and y)"),
    "position": XYZ.replace(required=True, doc="[x, y, z] of the centre, m"),
    "rotation": XYZ.replace(default=[0.0, 0.0, 0.0], doc="Blender Euler XYZ, degrees"),
    "color": RGB.replace(default=[0.6, 0.6, 0.6]),
    "texture": Str(choices=["noise", "none"], default="noise", doc="aperiodic noise or a plain colour"),
    "texture_scale": Num(0, 1000, lo_open=True, default=4.0, doc="noise features per metre"),
}, what="an object mapping (shape:, size:, position:, ...)")

GROUNDS = ["grass", "meadow", "soil", "field", "gravel", "rock", "sand", "snow", "asphalt", "water"]


def finish_trees(out, given, path, ctx):
    low, high = out["height"]
    if low > high:
        raise ctx.expected(path + ("height",), "[min, max] with min <= max", out["height"])
    return out


# A group of trees of a landscape (blendgen/blender/scenes/trees.py).
TREES = Map({
    "species": Str(choices=["leafless", "broadleaf", "conifer"], default="leafless",
                   doc="leafless: broadleaf in early spring"),
    "layout": Str(choices=["line", "forest", "scattered"], default="line"),
    "count": Int(1, 20000, default=40),
    "distance": Num(0, 20000, default=100.0, doc="m from the origin to the group's near edge"),
    "azimuth": Num(0, 360, default=0.0, doc="compass deg of the group's direction (0 = +y); not scattered"),
    "length": Num(0, 20000, default=300.0, doc="m along the line or the forest's edge"),
    "depth": Num(0, 20000, default=5.0, doc="m from the near edge outwards (the ring's width when scattered)"),
    "height": Vec(Num(1, 60), 2, default=[10.0, 18.0], doc="[min, max] m"),
}, finish=finish_trees, what="a tree group mapping (species:, layout:, count:, ...)")

SCENE_KINDS = ["field", "urban", "landscape", "lab", "corridor", "blend", "empty"]


def sun_position(hours):
    """(elevation, azimuth) in degrees of a model sun at ``hours`` 0..24: rises in the east (azimuth 90)
    at 6, culminates at 60 deg in the south (180) at 12, sets in the west at 18; below the horizon at night."""
    elevation = 60.0 * math.sin(math.pi * (hours - 6.0) / 12.0)
    return round(elevation, 6), round((180.0 + 15.0 * (hours - 12.0)) % 360.0, 6)


def finish_outdoor(out, given, path, ctx):
    if out["clouds"]["cover"] > 0 and out.get("hdri") is not None:
        raise ctx.fail(path + ("clouds",), "expected no clouds with an hdri (the HDRI replaces the sky they "
                       "are drawn on)")
    if out["time_of_day"] is not None:
        out["sun_elevation"], out["sun_azimuth"] = sun_position(out["time_of_day"])
    return out


def finish_urban(out, given, path, ctx):
    low, high = out["building_height"]
    if low > high:
        raise ctx.expected(path + ("building_height",), "[min, max] with min <= max", out["building_height"])
    return finish_outdoor(out, given, path, ctx)


def finish_corridor(out, given, path, ctx):
    if out["line_width"] >= out["width"]:
        raise ctx.expected(path + ("line_width",), f"a width below the corridor's ({out['width']:g} m)",
                           out["line_width"])
    return out


def _scene(kind, fields, **kw):
    """The scene mapping of one ``kind``: its own keys plus those every kind has."""
    return Map({
        "kind": Str(choices=SCENE_KINDS, default=kind),
        **fields,
        "objects": List(SCENE_OBJECT, default=[], what="objects", doc="static boxes and planes"),
        "hdri": hdri.Hdri(doc="equirectangular world image (lighting and background): a name of Blender's "
                          "(" + " | ".join(hdri.BUILT_IN) + "), a .hdr/.exr file, or a folder of them (one drawn "
                          "per sequence by the seed)"),
        "hdri_strength": Num(0, default=1.0),
        "hdri_rotation": Num(-360, 360, default=0.0, doc="deg, turns the HDRI about +z (counter-clockwise from above)"),
        "hdri_ground": Bool(default=False, doc="a shadow-catching ground at z = 0 under the HDRI"),
    }, what=f"a scene mapping (kind: {kind}, ...)", **kw)


# Sun and physical sky of the outdoor scenes; time_of_day (hours) resolves sun_elevation and sun_azimuth.
OUTDOOR = {
    "time_of_day": Num(0, 24, doc="hours; resolves sun_elevation and sun_azimuth (sun_position)"),
    "sun_elevation": Num(-90, 90, default=40.0, doc="deg above the horizon; below 0: night (moonlight)"),
    "sun_azimuth": Num(0, 360, default=135.0, doc="compass deg: 0 = +y, 90 = +x"),
    "sun_strength": Num(0, default=3.0),
    "sky_strength": Num(0, default=1.0),
}
# Weather on the physical sky (blendgen/blender/scenes/sky.py, haze.py).
CLOUDS = Map({
    "cover": Num(0, 1, default=0.0, doc="share of the sky covered, 0..1 (0: clear)"),
    "kind": Str(choices=["cumulus", "stratocumulus", "cirrus", "overcast"], default="cumulus"),
}, default={})
HAZE = Map({
    "visibility": Num(10, 1e6, doc="m where contrast falls to 2 %; null: no haze"),
    "color": RGB.replace(default=[0.78, 0.82, 0.88], doc="of the haze in full daylight"),
}, default={})
OUTDOOR["clouds"], OUTDOOR["haze"] = CLOUDS, HAZE
SUN_KEYS = [("time_of_day", "sun_elevation"), ("time_of_day", "sun_azimuth")]
INDOOR_LIGHT = Num(0, default=1.0, doc="scales the ceiling lights")

SCENE = Variants("kind", {
    "field": _scene("field", {
        "ground_size": Num(0, 100000, lo_open=True, default=200.0, doc="m"),
        "ground_color": RGB.replace(default=[0.18, 0.22, 0.12]),
        **OUTDOOR}, exclusive=SUN_KEYS, finish=finish_outdoor),
    "urban": _scene("urban", {
        "street_length": Num(10, 2000, default=150.0, doc="m, along y, centred on the origin"),
        "road_width": Num(2, 100, default=8.0, doc="m, kerb to kerb"),
        "building_height": Vec(Num(2, 300), 2, default=[8.0, 30.0], doc="[min, max] m"),
        **OUTDOOR}, exclusive=SUN_KEYS, finish=finish_urban),
    "landscape": _scene("landscape", {
        "terrain_size": Num(100, 50000, default=4000.0, doc="m, side of the square terrain centred on the origin"),
        "relief": Num(0, 2000, default=30.0, doc="m, height of the hills (0: flat)"),
        "hill_size": Num(10, 20000, default=600.0, doc="m, size of the hills"),
        "flat_radius": Num(0, 5000, default=60.0, doc="m around the origin kept flat (hills full from 3x on)"),
        "ground": Str(choices=list(GROUNDS), default="grass"),
        "trees": List(TREES, max_len=64, default=[], what="tree groups", doc="tree lines, forests, single trees"),
        **built.KEYS,
        **OUTDOOR}, exclusive=SUN_KEYS, finish=finish_outdoor),
    "lab": _scene("lab", {
        "size": Vec(Num(3, 200), 3, default=[12.0, 20.0, 3.2], doc="[x, y, z] room, m, centred over the origin"),
        "tables": Int(0, 100, default=6),
        "shelves": Int(0, 100, default=6),
        "light_strength": INDOOR_LIGHT}),
    "corridor": _scene("corridor", {
        "width": Num(0.5, 50, default=2.0, doc="m, centred on x = 0"),
        "height": Num(1, 50, default=2.6, doc="m"),
        "length": Num(2, 1000, default=40.0, doc="m, along y, centred on the origin"),
        "door_spacing": Num(1, 1000, default=5.0, doc="m between doors along each wall"),
        "line_width": Num(0, default=0.05, doc="painted floor centre line, m; 0: none"),
        "light_strength": INDOOR_LIGHT}, finish=finish_corridor),
    "blend": _scene("blend", {
        "file": File(suffixes=(".blend",), magic=BLEND_MAGIC, required=True, doc="user environment"),
        "scene_name": Str(pattern=r"(?s).+", what="a scene name", doc="default: the file's first scene by name"),
    }),
    "empty": _scene("empty", {}),
}, fallback="field", default={}, what="a scene mapping (kind: ..., ...)")

def finish_vignetting(out, given, path, ctx):
    if out["model"] == "polynomial":
        a1, a2, a3 = out["coefficients"]
        falloff = [1 + a1 * r ** 2 + a2 * r ** 4 + a3 * r ** 6 for r in (i / 100 for i in range(101))]
        if not (min(falloff) > 0 and max(falloff) <= 1 + 1e-9):
            raise ctx.expected(path + ("coefficients",), "[a1, a2, a3] with 1 + a1 r^2 + a2 r^4 + a3 r^6 in "
                               "(0, 1] for r in [0, 1]", out["coefficients"])
    return out


def finish_white_balance(out, given, path, ctx):
    if out["temperature"] is not None:
        out["gains"] = None  # the exporter's sensor.temperature_gains
    return out


def finish_compression(out, given, path, ctx):
    if "crf" in given and "bitrate" in given:
        raise ctx.fail(path + ("bitrate",), "expected only one of 'crf' and 'bitrate', got both")
    return out


def finish_sensor(out, given, path, ctx):
    if out["bit_depth"] not in (8, 16):
        raise ctx.expected(path + ("bit_depth",), "8 or 16", out["bit_depth"])
    if out["bit_depth"] == 16 and out["compression"]["codec"] != "none":
        raise ctx.fail(path + ("bit_depth",), f"expected 8 with compression codec "
                       f"{out['compression']['codec']!r} (an 8-bit codec), got 16")
    low, high = out["exposure"]["range"]
    if low > high:
        raise ctx.expected(path + ("exposure", "range"), "[min, max] with min <= max", [low, high])
    return out


# The camera model applied to the final images (blendgen/export/sensor.py, docs/recipe.md "Sensor").
SENSOR = Map({
    "enabled": Bool(default=False),
    "exposure": Map({
        "mode": Str(choices=["fixed", "auto"], default="fixed"),
        "ev": Num(-20, 20, default=0.0, doc="stops: fixed exposure, or auto's exposure compensation"),
        "metering": Str(choices=["mean", "percentile"], default="mean", doc="auto: the luminance statistic"),
        "percentile": Num(0, 100, default=50.0, doc="auto with metering percentile"),
        "target": Num(0, 1, lo_open=True, default=0.18, doc="auto: metered linear luminance aimed at"),
        "speed": Num(0, 1, lo_open=True, default=0.2, doc="auto: fraction of the EV error corrected per frame"),
        "range": Vec(Num(-20, 20), 2, default=[-10.0, 10.0], doc="auto: [min, max] EV"),
    }, default={}),
    "vignetting": Map({
        "model": Str(choices=["none", "cos4", "polynomial"], default="none"),
        "coefficients": Vec(Num(-10, 10), 3, default=[0.0, 0.0, 0.0], doc="polynomial: a1, a2, a3"),
    }, finish=finish_vignetting, default={}),
    "chromatic_aberration": Vec(Num(-0.05, 0.05), 2, default=[0.0, 0.0],
                                doc="[red, blue] radial scale - 1 relative to green"),
    "noise": Map({
        "full_well": Num(1, 1e6, doc="electrons at saturation at ISO 100; null: no noise"),
        "iso": Num(25, 409600, default=100.0, doc="gain = iso / 100"),
        "read_noise": Num(0, 1000, default=2.0, doc="electrons, the dark frame's standard deviation"),
    }, default={}),
    "white_balance": Map({
        "gains": Vec(Num(0, 16, lo_open=True), 3, default=[1.0, 1.0, 1.0], doc="[r, g, b] linear gains"),
        "temperature": Num(1667, 25000, doc="K: the illuminant the camera balances for; exclusive with gains"),
    }, exclusive=[("gains", "temperature")], finish=finish_white_balance, default={}),
    "saturation": Num(0, 4, default=1.0, doc="colour saturation after white balance (1: the scene's)"),
    "bloom": Map({
        "strength": Num(0, 10, default=0.0),
        "threshold": Num(0, 100, default=1.0, doc="exposed linear level above which light spreads"),
        "radius": Num(0, 0.5, lo_open=True, default=0.01, doc="Gaussian sigma, fraction of the image width"),
    }, default={}),
    "bit_depth": Int(8, 16, default=8, doc="8 or 16"),
    "defocus": Map({
        "f_number": Num(0.5, 128, doc="aperture; null: no depth of field"),
        "focus_distance": Num(0.01, 1e5, default=10.0, doc="m"),
    }, default={}),
    "compression": Map({
        "codec": Str(choices=["none", "jpeg", "h264", "h265"], default="none"),
        "quality": Int(1, 100, default=90, doc="jpeg quality"),
        "crf": Int(0, 51, default=23, doc="video: constant rate factor; exclusive with bitrate"),
        "bitrate": Num(1, 1e6, doc="video: kbit/s"),
    }, finish=finish_compression, default={}),
}, finish=finish_sensor, default={})


def finish_render(out, given, path, ctx):
    if not out["sensor"]["enabled"]:
        return out
    if not out["final"]["enabled"]:
        raise ctx.fail(path + ("sensor", "enabled"), "expected render.final.enabled true next to it (the sensor "
                       "works on the final pass), got render.final.enabled false")
    if out["final"]["noise"] > 0:
        raise ctx.fail(path + ("final", "noise"), "expected 0 with render.sensor.enabled (render.sensor.noise "
                       f"models the noise), got {out['final']['noise']:g}")
    return out


RENDER = Map({
    "engine": Str(choices=["cycles"], default="cycles", doc="fixed"),
    "samples": Int(1, 100000, default=16),
    "device": Str(choices=["cpu", "gpu"], default="cpu"),
    "denoise": Bool(default=False),
    "persistent_data": Bool(default=True),
    "view_transform": Str(choices=["Standard", "AgX", "Filmic"], default="Standard"),
    "exposure": Num(-10, 10, default=0.0),
    "film_transparent": Bool(default=False),
    # a second, motion-blurred image per frame (training/final/), like MPI Sintel's final pass
    "final": Map({
        "enabled": Bool(default=False),
        "shutter": Num(0, 1, default=0.5, doc="motion-blur shutter, frames (0: no blur)"),
        "noise": Num(0, 255, default=0.0, doc="Gaussian sensor noise sigma, 8-bit levels"),
        "exposure_jitter": Num(0, 10, default=0.0, doc="per-frame exposure change, up to +-stops"),
    }, default={}),
    "sensor": SENSOR,
}, finish=finish_render, default={})


# How the data passes (flow, depth, object ids) are sampled; see conventions "Point samples".
GROUND_TRUTH = Map({
    "supersample": Int(1, 4, default=1, doc="k: data passes also at k x k sub-pixels per pixel (1: off)"),
}, default={})


# The recipe's lists of flying objects, each with what one of its entries is called: ids count through
# them in this order (flyers).
FLYERS = {"drones": "drone", "birds": "bird", "aircraft": "aircraft"}


def object_class(key, entry):
    """The object class (blendgen/export/classes.py) of an entry of the recipe's list ``key``: drone, bird,
    or an aircraft's kind (airplane, helicopter, glider, balloon, kite)."""
    return entry["design"]["kind"] if key == "aircraft" else FLYERS[key]


def flyers(recipe):
    """(list key, entry, object class) of every flying object of a resolved recipe, in id order."""
    return [(key, entry, object_class(key, entry)) for key in FLYERS for entry in recipe[key]]


def _check_path_lengths(out, ctx):
    """A flight at constant ``speed`` must find enough path ahead of ``start`` for the whole sequence
    (with the --frames override applied); Blender evaluates the same length (recipe.paths)."""
    flights = [(("camera", "flight"), out["camera"]["flight"])]
    flights += [((key, i, "flight"), d["flight"]) for key in FLYERS for i, d in enumerate(out[key])]
    duration = (out["frames"] - 1) / out["fps"]
    for where, flight in flights:
        if flight is None or flight["speed"] is None:
            continue
        needed = flight["speed"] * duration
        ahead = (1.0 - flight["start"]) * path_length(flight["points"], flight["smooth"])
        if needed > ahead + 1e-4:
            raise ctx.fail(where + ("speed",), f"expected a speed that the path can hold: {flight['speed']:g} m/s "
                           f"for {duration:.2f} s ({out['frames']} frames at {out['fps']:g} fps) needs "
                           f"{needed:.2f} m of path, but {ahead:.2f} m lie ahead of start={flight['start']:g}")


def finish_recipe(out, given, path, ctx):
    camera = out["camera"]
    if not any(out[key] for key in FLYERS):
        raise ctx.fail(("drones",), "expected at least one drone (or, for a sequence of negatives, a bird or "
                       "an aircraft)")
    _check_names(out, ctx)
    out["scene"]["hdri"] = hdri.draw(out["scene"]["hdri"], out["seed"])
    resolve_flights(out, FLYERS, ctx)
    _resolve_designs(out, ctx)
    _resolve_birds(out, ctx)
    _resolve_aircraft(out, ctx)
    _check_path_lengths(out, ctx)
    if out["resolution"] is None:
        preset = CAMERA_PRESETS.get(camera["preset"], {})
        out["resolution"] = list(preset.get("resolution", DEFAULT_RESOLUTION))
    stereo = camera["baseline"] is not None
    for key in STEREO_OUTPUTS:
        if out["outputs"][key] is None:  # SGBM matches rows: not those of a distorted pair
            out["outputs"][key] = stereo and not (key == "stereo_matching" and camera["lens"] is not None)
        elif out["outputs"][key] and not stereo:
            raise ctx.fail(("outputs", key), "expected false for a mono camera (camera.baseline "
                           "is null), got true")
    _check_lens(out, ctx)
    return out


def _check_lens(out, ctx):
    """A lens must image the whole frame (blendgen.lens.lens_problem), on the CPU; a stereo pair with a lens
    gets no SGBM disparity."""
    camera = out["camera"]
    if camera["lens"] is None:
        return
    if out["outputs"]["stereo_matching"]:
        raise ctx.fail(("outputs", "stereo_matching"), "expected false with camera.lens (SGBM matches the rows "
                       "of an undistorted pair; a distorted pair's points leave their rows), got true")
    if out["render"]["device"] != "cpu":
        raise ctx.fail(("render", "device"), "expected cpu with camera.lens (Cycles runs the custom OSL "
                       f"camera of a lens on the CPU), got {out['render']['device']!r}")
    from blendgen.lens import lens_problem, recipe_lens  # numpy: only recipes with a lens need it

    problem = lens_problem(recipe_lens(camera, out["resolution"]), *out["resolution"])
    if problem is not None:
        raise ctx.fail(("camera", "lens"), f"expected {problem}")


RECIPE = Map({
    "name": Str(pattern=NAME, required=True, doc="sequence name"),
    "seed": Int(0, 2**31 - 1, default=0),
    "fps": Num(0, 1000, lo_open=True, default=24),
    "frames": Int(2, 20000, default=24, doc="frame count (bounds the work validation does); numbered from 1"),
    "resolution": Vec(Int(8, 8192), 2, doc="[W, H] px; default [320, 240] (or the preset's)"),
    "scene": FileOr(SCENE, default={}, doc="a scene mapping, or the path of a scene file (scenes/)"),
    "camera": CAMERA,
    "drones": List(DRONE, max_len=64, unique="name", default=[], what="drones",
                   doc="the drones; may be empty when birds or aircraft fly (negative sequences)"),
    "birds": List(BIRD, max_len=64, unique="name", default=[], what="birds", doc="distractors: flying birds"),
    "aircraft": List(AIRCRAFT, max_len=64, unique="name", default=[], what="aircraft",
                     doc="distractors: airplanes, helicopters, gliders, balloons, kites"),
    "render": RENDER,
    "ground_truth": GROUND_TRUTH,
    "outputs": Map({k: Bool(default=None if k in STEREO_OUTPUTS else k not in OPT_IN_OUTPUTS) for k in OUTPUTS},
                   default={}),
}, finish=finish_recipe, what="a mapping (the recipe)")

# What load_recipe(..., overrides=) accepts; checked by the same specs as the recipe keys.
OVERRIDES = Map({
    "frames": RECIPE.fields["frames"].replace(default=None),
    "resolution": RECIPE.fields["resolution"],
    "samples": RENDER.fields["samples"].replace(default=None),
}, what="a mapping of overrides")
