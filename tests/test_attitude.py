"""Flight attitude from dynamics: a multirotor tilts into its acceleration by atan(a / g), a level one stays
upright, a fixed-wing banks by atan(v w / g) in a turn; in the metadata, in the evaluated scene.blend and in
the flow of the tilted bodies (every pixel, boundaries included, against their rigid motion)."""

import math

import cv2
import numpy as np
import pytest

from analytic import predicted_flow
from blendgen import conventions
from blendgen.blender.attitude import GRAVITY, derivatives, rotations
from blendgen.export.samples import read_samples
from blendgen.export.source import RenderedSequence
from conftest import blendgen, tiny_recipe, write_recipe

FPS, FRAMES = 8, 4
ACCELERATION = 4.0  # m/s^2 along +x, from rest
RADIUS, SPEED = 20.0, 10.0  # the fixed-wing's circle


def tilt(rotation):
    return math.degrees(math.acos(np.clip(np.asarray(rotation)[2, 2], -1, 1)))


def test_derivatives_are_exact_for_constant_acceleration_at_every_frame():
    t = np.arange(6) / FPS
    positions = np.stack([0.5 * 3.0 * t**2 + t, 2 * t, np.full_like(t, 1.5)], axis=1)
    velocity, acceleration = derivatives(positions, FPS)
    assert np.allclose(acceleration, [3.0, 0, 0]) and np.allclose(velocity[:, 0], 3.0 * t + 1)
    assert np.allclose(derivatives(positions[:3], FPS)[1], [3.0, 0, 0])
    assert np.allclose(derivatives(positions[:2], FPS)[1], 0)  # two frames: no acceleration to see


def test_thrust_tilts_into_the_acceleration_keeps_the_heading_and_its_limit():
    t = np.arange(5) / FPS
    positions = np.stack([np.zeros_like(t), 0.5 * 5.0 * t**2, np.ones_like(t)], axis=1)  # along +y
    upright = rotations("thrust", positions, [(0, 1, 0)] * 5, None, FPS, 45, 0, "s")
    for r in upright:
        assert tilt(r) == pytest.approx(math.degrees(math.atan(5.0 / GRAVITY)), abs=1e-6)
        assert r[1, 2] > 0 and abs(r[0, 1]) < 1e-9  # nose down, leaning forward; still heading +y
    yawed = rotations("thrust", positions, [(0, 1, 0)] * 5, [90.0] * 5, FPS, 45, 0, "s")
    assert yawed[0][:2, 1] / np.linalg.norm(yawed[0][:2, 1]) == pytest.approx([-1, 0])  # nose along -x (yaw 90)
    assert tilt(yawed[0]) == pytest.approx(tilt(upright[0]))
    hard = rotations("thrust", positions * 10, [(0, 1, 0)] * 5, None, FPS, 30, 0, "s")
    assert [tilt(r) for r in hard] == pytest.approx([30] * 5)
    for r in [*upright, *yawed, *hard]:
        assert np.allclose(r @ r.T, np.eye(3)) and np.linalg.det(r) == pytest.approx(1)


def test_jitter_wobbles_within_its_amplitude_and_is_seeded():
    positions = [(0.01 * k, 0, 1) for k in range(48)]
    calm = rotations("thrust", positions, [(1, 0, 0)] * 48, None, 24, 45, 0, "s")
    shaken = rotations("thrust", positions, [(1, 0, 0)] * 48, None, 24, 45, 3, "s")
    angles = [math.degrees(math.acos(np.clip((np.trace(a.T @ b) - 1) / 2, -1, 1))) for a, b in zip(calm, shaken)]
    assert 0.5 < max(angles) <= 3 * math.sqrt(3)
    assert np.array_equal(shaken, rotations("thrust", positions, [(1, 0, 0)] * 48, None, 24, 45, 3, "s"))
    assert not np.allclose(shaken, rotations("thrust", positions, [(1, 0, 0)] * 48, None, 24, 45, 3, "t"))


def test_a_level_circle_banks_by_atan_v_omega_over_g():
    omega = SPEED / RADIUS
    t = np.arange(6) / FPS
    positions = np.stack([RADIUS * np.cos(omega * t), RADIUS * np.sin(omega * t), np.full_like(t, 30)], axis=1)
    for r, angle in zip(rotations("bank", positions, [(0, 1, 0)] * 6, None, FPS, 60, 0, "s"), omega * t):
        assert math.degrees(math.asin(r[2, 0])) == pytest.approx(math.degrees(math.atan(SPEED * omega / GRAVITY)),
                                                                  abs=0.1)  # right wing up: a left turn
        assert r[:, 1] == pytest.approx([-math.sin(angle), math.cos(angle), 0], abs=1e-3)  # nose along the velocity


@pytest.fixture(scope="module")
def attitude_render(tmp_path_factory):
    folder = tmp_path_factory.mktemp("attitude")
    rows = [f"{k / FPS},{-0.8 + 0.5 * ACCELERATION * (k / FPS) ** 2},2.5,1.9" for k in range(FRAMES)]
    (folder / "accelerating.csv").write_text("time,x,y,z\n" + "\n".join(rows) + "\n")
    quad = {"model": "camera_quad", "rpm": 6000}
    drones = [
        {"name": "tilted", **quad, "flight": {"csv": "accelerating.csv"}},
        {"name": "upright", **quad, "attitude": "level", "flight": {"csv": "accelerating.csv", "offset": [0, 0, -0.9]}},
        {"name": "wobbly", **quad, "attitude_jitter": 8,
         "flight": {"points": [[-0.5, 2.5, 1.4], [-0.3, 2.5, 1.4]], "smooth": False}},
        {"name": "plane", "model": "fixed_wing", "max_tilt": 60,
         "flight": {"encounter": {"kind": "orbit", "distance": 5 + RADIUS, "height": 5, "radius": RADIUS,
                                "speed": SPEED}}},
    ]
    wall = {"shape": "plane", "size": [30, 20, 0], "position": [0, 10, 1.5], "rotation": [90, 0, 0]}
    recipe = tiny_recipe(name="attitude", fps=FPS, frames=FRAMES, resolution=[160, 120], render={"samples": 1},
                         scene={"kind": "empty", "objects": [wall]}, drones=drones,
                         camera={"fov": 60, "position": [0, 0, 2.4], "look_at": [0, 4, 1.4]},
                         outputs={"backward_flow": False, "coco": False, "yolo": False, "mot": False,
                                  "visdrone": False, "localisation": False})
    blendgen("render", write_recipe(folder, recipe), "-o", folder / "out")
    return folder / "out", RenderedSequence.load(folder / "out" / "renders" / "attitude")


def states(seq, name):
    drone = next(d for d in seq.metadata["drones"] if d["name"] == name)
    return [next(s for s in f["drones"] if s["id"] == drone["id"]) for f in seq.metadata["frames"]]


@pytest.mark.render
def test_a_multirotor_tilts_by_atan_a_over_g_and_a_level_one_stays_upright(attitude_render):
    _, seq = attitude_render
    expected = math.degrees(math.atan(ACCELERATION / GRAVITY))
    for state in states(seq, "tilted"):
        pose = np.asarray(state["world_from_body"])
        assert tilt(pose) == pytest.approx(expected, abs=0.5)
        assert pose[0, 2] > 0.3 and abs(pose[1, 2]) < 1e-4  # leaning towards +x, where it accelerates
    for state in states(seq, "upright"):
        assert np.asarray(state["world_from_body"])[:3, 2] == pytest.approx([0, 0, 1], abs=1e-6)


@pytest.mark.render
def test_the_saved_scene_holds_the_same_tilted_poses(attitude_render):
    import bpy

    _, seq = attitude_render
    bpy.ops.wm.open_mainfile(filepath=str(seq.directory / "scene.blend"))
    scene = bpy.context.scene
    for frame, (tilted, upright) in enumerate(zip(states(seq, "tilted"), states(seq, "upright")), start=1):
        scene.frame_set(frame)
        pose = np.array(bpy.data.objects["drone_tilted"].matrix_world)
        assert tilt(pose) == pytest.approx(math.degrees(math.atan(ACCELERATION / GRAVITY)), abs=0.5)
        assert np.allclose(pose, tilted["world_from_body"], atol=1e-5)
        assert np.allclose(np.array(bpy.data.objects["drone_upright"].matrix_world), upright["world_from_body"],
                           atol=1e-5)


@pytest.mark.render
def test_a_fixed_wing_banks_by_atan_v_omega_over_g_in_a_circle(attitude_render):
    _, seq = attitude_render
    expected = math.degrees(math.atan(SPEED * (SPEED / RADIUS) / GRAVITY))
    frames = states(seq, "plane")
    for state in frames:
        pose = np.asarray(state["world_from_body"])
        assert math.degrees(math.asin(pose[2, 0])) == pytest.approx(expected, abs=0.5)  # right wing up: left turn
        assert abs(pose[2, 1]) < 1e-3  # the nose level, along the circle
    velocity = np.asarray(frames[1]["world_from_body"])[:3, 3] - np.asarray(frames[0]["world_from_body"])[:3, 3]
    assert np.dot(velocity, np.asarray(frames[0]["world_from_body"])[:3, 1]) > 0.99 * np.linalg.norm(velocity)


@pytest.mark.render
def test_flow_on_tilted_and_wobbling_bodies_is_their_rigid_motion_at_every_pixel(attitude_render):
    out, seq = attitude_render
    drone_of, _ = seq.object_tables
    ids = {d["name"]: d["id"] for d in seq.metadata["drones"]}
    wobble = [np.asarray(s["world_from_body"])[:3, :3] for s in states(seq, "wobbly")]
    assert max(math.degrees(math.acos((np.trace(a.T @ b) - 1) / 2)) for a, b in zip(wobble, wobble[1:])) > 0.5
    for index in range(seq.frame_count - 1):
        samples, _ = read_samples(seq, "left", index, with_flow=False)
        exported = cv2.readOpticalFlow(str(out / "training" / "flow" / "attitude" /
                                           f"{conventions.frame_name(index + 1)}.flo"))
        error = np.linalg.norm(exported - predicted_flow(seq, samples.depth, samples.objects, index, index + 1),
                               axis=-1)
        for name in ("tilted", "wobbly"):
            body = drone_of[samples.objects] == ids[name]
            edge = body & (cv2.erode(body.astype(np.uint8), np.ones((3, 3), np.uint8)) == 0)
            assert body.sum() > 100 and edge.sum() > 40, (name, body.sum(), edge.sum())
        assert error.max() < 0.05  # every pixel, the tilted bodies' boundaries included
