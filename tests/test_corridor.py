"""Corridor camera pose labels: against an independent projection of the floor centre line, and against
the painted centre line in real renders."""

import csv
import math

import cv2
import numpy as np
import pytest

from blendgen import conventions
from blendgen.export.corridor import corridor_class, corridor_pose
from conftest import blendgen, load_metadata, write_recipe

W, H = 121, 91  # odd: the principal point row cy = 45 is a pixel row
K = conventions.intrinsics(W, H, 90.0)


def camera_pose(position, pitch_down=0.0, yaw_left=0.0):
    """world_from_camera (OpenCV axes) of a camera at ``position`` looking along +y, pitched down and
    turned left (counter-clockwise seen from above) by the given degrees, as Blender's Euler XYZ does it."""
    rx, rz = math.radians(90.0 - pitch_down), math.radians(yaw_left)
    rot_x = np.array([[1, 0, 0], [0, math.cos(rx), -math.sin(rx)], [0, math.sin(rx), math.cos(rx)]])
    rot_z = np.array([[math.cos(rz), -math.sin(rz), 0], [math.sin(rz), math.cos(rz), 0], [0, 0, 1]])
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = rot_z @ rot_x, position
    return conventions.opencv_from_blender_camera(pose)


def projected_crossing(pose, K):
    """x where the projected centre line (points ahead of the camera) crosses the row cy, by sampling the
    line densely and interpolating between the two samples either side of the row; None if it does not."""
    ahead = np.sign(pose[1, 2])  # the corridor direction (+y or -y) the optical axis points along
    distances = np.geomspace(0.05, 1e7, 200001)
    points = np.stack([np.zeros_like(distances), pose[1, 3] + ahead * distances, np.zeros_like(distances)], axis=1)
    cam = conventions.world_to_camera(pose, points)
    pixels = conventions.project(K, cam[cam[:, 2] > 0])
    below = pixels[:, 1] - K[1, 2]
    change = np.nonzero(np.sign(below[:-1]) != np.sign(below[1:]))[0]
    if len(change):
        i = change[0]
        t = below[i] / (below[i] - below[i + 1])
        return pixels[i, 0] + t * (pixels[i + 1, 0] - pixels[i, 0])
    if abs(below[-1]) < 1e-3:  # level: the line reaches the row only at its vanishing point
        return pixels[-1, 0]
    return None


POSES = {  # name: (lateral offset m, yaw left deg), the camera 1 m above the floor
    "centred_straight": (0.0, 0.0), "offset_straight": (0.6, 0.0),
    "centred_yawed": (0.0, 20.0), "offset_yawed": (-0.5, -15.0),
}


@pytest.mark.parametrize("pitch", [0.0, 12.0, 25.0])
@pytest.mark.parametrize("name", POSES)
def test_crossing_is_the_projection_of_the_centre_line(name, pitch):
    offset, yaw_left = POSES[name]
    pose = camera_pose([offset, -5.0, 1.0], pitch, yaw_left)
    lateral, yaw, crossing = corridor_pose(pose, K)
    assert lateral == pytest.approx(offset) and yaw == pytest.approx(-yaw_left)  # right = positive
    assert crossing == pytest.approx(projected_crossing(pose, K), abs=1e-3)
    if name == "centred_straight":
        assert crossing == pytest.approx(K[0, 2])  # the image centre, as in the paper


def test_signs_classes_and_no_crossing():
    # to the right of the line and turned right: the line appears left of the centre
    lateral, yaw, crossing = corridor_pose(camera_pose([0.5, 0, 1], 15, -20), K)
    assert lateral > 0 and yaw > 0 and crossing < K[0, 2]
    assert corridor_class(lateral, yaw, 2.4) == ("right", "yawed_right")
    assert corridor_class(-0.3, -5.0, 2.4) == ("centre", "straight")
    assert corridor_class(-0.5, -11.0, 2.4) == ("left", "yawed_left")
    # looking back down the corridor (-y): offsets and yaws are relative to that direction
    back = camera_pose([0.5, 0, 1], 15, 180 + 20)
    lateral, yaw, crossing = corridor_pose(back, K)
    assert lateral == pytest.approx(-0.5) and yaw == pytest.approx(-20)
    assert crossing == pytest.approx(projected_crossing(back, K), abs=1e-3)
    # pitched up: the visible line stays below the horizon and never reaches the row cy
    assert math.isnan(corridor_pose(camera_pose([0, 0, 1], -10, 0), K)[2])


def yellow_centre(image, row):
    """Sub-pixel x of the painted (yellow) line in one image row: the yellowness centroid of the run of
    pixels around its peak (brown doors and grey walls score low: yellowness = min(R, G) - B)."""
    bgr = image[row].astype(float)
    yellow = np.clip(np.minimum(bgr[:, 2], bgr[:, 1]) - bgr[:, 0] - np.median(bgr[:, 1] - bgr[:, 0]), 0, None)
    peak = int(np.argmax(yellow))
    lo = hi = peak
    while lo > 0 and yellow[lo - 1] > 0.2 * yellow[peak]:
        lo -= 1
    while hi < len(yellow) - 1 and yellow[hi + 1] > 0.2 * yellow[peak]:
        hi += 1
    columns = np.arange(lo, hi + 1)
    return float((yellow[columns] * columns).sum() / yellow[columns].sum())


@pytest.mark.render
@pytest.mark.parametrize("yaw_left", [0.0, 12.0])
def test_labels_match_projection_and_painted_line(tmp_path, yaw_left):
    """Centred then offset camera (two frames), straight or yawed, pitched down 20 deg."""
    recipe = {
        "name": "corridor_check", "seed": 4, "frames": 2, "resolution": [W, H],
        "scene": {"kind": "corridor", "width": 2.4, "line_width": 0.12},
        "camera": {"fov": 70, "rotation": [70, 0, yaw_left],
                   "flight": {"points": [[0.0, -10, 1.0], [0.55, -10, 1.0]], "smooth": False}},
        "drones": [{"name": "far", "flight": {"points": [[0.8, 15, 2.2], [0.8, 14, 2.2]]}}],
        "render": {"samples": 32},  # few samples leave yellow specks of noise that can outshine the line
        "outputs": {"flow": False, "coco": False, "yolo": False, "mot": False, "visdrone": False},
    }
    out = tmp_path / "out"
    blendgen("render", write_recipe(tmp_path, recipe), "-o", out)
    meta = load_metadata(out / "renders" / "corridor_check")
    K_meta = np.array(meta["intrinsics"]["left"])
    cy = int(K_meta[1, 2])
    assert cy == K_meta[1, 2]
    with open(out / "training" / "corridor" / "corridor_check.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [r["position"] for r in rows] == ["centre", "right"]
    assert {r["heading"] for r in rows} == {"yawed_left" if yaw_left > 10 else "straight"}
    for index, row in enumerate(rows):
        pose = np.array(meta["frames"][index]["cameras"]["left"]["world_from_camera"])
        crossing = float(row["crossing_x"])
        assert crossing == pytest.approx(projected_crossing(pose, K_meta), abs=0.01)
        assert 5 < crossing < W - 5
        image = cv2.imread(str(out / "training" / "clean" / "corridor_check" / f"frame_{index + 1:04d}.png"))
        painted = np.mean([yellow_centre(image, r) for r in (cy - 1, cy, cy + 1)])  # the line is straight
        assert abs(painted - crossing) <= 1.0, (index, painted, crossing)
