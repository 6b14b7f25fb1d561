"""Encounters and recorded flights: resolved in the recipe stage, realised by the Follow Path keys."""

import csv
import json
import math
import re

import numpy as np
import pytest
from conftest import REPO, blendgen, load_metadata, write_recipe

from blendgen.recipe import RecipeError, load_recipe

CSV = REPO / "trajectories" / "recorded_flight.csv"
FPS, FRAMES = 10, 6


def recipe(name, drones, camera=None, **changes):
    data = {"name": name, "seed": 3, "fps": FPS, "frames": FRAMES, "resolution": [64, 48],
            "scene": {"kind": "empty"}, "render": {"samples": 1},
            "camera": camera or {"fov": 60, "position": [0, 0, 1.5], "look_at": [0, 10, 1.5]},
            "drones": [{"name": n, "flight": f} for n, f in drones.items()]}
    data.update(changes)
    return data


def render(tmp_path, data, export=False):
    path = write_recipe(tmp_path, data)
    blendgen("render", path, "-o", tmp_path / "out", *([] if export else ["--no-export"]))
    return load_metadata(tmp_path / "out" / "renders" / data["name"])


def track(meta, i, key="position"):
    """(frames, 3) positions of drone i: in the left camera frame, or world ("world")."""
    if key == "world":
        return np.array([np.array(f["drones"][i]["world_from_body"])[:3, 3] for f in meta["frames"]])
    return np.array([f["drones"][i][key] for f in meta["frames"]])


def closing_speed(positions):
    distance = np.linalg.norm(positions, axis=1)
    return -np.diff(distance) * FPS


def csv_position(t):
    rows = [r for r in csv.reader(CSV.open()) if r and not r[0].startswith("#")][1:]
    table = np.array(rows, dtype=float)
    return np.array([np.interp(t, table[:, 0], table[:, c]) for c in (1, 2, 3)]), np.interp(t, table[:, 0], table[:, 4])


@pytest.fixture(scope="module")
def static_observer(tmp_path_factory):
    """One render, observer at (0, 0, 1.5) looking along +y: an encounter of each kind, and a CSV path."""
    tmp = tmp_path_factory.mktemp("static")
    return render(tmp, recipe("static", {
        "head": {"encounter": {"kind": "head_on", "distance": 6, "closing_speed": 2.3, "lateral": 0.4}},
        "tail": {"encounter": {"kind": "tail_chase", "distance": 3, "speed": 1.5}},
        "climb": {"encounter": {"kind": "altitude_change", "distance": 5, "closing_speed": 1, "climb": 1.2}},
        "hover": {"encounter": {"kind": "hover", "distance": 3, "jitter": 0.05}},
        "orbit": {"encounter": {"kind": "orbit", "distance": 5, "radius": 1, "speed": 2}},
        "wander": {"encounter": {"kind": "random", "distance": 5, "speed": 2}},
        "recorded": {"csv": str(CSV), "offset": [0, 0, 0]},
    }, fps=24))  # 24 fps: the 10 Hz CSV rows are resampled


@pytest.fixture(scope="module")
def moving_observer(tmp_path_factory):
    """The observer flies forward at 1 m/s (a straight segment), looking ahead."""
    tmp = tmp_path_factory.mktemp("moving")
    camera = {"fov": 60, "flight": {"points": [[0, -2, 1.5], [0, 2, 1.5]], "smooth": False, "speed": 1.0},
              "look_at": [0, 30, 1.5]}
    return render(tmp, recipe("moving", {
        "head": {"encounter": {"kind": "head_on", "distance": 6, "closing_speed": 2.3}},
        "tail": {"encounter": {"kind": "tail_chase", "distance": 3, "closing_speed": 0.5, "height": 0.3}},
    }, camera))


@pytest.mark.render
def test_head_on_closes_at_the_requested_speed(static_observer, moving_observer):
    assert closing_speed(track(moving_observer, 0)) == pytest.approx(2.3, rel=0.05)
    assert closing_speed(track(static_observer, 0)) * 24 / FPS == pytest.approx(2.3, rel=0.05)  # at 24 fps


@pytest.mark.render
def test_tail_chase_keeps_the_target_ahead(static_observer, moving_observer):
    half_fov = math.tan(math.radians(30))
    for meta in (static_observer, moving_observer):
        p = track(meta, 1)
        assert (p[:, 2] > 0).all() and (np.abs(p[:, 0] / p[:, 2]) < half_fov).all()
        assert (np.abs(p[:, 1] / p[:, 2]) < half_fov).all()
    assert closing_speed(track(moving_observer, 1)) == pytest.approx(0.5, rel=0.05)
    world_speed = np.linalg.norm(np.diff(track(moving_observer, 1, "world"), axis=0), axis=1) * FPS
    assert world_speed == pytest.approx(0.5, rel=0.02)  # the observer's 1 m/s less the 0.5 m/s closing


@pytest.mark.render
def test_altitude_change_shows_in_camera_y(static_observer):
    y = track(static_observer, 2)[:, 1]
    assert (np.diff(y) < 0).all()  # climbing: up is -y in the camera frame
    world_z = track(static_observer, 2, "world")[:, 2]
    assert world_z[-1] - world_z[0] == pytest.approx(1.2, abs=1e-3)


def heading(nose):
    """The horizontal direction of a (tilted) nose."""
    return nose[:2] / np.linalg.norm(nose[:2])


@pytest.mark.render
def test_hover_jitters_around_its_place_facing_the_observer(static_observer):
    p = track(static_observer, 3, "world")
    assert np.abs(p - [0, 3, 1.5]).max() <= 0.05 + 1e-6 and np.ptp(p, axis=0).max() > 1e-3
    nose = np.array(static_observer["frames"][0]["drones"][3]["world_from_body"])[:3, 1]
    assert heading(nose) == pytest.approx([0, -1], abs=1e-6)  # its nose tilts with the wobble (attitude)


@pytest.mark.render
def test_orbit_and_random_fly_at_their_speed(static_observer):
    for i, radius in ((4, 1.0), (5, None)):
        p = track(static_observer, i, "world")
        step = np.linalg.norm(np.diff(p, axis=0), axis=1) * 24
        assert step == pytest.approx(2.0, rel=0.02)  # chords of 1/24 s on a smooth path
        if radius:
            assert np.linalg.norm(p[:, :2] - [0, 5], axis=1) == pytest.approx(radius, abs=1e-3)


@pytest.mark.render
def test_csv_path_is_reproduced_within_1_cm(static_observer):
    world = track(static_observer, 6, "world")
    for k, frame in enumerate(static_observer["frames"]):
        expected, yaw = csv_position(frame["time"])
        assert np.linalg.norm(world[k] - expected) < 0.01
        nose = np.array(frame["drones"][6]["world_from_body"])[:3, 1]
        assert heading(nose) == pytest.approx([-math.sin(math.radians(yaw)), math.cos(math.radians(yaw))], abs=1e-3)


@pytest.mark.render
def test_the_observer_flies_a_recorded_path(tmp_path):
    camera = {"fov": 60, "flight": {"csv": str(CSV)}}  # its yaw column turns the (level) camera
    meta = render(tmp_path, recipe("observer", {"head": {"encounter": {
        "kind": "head_on", "distance": 6, "closing_speed": 2}}}, camera))
    for frame in meta["frames"]:
        pose = np.array(frame["cameras"]["left"]["world_from_camera"])
        expected, yaw = csv_position(frame["time"])
        assert np.linalg.norm(pose[:3, 3] - expected) < 0.01
        assert pose[:3, 2] == pytest.approx([-math.sin(math.radians(yaw)), math.cos(math.radians(yaw)), 0], abs=1e-3)
    assert closing_speed(track(meta, 0)) == pytest.approx(2.0, rel=0.05)


@pytest.mark.render
def test_crossing_leaves_the_frame_and_returns(tmp_path):
    data = recipe("crossing", {
        "out": {"encounter": {"kind": "crossing", "distance": 4, "speed": 6}},
        "back": {"encounter": {"kind": "crossing", "distance": 4, "speed": 6, "direction": "left",
                               "returns": True}},
    }, fps=4, frames=7)
    render(tmp_path, data, export=True)
    labels = json.loads((tmp_path / "out" / "training" / "objects" / "crossing.json").read_text())
    truncation = {name: [o["truncation"] for o in labels["objects"] if o["name"] == name] for name in ("out", "back")}
    assert truncation["out"][0] == 0 and truncation["out"][-1] == 1
    assert truncation["back"][0] == 0 and max(truncation["back"]) == 1 and truncation["back"][-1] == 0


# --- the recipe stage (no Blender) -------------------------------------------------------------


def resolved(tmp_path, flight, **changes):
    return load_recipe(write_recipe(tmp_path, recipe("r", {"a": flight}, **changes)))["drones"][0]["flight"]


def test_encounters_resolve_to_polylines_with_a_profile(tmp_path):
    flight = resolved(tmp_path, {"encounter": {"kind": "head_on", "distance": 6, "speed": 2}})
    assert flight["smooth"] is False and flight["points"][0] == [0, 6, 1.5]
    assert flight["profile"] == pytest.approx([0.2 * k for k in range(FRAMES)])
    assert flight["encounter"]["closing_speed"] is None and flight["yaw"] is None


def test_encounters_are_placed_in_the_camera_view(tmp_path):
    camera = {"position": [1, 2, 3], "rotation": [90, 0, 90]}  # level, looking along -x
    flight = resolved(tmp_path, {"encounter": {"kind": "crossing", "distance": 4, "lateral": 1, "height": 0.5,
                                               "speed": 1}}, camera=camera)
    assert flight["points"][0] == pytest.approx([-3, 3, 3.5])  # 4 m along -x, 1 m right (+y), 0.5 m up
    assert flight["points"][-1] == pytest.approx([-3, 3 + 1 * (FRAMES - 1) / FPS, 3.5])
    with pytest.raises(RecipeError, match=r"camera\.flight\.encounter: expected points, path or csv"):
        resolved(tmp_path, {"points": [[0, 0, 0], [1, 0, 0]]},
                 camera={"flight": {"encounter": {"kind": "hover"}}})


def test_overridden_frames_give_the_profile_length(tmp_path):
    path = write_recipe(tmp_path, recipe("r", {"a": {"encounter": {"kind": "orbit", "speed": 1}}}))
    assert len(load_recipe(path, {"frames": 2})["drones"][0]["flight"]["profile"]) == 2


def test_seeded_encounters_are_deterministic_per_drone(tmp_path):
    hover = {"encounter": {"kind": "random", "speed": 1}}
    one = resolved(tmp_path, hover)
    assert resolved(tmp_path, hover) == one
    assert resolved(tmp_path, hover, seed=4) != one


def test_csv_resampling(tmp_path):
    flight = resolved(tmp_path, {"csv": str(CSV)}, fps=4)
    positions = [flight["points"][0]]
    assert positions[0] == pytest.approx(csv_position(0.0)[0].tolist())
    assert flight["yaw"] == pytest.approx([csv_position(k / 4)[1] for k in range(FRAMES)])


@pytest.mark.parametrize("flight, expected", [
    ({"encounter": {"kind": "head_on", "distance": 5}},
     r"drones\[0\]\.flight\.encounter: expected one of 'speed' or 'closing_speed', got none"),
    ({"encounter": {"kind": "head_on", "speed": 1, "radius": 2}},
     r"drones\[0\]\.flight\.encounter\.radius: unknown key 'radius' for kind 'head_on' \(it belongs to kind 'orbit'\)"),
    ({"encounter": {"kind": "spiral"}}, r"drones\[0\]\.flight\.encounter\.kind: expected one of 'head_on', .*"),
    ({"encounter": {"kind": "hover"}, "speed": 2},
     r"drones\[0\]\.flight\.speed: expected only one of 'encounter' and 'speed', got both"),
    ({"encounter": {"kind": "crossing", "speed": 0.0}},
     r"drones\[0\]\.flight\.encounter\.speed: expected a number in \(0, 1000\], got 0\.0"),
    ({"encounter": {"kind": "head_on", "closing_speed": 0}},
     r"drones\[0\]\.flight\.encounter: expected a flight that moves \(every position is the same\)"),
])
def test_encounter_errors(tmp_path, flight, expected):
    with pytest.raises(RecipeError) as info:
        resolved(tmp_path, flight)
    assert re.fullmatch(r".*r\.yaml:\d+: " + expected, str(info.value)), str(info.value)


@pytest.mark.parametrize("text, expected", [
    ("t,x,y,z\n0,0,0,0\n1,1,0,0\n", r"bad\.csv:1: expected the header row time,x,y,z or time,x,y,z,yaw, got 't,x,y,z'"),
    ("time,x,y,z\n0,0,0,0\n0.5,a,0,0\n", r"bad\.csv:3: expected 4 numbers \(time,x,y,z\), got '0\.5,a,0,0'"),
    ("time,x,y,z\n0,0,0,0\n0,1,0,0\n", r"bad\.csv:3: expected a time after 0 s, got 0"),
    ("time,x,y,z\n0,0,0,0\n0.1,1,0,0\n", r"bad\.csv: expected rows covering the sequence's 0\.5 s, got 0\.1 s"),
])
def test_csv_errors(tmp_path, text, expected):
    (tmp_path / "bad.csv").write_text(text)
    with pytest.raises(RecipeError) as info:
        resolved(tmp_path, {"csv": "bad.csv"})
    assert re.fullmatch(r".*" + expected + r" \(referenced from .*r\.yaml:\d+ drones\[0\]\.flight\.csv\)",
                                      str(info.value)), str(info.value)


@pytest.mark.render
def test_path_lengths_checked_before_blender_are_the_lengths_blender_evaluates():
    import random

    import bpy

    from blendgen.blender import flight
    from blendgen.recipe.paths import path_length

    bpy.ops.wm.read_factory_settings(use_empty=True)
    rng = random.Random(3)
    for k in range(20):
        points = [[rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(0, 3)] for _ in range(rng.randint(2, 6))]
        if k % 4 == 0:  # a very short segment: Blender's 5:1 handle clamp
            points[1] = [points[0][0] + 0.01, points[0][1], points[0][2]]
        for smooth in (True, False):
            curve = flight.make_path(f"p{k}{smooth}", points, smooth, bpy.context.scene.collection)
            assert path_length(points, smooth) == pytest.approx(flight.path_length(curve), rel=1e-6, abs=1e-5)  # float32
    bpy.ops.wm.read_factory_settings(use_empty=True)
