"""Recipe loading and validation (no rendering, no bpy)."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

from blendgen.recipe import RecipeError, load_recipe
from blendgen.recipe.yamlio import load_yaml

REPO = Path(__file__).resolve().parents[1]
DEMO = REPO / "recipes" / "demo.yaml"
YAML_FILES = sorted(p for folder in ("recipes", "trajectories", "scenes") for p in (REPO / folder).glob("*.yaml"))

MINIMAL = """\
name: t
drones:
  - name: a
    flight:
      points: [[0, 0, 1], [1, 0, 1]]
"""


def write(tmp_path, text, name="r.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def error_of(path, overrides=None) -> str:
    with pytest.raises(RecipeError) as info:
        load_recipe(path, overrides)
    text = str(info.value)
    assert "\n" not in text
    return text


# --- the demo -------------------------------------------------------------------------------

def test_demo_resolves():
    r = load_recipe(DEMO)
    json.dumps(r)  # plain JSON data
    assert set(r) == {"name", "seed", "fps", "frames", "resolution", "scene", "camera", "drones", "birds", "aircraft",
                      "render", "ground_truth", "outputs"}
    assert r["ground_truth"] == {"supersample": 1}
    assert (r["name"], r["seed"], r["fps"], r["frames"], r["resolution"]) == ("demo", 7, 24, 24, [320, 240])
    cam = r["camera"]
    assert cam["preset"] == "zed"
    assert (cam["focal_length"], cam["sensor_width"], cam["baseline"]) == (2.94, 5.376, 0.12)
    assert cam["focal_length"] / cam["sensor_width"] * 1280 == pytest.approx(700.0)
    assert cam["fov"] == pytest.approx(math.degrees(2 * math.atan(5.376 / 2 / 2.94)))
    assert cam["position"] is None and cam["look_at"] == [0, 0, 1.5]  # the observer flies, tracking a point
    assert cam["flight"]["points"] == [[0, -6.6, 1.45], [0, -6.0, 1.55]] and cam["flight"]["smooth"] is False
    assert cam["rotation"] is None and cam["clip"] == [0.05, 1000]
    assert r["scene"] == {"kind": "field", "objects": [], "ground_size": 200, "time_of_day": None,
                          "sun_elevation": 40, "sun_azimuth": 135, "sun_strength": 3.0, "sky_strength": 1.0,
                          "ground_color": [0.18, 0.22, 0.12], "hdri": None, "hdri_strength": 1.0,
                          "hdri_rotation": 0.0, "hdri_ground": False, "clouds": {"cover": 0.0, "kind": "cumulus"},
                          "haze": {"visibility": None, "color": [0.78, 0.82, 0.88]}}
    assert r["render"] == {"engine": "cycles", "samples": 8, "device": "cpu", "denoise": False,
                           "persistent_data": True, "view_transform": "Standard", "exposure": 0,
                           "film_transparent": False,
                           "final": {"enabled": False, "shutter": 0.5, "noise": 0, "exposure_jitter": 0},
                           "sensor": r["render"]["sensor"]}
    assert r["render"]["sensor"]["enabled"] is False  # its defaults: tests/test_sensor.py
    assert r["outputs"].pop("preview") is False  # opt-in
    assert all(r["outputs"].values()) and len(r["outputs"]) == 13  # stereo: disparity too
    models = [d["model"] for d in r["drones"]]
    assert sorted(models) == ["large_quad", "micro_quad", "micro_quad"]
    colors = [tuple(d["color"]) for d in r["drones"]]
    assert len(set(colors)) == 3
    for d in r["drones"]:
        assert d["library"] is None and d["collection"] is None
        f = d["flight"]
        assert set(f) == {"points", "smooth", "speed", "start", "end", "easing", "profile", "yaw", "encounter", "csv"}
        assert len(f["points"]) >= 2 and all(len(p) == 3 for p in f["points"])
    # trajectory file inlined with the offset applied
    head_on = yaml.safe_load((REPO / "trajectories" / "head_on.yaml").read_text())["points"]
    alpha = r["drones"][0]["flight"]["points"]
    assert alpha == [[round(x, 9), round(y - 6, 9), round(z, 9)] for x, y, z in head_on]
    assert r["drones"][2]["flight"]["speed"] == 3.0 and r["drones"][2]["flight"]["end"] is None


def test_defaults_and_absolute_paths(tmp_path):
    (tmp_path / "traj").mkdir()
    (tmp_path / "traj" / "line.yaml").write_text("points: [[0, 0, 1], [0, 5, 1]]\nsmooth: false\n")
    (tmp_path / "models.blend").write_bytes(b"BLENDER")
    path = write(tmp_path, """\
        name: t
        camera:
          flight: {points: [[0, -9, 2], [0, -7, 2]], speed: 1}
        drones:
          - name: a
            library: models.blend
            collection: quad
            flight: {path: traj/line.yaml, offset: [1, 0, 0]}
        """)
    r = load_recipe(path)
    assert (r["seed"], r["fps"], r["frames"], r["resolution"]) == (0, 24, 24, [320, 240])
    cam = r["camera"]
    assert cam["fov"] == 60 and cam["sensor_width"] == 36
    assert cam["focal_length"] == pytest.approx(18 / math.tan(math.radians(30)))
    assert cam["baseline"] is None and cam["preset"] is None
    assert cam["position"] is None and cam["look_at"] is None  # flies, looking along its path
    assert cam["flight"]["speed"] == 1 and cam["flight"]["end"] is None
    assert r["outputs"]["disparity"] is False and r["outputs"]["stereo_matching"] is False  # mono
    assert r["outputs"]["flow"] is True
    d = r["drones"][0]
    assert d["library"] == str(tmp_path / "models.blend") and os.path.isabs(d["library"])
    assert (d["model"], d["collection"], d["rpm"], d["color"]) == (None, "quad", 9000, [0.8, 0.1, 0.1])
    assert d["flight"] == {"points": [[1, 0, 1], [1, 5, 1]], "smooth": False, "speed": None,
                           "start": 0, "end": 1, "easing": "linear", "profile": None, "yaw": None,
                           "encounter": None, "csv": None}


def test_ardrone_preset(tmp_path):
    r = load_recipe(write(tmp_path, MINIMAL + "camera: {preset: ardrone_front}\n"))
    cam = r["camera"]
    assert r["resolution"] == [1280, 720] and cam["fov"] == 92 and cam["baseline"] is None
    assert cam["focal_length"] == pytest.approx(18 / math.tan(math.radians(46)))
    r = load_recipe(write(tmp_path, MINIMAL + "resolution: [640, 360]\ncamera: {preset: ardrone_front, "
                                              "sensor_width: 6.0, baseline: 0.2}\n"))
    assert r["resolution"] == [640, 360] and r["camera"]["baseline"] == 0.2
    assert r["camera"]["focal_length"] == pytest.approx(3 / math.tan(math.radians(46)))


def test_explicit_keys_override_the_preset(tmp_path):
    cam = load_recipe(write(tmp_path, MINIMAL + "camera: {preset: zed, fov: 90, baseline: null}\n"))["camera"]
    assert cam["fov"] == 90 and cam["sensor_width"] == 5.376 and cam["baseline"] is None
    assert cam["focal_length"] == pytest.approx(5.376 / 2)
    cam = load_recipe(write(tmp_path, MINIMAL + "camera: {preset: zed, focal_length: 4}\n"))["camera"]
    assert cam["focal_length"] == 4 and cam["baseline"] == 0.12


def test_overrides(tmp_path):
    r = load_recipe(DEMO, {"frames": 3, "resolution": (64, 48), "samples": 1})
    assert (r["frames"], r["resolution"], r["render"]["samples"]) == (3, [64, 48], 1)
    r = load_recipe(write(tmp_path, MINIMAL + "camera: {preset: ardrone_front}\n"), {"resolution": [80, 60]})
    assert r["resolution"] == [80, 60]
    assert load_recipe(DEMO, {"frames": None})["frames"] == 24
    assert re.fullmatch(r".*demo\.yaml: overrides\.frames: expected an integer in \[2, 20000\], got 1", error_of(DEMO, {"frames": 1}))
    assert "overrides.resolution[0]: expected an integer in [8, 8192], got 4" in error_of(DEMO, {"resolution": [4, 4]})
    assert "overrides.sample: unknown key 'sample' (did you mean 'samples'?)" in error_of(DEMO, {"sample": 4})


# --- errors: one line naming file, line, key path and the expectation -------------------------

@pytest.mark.parametrize("extra, expected", [
    ("      sped: 2\n", r"r\.yaml:6: drones\[0\]\.flight\.sped: unknown key 'sped' \(did you mean 'speed'\?\)"),
    ("frames: many\n", r"r\.yaml:6: frames: expected an integer in \[2, 20000\], got 'many'"),
    ("fps: 1e3\n", r"r\.yaml:6: fps: expected a number in \(0, 1000\], got '1e3' \(YAML 1\.1 reads this as text.*"),
    ("resolution: [320, 4]\n", r"r\.yaml:6: resolution\[1\]: expected an integer in \[8, 8192\], got 4"),
    ("scene:\n  sun_elevation: 95\n", r"r\.yaml:7: scene\.sun_elevation: expected a number in \[-90, 90\], got 95"),
    ("scene: {kind: feild}\n", r"r\.yaml:6: scene\.kind: expected one of 'field', 'urban', 'landscape', 'lab', 'corridor', 'blend', 'empty', got 'feild' \(did you mean 'field'\?\)"),
    ("camera:\n  focal_length: 20\n  fov: 50\n",
     r"r\.yaml:8: camera\.fov: expected only one of 'focal_length' and 'fov', got both"),
    ("camera:\n  clip: [5, 1]\n", r"r\.yaml:7: camera\.clip: expected \[near, far\] with near < far, got \[5\.0, 1\.0\]"),
    ("  - name: a\n    flight: {points: [[0, 0, 1], [0, 1, 1]]}\n",
     r"r\.yaml:6: drones\[1\]\.name: expected a unique name, got 'a' \(already used by drones\[0\]\)"),
    ("  - name: b c\n    flight: {points: [[0, 0, 1], [0, 1, 1]]}\n",
     r"r\.yaml:6: drones\[1\]\.name: expected a string matching \[A-Za-z0-9_-\]\{1,64\}, got 'b c'"),
    ("  - name: b\n", r"r\.yaml:6: drones\[1\]\.flight: required key is missing"),
    ("outputs: {disparity: true}\n", r".*outputs\.disparity: expected false for a mono camera.*"),
    ("outputs:\n  on: true\n", r"r\.yaml:7: outputs\.True: keys must be strings, got True .*quote the key\)"),
    ("render: {samples: 0}\n", r"r\.yaml:6: render\.samples: expected an integer in \[1, 100000\], got 0"),
    ("seed: true\n", r"r\.yaml:6: seed: expected an integer in \[0, 2147483647\], got True"),
    ("ground_truth: {supersample: 5}\n",
     r"r\.yaml:6: ground_truth\.supersample: expected an integer in \[1, 4\], got 5"),
    ("ground_truth: {supersample: 2.0}\n",
     r"r\.yaml:6: ground_truth\.supersample: expected an integer in \[1, 4\], got 2\.0"),
    ("ground_truth: 2\n", r"r\.yaml:6: ground_truth: expected a mapping, got 2"),
])
def test_error_lines(tmp_path, extra, expected):
    text = error_of(write(tmp_path, MINIMAL + extra))
    assert re.fullmatch(r".*" + expected, text), text
    assert text.startswith(str(tmp_path / "r.yaml"))


@pytest.mark.parametrize("flight, expected", [
    ("{path: nope.yaml}", r"r\.yaml:5: drones\[0\]\.flight\.path: expected the path of an existing \.yaml or "
                          r"\.yml file, got 'nope\.yaml' \(no file .*nope\.yaml\)"),
    ("{points: [[0, 0, 1], [1, 0, 1]], path: x.yaml}",
     r"r\.yaml:5: drones\[0\]\.flight\.points: expected only one of 'path' and 'points', got both"),
    ("{points: [[0, 0, 1], [1, 0, 1]], speed: 2, end: 0.5}",
     r"r\.yaml:5: drones\[0\]\.flight\.end: expected only one of 'speed' and 'end', got both"),
    ("{speed: 2}", r"r\.yaml:5: drones\[0\]\.flight: expected one of 'path' or 'points' or "
                       r"'encounter' or 'csv', got none"),
    ("{points: [[0, 0, 1]]}", r"r\.yaml:5: drones\[0\]\.flight\.points: expected a list of at least 2 "
                              r"\[x, y, z\] points, got \[\[0, 0, 1\]\]"),
    ("{points: [[0, 0, 1], [0, 0]]}", r"r\.yaml:5: drones\[0\]\.flight\.points\[1\]: expected a list of 3 numbers, got \[0, 0\]"),
    ("{points: [[0, 0, 1], [0, 0, 1]]}", r".*flight\.points\[1\]: expected a point different from the previous one.*"),
    ("{points: [[0, 0, 1], [1, 0, 1]], start: 1.5}", r".*flight\.start: expected a number in \[0, 1\], got 1\.5"),
    ("{points: [[0, 0, 1], [1, 0, 1]], easing: ease}",
     r".*flight\.easing: expected one of 'linear', 'ease_in_out', got 'ease'"),
])
def test_flight_errors(tmp_path, flight, expected):
    path = write(tmp_path, f"name: t\ndrones:\n  - name: a\n    model: micro_quad\n    flight: {flight}\n")
    text = error_of(path)
    assert re.fullmatch(r".*" + expected, text), text


def test_library_errors(tmp_path):
    lib = "  - name: b\n    library: m.blend\n    flight: {points: [[0, 0, 1], [0, 1, 1]]}\n"
    text = error_of(write(tmp_path, MINIMAL + lib + "    collection: q\n"))
    assert re.fullmatch(r".*r\.yaml:7: drones\[1\]\.library: expected the path of an existing \.blend file, "
                        r"got 'm\.blend' \(no file .*\)", text), text
    (tmp_path / "m.blend").write_bytes(b"")
    text = error_of(write(tmp_path, MINIMAL + lib))
    assert text.endswith("r.yaml:7: drones[1].library: expected 'collection' next to 'library', got no 'collection'")
    text = error_of(write(tmp_path, MINIMAL + lib + "    collection: q\n    model: large_quad\n"))
    assert text.endswith("r.yaml:10: drones[1].model: expected only one of 'model' and 'library', got both")
    text = error_of(write(tmp_path, MINIMAL + "    collection: q\n"))
    assert text.endswith("r.yaml:6: drones[0].collection: expected 'library' next to 'collection', got no 'library'")


def test_trajectory_file_errors_point_into_it(tmp_path):
    write(tmp_path, "smooth: true\npoints:\n  - [0, 0, 1]\n  - [0, 1]\n", "bad_traj.yaml")
    text = error_of(write(tmp_path, MINIMAL.replace("points: [[0, 0, 1], [1, 0, 1]]", "path: bad_traj.yaml")))
    assert text == (f"{tmp_path / 'bad_traj.yaml'}:4: points[1]: expected a list of 3 numbers, got [0, 1] "
                    f"(referenced from {tmp_path / 'r.yaml'}:5 drones[0].flight.path)")
    write(tmp_path, "points: [[0, 0, 1], [0, 1, 1]]\nsmoth: false\n", "bad_traj.yaml")
    text = error_of(tmp_path / "r.yaml")
    assert text.startswith(f"{tmp_path / 'bad_traj.yaml'}:2: smoth: unknown key 'smoth' (did you mean 'smooth'?)")


def test_missing_recipe_and_non_mapping(tmp_path):
    assert error_of(tmp_path / "none.yaml").startswith(f"{tmp_path / 'none.yaml'}: cannot read the file")
    assert error_of(write(tmp_path, "- a\n")) == f"{tmp_path / 'r.yaml'}:1: (top level): expected a mapping (the recipe), got ['a']"
    assert error_of(write(tmp_path, "drones: []\nname: t\n")).endswith(
        "r.yaml:1: drones: expected at least one drone (or, for a sequence of negatives, a bird or an aircraft)")
    assert error_of(write(tmp_path, "seed: 1\n")).endswith("r.yaml:1: name: required key is missing")


@pytest.mark.parametrize("text, line, words", [
    ("camera:\n  position: [0, 1, 2]\n   look_at: [0, 0, 0]\n", 8, ""),
    ("camera:\n\tfov: 50\n", 7, ""),
    ("scene: {kind: field\n", None, ""),
    ("name: u\n", 6, "duplicate key 'name' (first given on line 1)"),
    ("seed: 2024-01-01\n", 6, "timestamps are not supported"),
    ("render: - 1\n", 6, ""),
    ("scene:\n  kind: \"field\" x\n", 7, ""),
])
def test_bad_yaml_syntax(tmp_path, text, line, words):
    msg = error_of(write(tmp_path, MINIMAL + text))
    assert re.fullmatch(re.escape(str(tmp_path / "r.yaml")) + r":\d+: invalid YAML: .+", msg), msg
    if line is not None:
        assert msg.startswith(f"{tmp_path / 'r.yaml'}:{line}: "), msg
    assert words in msg


# --- what the YAML reader gives ------------------------------------------------------------

@pytest.mark.parametrize("number", ["9" * 31, "-" + "9" * 31, "0x" + "F" * 26, "0b" + "1" * 100])
def test_numbers_of_more_than_30_digits_are_refused_on_their_line(tmp_path, number):
    path = tmp_path / "n.yaml"
    path.write_text(f"name: n\nseed: {number}\n")
    with pytest.raises(RecipeError, match=r"n\.yaml:2: invalid YAML: a number of more than 30 digits"):
        load_yaml(path)
    path.write_text("name: n\nseed: " + "9" * 30 + "\n")
    assert load_yaml(path)[0]["seed"] == int("9" * 30)


@pytest.mark.parametrize("path", YAML_FILES, ids=lambda p: p.name)
def test_repo_files_read_as_pyyaml_reads_them(path):
    assert load_yaml(path)[0] == yaml.safe_load(path.read_text())


TRICKY = r"""# a leading comment
---
name: "tricky \"one\"\t\u00e9\x41"   # escapes in double quotes
plain: hello world   # comment
colon_in: a:b
url: http://example.com/x#frag
hash_in: a#b
'single': 'it''s # not a comment'
quoted_keys: {"a b": 1, 'c''d': 2}
empty:
tilde: ~
nulls: [null, Null, NULL, ~]
bools: [yes, No, ON, off, true, False, TRUE]
not_bools: [y, n, tRue, nULL]
ints: [0, -1, +2, 017, 0x1F, -0b101, 1_000, 1:30, 12:30:00]
floats: [1.5, -1.5, 1., 1.0e+3, 6.8523015e+5, .5, .inf, -.Inf, 190:20:30.15, 1_0.5, +0.0]
strings: [1e3, -.5, 0o17, 1:60, 1.2.3, '1', "2.5", a b c, -x, ':y']
nested:
  - a: 1
    b: [1, [2, 3], {x: y}]
  -
    c: 2
  - - deep
    - er
  -
  - [ ]
  - {}
  -   wide: 1
      indent: 2
seq_same_indent:
- 1
- two
multi_line_flow: [
  [0, 0, 1],   # comment inside
  [1, 2, 3],
]
flow_map: {a: 1, b: [x, y], c: , "d": e}
flow_map_lines: {
  a: 1,
  b: 2
}
keys:
  "1": quoted numeric key
  key with spaces  : v
  null_value: null
...
"""


def test_tricky_document_data_and_lines(tmp_path):
    path = tmp_path / "tricky.yaml"
    path.write_text(TRICKY)
    data, lines = load_yaml(path)
    assert data == yaml.safe_load(TRICKY)
    assert data["name"] == 'tricky "one"\t\u00e9A' and data["single"] == "it's # not a comment"
    assert data["ints"] == [0, -1, 2, 15, 31, -5, 1000, 90, 45000]
    assert data["strings"][:3] == ["1e3", "-.5", "0o17"]
    assert data["nested"][5] == {} and data["nested"][3] is None
    assert lines[("nested", 2, 0)] == 23 and lines[("multi_line_flow", 1)] == 35
    assert lines[()] == 3 and lines[("keys", "null_value")] == 45


# --- in an official Blender's Python: the standard library and PyYAML -----------------------

ONLY_YAML_SCRIPT = """
import json, sys
sys.path += sys.argv[1:3]  # the repository and a folder holding only PyYAML
from blendgen.recipe import load_recipe
assert "numpy" not in sys.modules and "bpy" not in sys.modules
print(json.dumps(load_recipe(sys.argv[3], {"frames": 5})))
"""


def test_recipes_load_with_the_standard_library_and_pyyaml_only(tmp_path):
    (tmp_path / "yaml").symlink_to(Path(yaml.__file__).parent)
    proc = subprocess.run([sys.executable, "-I", "-S", "-c", ONLY_YAML_SCRIPT, str(REPO), str(tmp_path), str(DEMO)],
                          capture_output=True, text=True, timeout=60, cwd="/")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout) == load_recipe(DEMO, {"frames": 5})


def test_scene_description_file_resolves_like_the_inline_mapping(tmp_path):
    import shutil

    shutil.copy(REPO / "scenes" / "lab.yaml", tmp_path / "lab.yaml")
    inline = yaml.safe_load((REPO / "scenes" / "lab.yaml").read_text())
    from_file = write(tmp_path, MINIMAL.replace("name: t", "name: t\nscene: lab.yaml"))
    (tmp_path / "inline").mkdir()
    in_line = write(tmp_path / "inline", MINIMAL.replace("name: t", "name: t\nscene: " + json.dumps(inline)))
    assert load_recipe(from_file)["scene"] == load_recipe(in_line)["scene"]
    assert load_recipe(from_file)["scene"]["kind"] == "lab"


def test_scene_file_errors_point_into_the_scene_file(tmp_path):
    (tmp_path / "bad_scene.yaml").write_text("kind: lab\ntabels: 3\n")
    recipe = write(tmp_path, MINIMAL.replace("name: t", "name: t\nscene: bad_scene.yaml"))
    with pytest.raises(RecipeError) as error:
        load_recipe(recipe)
    line = str(error.value)
    assert line.startswith(f"{tmp_path / 'bad_scene.yaml'}:2: tabels: unknown key 'tabels' (did you mean 'tables'?)")
    assert f"referenced from {recipe}:" in line and "\n" not in line
