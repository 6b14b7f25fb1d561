"""Hostile inputs, generated from a seed: recipes, the files they name, command-line values and output
paths that must each end in one clear error line, exit status 2 and nothing created (tests/test_hostile.py;
benchmarks/fuzz_recipes.py runs many more).

A case is (name, files, argv): ``files`` maps a path relative to the case's folder to text or bytes, and
``argv`` is the blendgen command line, in which ``{dir}`` stands for that folder.
"""

from __future__ import annotations

import copy
import random

import yaml


BASE = {
    "name": "hostile", "frames": 3, "resolution": [32, 24], "render": {"samples": 1},
    "scene": {"kind": "empty"},
    "camera": {"fov": 60, "position": [0, -3, 1.5], "look_at": [0, 0, 1.5]},
    "drones": [{"name": "a", "flight": {"points": [[-0.5, 0, 1.5], [0.5, 0, 1.5]], "smooth": False}}],
}
CSV_OK = "time,x,y,z\n0,0,0,1.5\n1,1,0,1.5\n"
NOT_A_BLEND = b"this is not a blend file\n"


def dump(recipe) -> str:
    return yaml.safe_dump(recipe, sort_keys=False)


def recipe_case(name, recipe, *extra_files, command="validate", args=()):
    files = {"r.yaml": recipe if isinstance(recipe, (str, bytes)) else dump(recipe), **dict(extra_files)}
    argv = [command, "{dir}/r.yaml", *(["-o", "{dir}/out"] if command == "render" else []), *args]
    return name, files, argv


def with_value(path, value):
    recipe = copy.deepcopy(BASE)
    target = recipe
    for key in path[:-1]:
        target = target.setdefault(key, {}) if isinstance(key, str) else target[key]
    target[path[-1]] = value
    return recipe


# --- the cases the issue lists, one each -----------------------------------------------------------------

def listed_cases():
    bomb = "a: &a [" + ",".join(["x"] * 9) + "]\n" + "".join(
        f"{c}: &{c} [" + ",".join([f"*{p}"] * 9) + "]\n" for p, c in zip("abcdefg", "bcdefgh"))
    yield recipe_case("huge integer", dump(BASE) + "seed: " + "9" * 500 + "\n")
    yield recipe_case("integer past Python's limit", dump(BASE) + "seed: " + "9" * 5000 + "\n")
    yield recipe_case("NUL character", dump(BASE).replace("hostile", "hos\x00tile"))
    yield recipe_case("BEL character", dump(BASE) + "\x07\n")
    yield recipe_case("deep flow nesting", dump(BASE) + "extra: " + "[" * 5000 + "]" * 5000 + "\n")
    yield recipe_case("deep block nesting", dump(BASE) + "".join("  " * i + "k:\n" for i in range(600)))
    yield recipe_case("alias bomb", bomb + dump(BASE))
    yield recipe_case("CSV field over 128 kB", with_value(("drones", 0, "flight"), {"csv": "f.csv"}),
                      ("f.csv", "time,x,y,z\n0,0,0," + "1" * 200_000 + "\n1,1,0,1\n"))
    yield recipe_case("CSV with NUL", with_value(("drones", 0, "flight"), {"csv": "f.csv"}),
                      ("f.csv", "time,x,y,z\n0,0\x00,0,1\n1,1,0,1\n"))
    yield recipe_case("fps 1e300", with_value(("fps",), 1e300))
    yield recipe_case("points 1e30", with_value(("drones", 0, "flight", "points"), [[0, 0, 0], [1e30, 0, 0]]))
    yield recipe_case("offset overflowing", with_value(("drones", 0, "flight", "offset"), [1.7e308, 0, 0]))
    yield recipe_case("300-character name", with_value(("name",), "n" * 300))
    yield recipe_case("empty library .blend", with_value(("drones", 0), {
        "name": "a", "library": "empty.blend", "collection": "c", "flight": BASE["drones"][0]["flight"]}),
        ("empty.blend", b""))
    yield recipe_case("garbage library .blend", with_value(("drones", 0), {
        "name": "a", "library": "junk.blend", "collection": "c", "flight": BASE["drones"][0]["flight"]}),
        ("junk.blend", NOT_A_BLEND))
    yield recipe_case("garbage scene .blend", with_value(("scene",), {"kind": "blend", "file": "s.blend"}),
                      ("s.blend", NOT_A_BLEND))
    yield recipe_case("garbage HDRI", with_value(("scene", "hdri"), "sky.hdr"), ("sky.hdr", b"\x00\x01\x02"))
    demo_speed = with_value(("drones", 0, "flight"), {"points": [[0, 0, 1], [3, 0, 1]], "speed": 3.0})
    yield recipe_case("speed the path cannot hold after --frames", demo_speed, command="render",
                      args=["--frames", "100"])
    yield recipe_case("10 million frames with an encounter", with_value(("frames",), 10_000_000))
    yield recipe_case("random encounter winding forever", with_value(("drones", 0, "flight"), {
        "encounter": {"kind": "random", "speed": 1000, "extent": 0.0001}}))
    yield recipe_case("look_at the camera position", with_value(("camera", "look_at"), [0, -3, 1.5]))
    yield recipe_case("batch name climbing out", {**BASE, "name": "../../../../outside/evil",
                                                  "fps": {"range": [10, 20]}},
                      command="batch", args=["--count", "2", "-o", "{dir}/out"])
    yield recipe_case("absolute batch name", {**BASE, "name": "/tmp/evil"}, command="batch",
                      args=["--count", "2", "-o", "{dir}/out"])
    yield "output root is a file", {"r.yaml": dump(BASE), "out": "a file"}, ["render", "{dir}/r.yaml", "-o",
                                                                             "{dir}/out"]
    yield "output root under a file", {"r.yaml": dump(BASE), "f": "a file"}, ["render", "{dir}/r.yaml", "-o",
                                                                              "{dir}/f/out"]
    for option, value in (("--frames", "x"), ("--frames", "1"), ("--resolution", "0x0"), ("--resolution", "big"),
                          ("--samples", "-3"), ("--workers", "0"), ("--chunk", "0"), ("--retries", "many")):
        yield recipe_case(f"bad {option} {value}", BASE, command="render", args=[option, value])
    yield "unknown command", {}, ["renderr", "x"]
    yield "batch count 0", {"r.yaml": dump(BASE)}, ["batch", "{dir}/r.yaml", "--count", "0", "-o", "{dir}/out"]


# --- generated: wrong values, missing and unknown keys at every key of varied recipes; mutated text ------

WRONG = [None, True, "text", "", "1e3", -1, 0, 10**9, -1e9, 0.5, 1e308, float("nan"), float("inf"), [], [1],
         [1, 2, 3, 4], [[0, 0, 0]], {}, {"a": 1}, {"kind": "nope"}, "../../../etc/passwd", "/dev/null", "x" * 300,
         "\u2603", "f.csv", "t.yaml", "lib.blend"]
FLIGHT = BASE["drones"][0]["flight"]
TEMPLATES = [
    BASE,
    {**BASE, "scene": {"kind": "field", "time_of_day": 7.5, "objects": [
        {"shape": "box", "size": [1, 1, 1], "position": [0, 3, 0.5]}]}},
    {**BASE, "scene": {"kind": "urban", "building_height": [8, 20]}},
    {**BASE, "scene": {"kind": "lab", "tables": 2}},
    {**BASE, "scene": {"kind": "corridor", "width": 2.0, "line_width": 0.05}},
    {**BASE, "camera": {"preset": "zed", "flight": {"points": [[0, -4, 1.5], [0, -3, 1.5]], "speed": 0.5},
                        "look_at": [0, 0, 1.5]}},
    {**BASE, "drones": [{"name": "a", "flight": {"encounter": {"kind": "head_on", "distance": 6, "closing_speed": 1}}},
                        {"name": "b", "flight": {"encounter": {"kind": "orbit", "radius": 1, "speed": 1}}},
                        {"name": "c", "flight": {"encounter": {"kind": "random", "extent": 1, "speed": 1}}}]},
    {**BASE, "drones": [{"name": "a", "flight": {"csv": "f.csv"}}]},
    {**BASE, "drones": [{"name": "a", "flight": {"path": "t.yaml", "offset": [0, 1, 0]}}]},
    {**BASE, "drones": [{"name": "a", "library": "lib.blend", "collection": "c", "flight": FLIGHT}]},
    {**BASE, "drones": [{"name": "a", "model": "hexacopter", "design": {"frame": "h", "prop_diameter": 0.15},
                         "attitude": "dynamic", "max_tilt": 30, "attitude_jitter": 1, "flight": {**FLIGHT, "yaw": 90}},
                        {"name": "b", "model": "random", "design": {"rotors": 8}, "flight": FLIGHT},
                        {"name": "c", "model": "fixed_wing", "design": {"wingspan": 2.0}, "flight": FLIGHT}]},
    {**BASE, "render": {"samples": 2, "final": {"enabled": True, "noise": 2}}, "ground_truth": {"supersample": 2},
     "outputs": {"radial_depth": True}},
]
FILES = {"f.csv": CSV_OK, "t.yaml": "points: [[0, 0, 1], [1, 0, 1]]\n", "lib.blend": b"BLENDER-v405"}


def _paths(value, path=()):
    """Every key path in a recipe's data."""
    yield path
    if isinstance(value, dict):
        for key, inner in value.items():
            yield from _paths(inner, path + (key,))
    elif isinstance(value, list):
        for i, inner in enumerate(value):
            yield from _paths(inner, path + (i,))


def _edit(recipe, path, change):
    target = recipe
    for key in path[:-1]:
        target = target[key]
    change(target, path[-1])


def generated_cases(count: int, seed: int):
    rng = random.Random(seed)
    for made in range(1, count + 1):
        recipe = copy.deepcopy(rng.choice(TEMPLATES))
        paths = [p for p in _paths(recipe) if p]
        path = rng.choice(paths)
        op = rng.choice(["value", "value", "value", "drop", "unknown", "text"])
        if op == "value":
            value = rng.choice(WRONG)
            _edit(recipe, path, lambda t, k: t.__setitem__(k, copy.deepcopy(value)))
            name = f"{'.'.join(map(str, path))} = {str(value)[:20]!r}"
        elif op == "drop":
            _edit(recipe, path, lambda t, k: t.pop(k) if isinstance(t, dict) else t.pop(k))
            name = f"{'.'.join(map(str, path))} dropped"
        elif op == "unknown":
            parent = path[:-1]
            _edit(recipe, parent + ("x",), lambda t, k: t.__setitem__("colour", 1) if isinstance(t, dict) else None)
            name = f"unknown key under {'.'.join(map(str, parent))}"
        text = dump(recipe)
        if op == "text":  # mutated text: a byte changed, a line cut, an indentation broken
            at = rng.randrange(len(text))
            how = rng.choice(["byte", "cut", "indent", "bracket"])
            if how == "byte":
                text = text[:at] + rng.choice(["\x00", "\x1b", ":", "[", "{", "&a", "*a", "!!python/object", "\t",
                                               "\ufeff", "%"]) + text[at + 1:]
            elif how == "cut":
                text = text[:at]
            elif how == "indent":
                text = text.replace("\n  ", "\n ", 1 + rng.randrange(3))
            else:
                text = text[:at] + "[" + text[at:]
            name = f"{how} at {at}"
        yield recipe_case(f"generated {made}: {name}", text, *FILES.items())


# --- extremes: tiny, huge and subnormal values of every number that feeds the flight dynamics ------------

EXTREMES = [5e-324, 1e-300, 1e-6, 1e6, 1e300]  # subnormal, tiny, the smallest and largest allowed, huge
EXTREMES += [-v for v in EXTREMES]
DYNAMIC = {
    **BASE, "fps": 24,
    "drones": [
        {"name": "h", "model": "hexacopter", "attitude": "dynamic", "max_tilt": 30, "attitude_jitter": 1, "rpm": 9000,
         "flight": {"points": [[-0.5, 0, 1.5], [0.5, 0.2, 1.6]], "smooth": False, "speed": 0.2, "yaw": 90}},
        {"name": "w", "model": "fixed_wing", "attitude": "dynamic",
         "flight": {"points": [[-0.5, 1, 1.5], [0, 1.5, 1.7], [0.5, 1, 1.6]], "start": 0.1, "end": 0.9,
                    "offset": [0, 0.1, 0]}},
        {"name": "e", "flight": {"encounter": {"kind": "head_on", "distance": 6, "closing_speed": 1, "lateral": 0.5,
                                               "height": 0.2}}},
        {"name": "o", "flight": {"encounter": {"kind": "orbit", "radius": 1, "speed": 1}}},
        {"name": "r", "flight": {"encounter": {"kind": "random", "extent": 1, "speed": 1}}},
        {"name": "c", "flight": {"encounter": {"kind": "altitude_change", "climb": 1, "speed": 1}}},
        {"name": "s", "flight": {"encounter": {"kind": "hover", "jitter": 0.05}}},
    ],
    "birds": [{"name": "p", "model": "pigeon", "flap_hz": 6, "flap_amplitude": 40,
               "flight": {"points": [[0, 2, 1.5], [0.3, 2, 1.5]], "smooth": False}}],
}


def extreme_cases():
    """``DYNAMIC`` with one number that reaches the flight dynamics (fps, a flyer's flight, attitude,
    propellers and wing beats) set to each of ``EXTREMES``: each must be refused in one line, or render.
    A flyer's number goes into a recipe with that flyer alone (quicker to render)."""
    numeric = [p for p in _paths(DYNAMIC) if p and p[0] in ("fps", "frames", "drones", "birds")
               and isinstance(_value(DYNAMIC, p), (int, float)) and not isinstance(_value(DYNAMIC, p), bool)]
    for path in numeric:
        for value in EXTREMES:
            recipe, at = copy.deepcopy(DYNAMIC), path
            if path[0] in ("drones", "birds"):
                recipe.update({"drones": [], "birds": [], path[0]: [recipe[path[0]][path[1]]]})
                at = (path[0], 0, *path[2:])
            _edit(recipe, at, lambda t, k: t.__setitem__(k, value))
            yield recipe_case(f"extreme {'.'.join(map(str, path))} = {value!r}", recipe)


def _value(data, path):
    for key in path:
        data = data[key]
    return data
