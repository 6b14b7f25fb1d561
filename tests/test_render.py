"""Rendering a recipe with the real bpy: passes, instance ids, linked drones, flight, propellers."""

import math

import numpy as np
import pytest

from blendgen import conventions
from blendgen.exr import read_passes
from conftest import drone_ids, load_metadata

pytestmark = pytest.mark.render


def test_every_frame_has_both_views_with_beauty_and_data_layers_and_png(tiny_render):
    import OpenEXR

    _, render_dir = tiny_render
    meta = load_metadata(render_dir)
    assert meta["views"] == ["left", "right"] and meta["baseline"] == pytest.approx(0.12)
    for frame in range(1, meta["frame_count"] + 1):
        for view in ("left", "right"):
            stem = render_dir / view / conventions.frame_name(frame)
            exr = OpenEXR.File(str(stem.with_suffix(".exr")), separate_channels=True)
            types = {name: channel.pixels.dtype for part in exr.parts for name, channel in part.channels.items()}
            assert types["beauty.Combined.R"] == np.float16  # the image; the data passes in full float:
            assert {t for n, t in types.items() if n.startswith("data.") and ".Combined." not in n} == {
                np.dtype(np.float32)}
            passes = read_passes(stem.with_suffix(".exr"))
            assert passes.vector.shape == (120, 160, 4)
            assert passes.depth.shape == passes.index.shape == (120, 160)
            assert stem.with_suffix(".png").stat().st_size > 0


def test_instance_ids_distinct_stable_and_listed(tiny_render):
    _, render_dir = tiny_render
    meta = load_metadata(render_dir)
    ids = {d["name"]: d["id"] for d in meta["drones"]}
    models = {d["name"]: d["model"] for d in meta["drones"]}
    assert models["alpha"] == models["bravo"] == "micro_quad" and ids["alpha"] != ids["bravo"]
    K = np.array(meta["intrinsics"]["left"])
    for frame in meta["frames"]:
        index = drone_ids(render_dir, frame["frame"])
        assert set(np.unique(index)) <= {0, *ids.values()}
        for drone in frame["drones"]:
            # the drone origin (inside its body) projects onto that drone's own id, every frame
            x, y = conventions.project(K, np.array([drone["position"]]))[0]
            assert index[round(y), round(x)] == drone["id"], (frame["frame"], drone["id"])


def _open_scene(render_dir):
    import bpy

    bpy.ops.wm.open_mainfile(filepath=str(render_dir / "scene.blend"))
    return bpy


def _wrap(angle):
    """Angle(s) wrapped to [-pi, pi)."""
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi


def _propellers(root, drone):
    return [o for o in root.children_recursive if o.override_library
            and o.override_library.reference.name in drone["propellers"]]


def test_saved_blend_links_drones_and_keys_flight_and_cyclic_propellers(tiny_render):
    _, render_dir = tiny_render
    bpy = _open_scene(render_dir)
    from blendgen.blender.compat import fcurves

    meta = load_metadata(render_dir)
    assert [lib.filepath for lib in bpy.data.libraries] == ["//drones.blend"]
    indices = {(o["drone"], o["part"]): o["index"] for o in meta["objects"]}
    assert sorted(indices.values()) == list(range(1, len(indices) + 1))  # one Object Index per part
    for drone in meta["drones"]:
        root = bpy.data.objects[f"drone_{drone['name']}"]
        for part in drone["parts"]:
            obj = next(o for o in root.children_recursive if o.override_library
                       and o.override_library.reference.name == part)
            assert obj.data.library is not None and obj.pass_index == indices[drone["id"], part]
        spinning = {o["part"] for o in meta["objects"] if o["drone"] == drone["id"] and o["propeller"]}
        assert spinning == set(drone["propellers"])
        follow = root.constraints["Follow Path"]
        assert follow.use_fixed_location
        offsets = [c for c in fcurves(root) if c.data_path == 'constraints["Follow Path"].offset_factor']
        assert len(offsets) == 1 and len(offsets[0].keyframe_points) == 2
        props = _propellers(root, drone)
        assert len(props) == 4
        for prop in props:
            (curve,) = fcurves(prop)
            (cycles,) = curve.modifiers
            assert cycles.type == "CYCLES"
            assert cycles.mode_before == cycles.mode_after == "REPEAT_OFFSET"


def test_propeller_angle_advances_at_rpm_past_the_keyed_range(tiny_render):
    recipe_path, render_dir = tiny_render
    bpy = _open_scene(render_dir)
    from blendgen.blender.compat import fcurves

    meta = load_metadata(render_dir)
    spins = set()
    for drone, spec in zip(meta["drones"], meta["recipe"]["drones"]):
        step = 2 * math.pi * spec["rpm"] / 60 / meta["fps"]  # rad per frame
        root = bpy.data.objects[f"drone_{drone['name']}"]
        for prop in _propellers(root, drone):
            (curve,) = fcurves(prop)
            keyed_end = curve.keyframe_points[-1].co.x
            frames = np.arange(1, 400)
            assert frames[-1] > keyed_end + 100
            angles = np.array([curve.evaluate(f) for f in frames])
            spin = np.sign(angles[1] - angles[0])
            # orientation is what counts (the float32 cycle arithmetic may land a whole turn off),
            # to float32 precision of the accumulated angle
            expected = spin * step * (frames - 1)
            error = _wrap(angles - angles[0] - expected)
            assert (np.abs(error) <= 1e-6 * np.abs(expected) + 1e-5).all()
            spins.add(spin)
        # the metadata's angles advance the same way
        angles = np.array([f["drones"][drone["id"] - 1]["propeller_angles"] for f in meta["frames"]])
        assert ((angles >= 0) & (angles < 2 * math.pi)).all()
        assert np.allclose(np.abs(_wrap(np.diff(angles, axis=0))), abs(_wrap(step)), atol=1e-4)
    assert spins == {-1.0, 1.0}  # adjacent propellers counter-rotate


def _arc_point(polyline, fraction):
    segments = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
    along = np.concatenate([[0], np.cumsum(segments)])
    target = fraction * along[-1]
    return np.array([np.interp(target, along, polyline[:, axis]) for axis in range(3)])


def test_drone_position_is_the_path_point(tiny_render):
    _, render_dir = tiny_render
    bpy = _open_scene(render_dir)
    from blendgen.blender.flight import path_polyline

    meta = load_metadata(render_dir)
    n = meta["frame_count"]
    specs = {d["name"]: d for d in meta["recipe"]["drones"]}
    for drone in meta["drones"]:
        flight = specs[drone["name"]]["flight"]
        polyline = np.array(flight["points"], dtype=float)
        if flight["smooth"]:
            polyline = path_polyline(bpy.data.objects[f"path_{drone['name']}"])
        length = np.linalg.norm(np.diff(polyline, axis=0), axis=1).sum()
        for frame in meta["frames"]:
            t = (frame["frame"] - 1) / (n - 1)
            if flight["speed"] is not None:
                fraction = flight["start"] + flight["speed"] * frame["time"] / length
            elif flight["easing"] == "linear":
                fraction = flight["start"] + (flight["end"] - flight["start"]) * t
            else:
                continue  # eased keys: checked at the ends below
            position = np.array(frame["drones"][drone["id"] - 1]["world_from_body"])[:3, 3]
            assert np.linalg.norm(position - _arc_point(polyline, fraction)) < 1e-3
        ends = [np.array(meta["frames"][i]["drones"][drone["id"] - 1]["world_from_body"])[:3, 3] for i in (0, -1)]
        if flight["speed"] is None:
            assert np.linalg.norm(ends[0] - _arc_point(polyline, flight["start"])) < 1e-3
            assert np.linalg.norm(ends[1] - _arc_point(polyline, flight["end"])) < 1e-3


def test_velocity_is_the_derivative_of_the_camera_frame_position(tiny_render):
    _, render_dir = tiny_render
    meta = load_metadata(render_dir)
    alpha = next(d for d in meta["drones"] if d["name"] == "alpha")
    positions = np.array([f["drones"][alpha["id"] - 1]["position"] for f in meta["frames"]])
    velocities = np.array([f["drones"][alpha["id"] - 1]["velocity"] for f in meta["frames"]])
    # alpha flies a straight line at constant speed past a still camera
    expected = np.diff(positions, axis=0).mean(axis=0) * meta["fps"]
    assert np.allclose(velocities, expected, atol=1e-3)


def test_demo_renders_every_frame_with_all_drones_in_view(tmp_path):
    from conftest import REPO, blendgen

    # full length, tiny images: the geometry (metadata) does not depend on the resolution
    blendgen("render", REPO / "recipes" / "demo.yaml", "-o", tmp_path, "--resolution", "64x48",
             "--samples", "1", "--no-export")
    render_dir = tmp_path / "renders" / "demo"
    meta = load_metadata(render_dir)
    assert meta["frame_count"] == 24 and meta["views"] == ["left", "right"] and len(meta["drones"]) == 3
    for frame in range(1, 25):
        for view in ("left", "right"):
            stem = render_dir / view / conventions.frame_name(frame)
            passes = read_passes(stem.with_suffix(".exr"))
            assert passes.vector is not None
            assert stem.with_suffix(".png").is_file()
    K = np.array(meta["intrinsics"]["left"])
    for frame in meta["frames"]:
        for drone in frame["drones"]:
            x, y = conventions.project(K, np.array([drone["position"]]))[0]
            assert 1.5 < np.linalg.norm(drone["position"]) < 7.0
            assert 0 <= x < 64 and 0 <= y < 48, (frame["frame"], drone["id"])
