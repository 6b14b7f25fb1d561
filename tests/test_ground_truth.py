"""Every label type against analytic geometry, on real Cycles renders of tiny analytic scenes.

Flow is checked at every pixel against the projection of the known motion: each pixel's surface point
(back-projected with the planar depth, itself checked against a plane at a known distance) moved with
the known poses of its part and the camera from the metadata, and projected again
(tests/analytic.py). test_exact_ground_truth.py checks the hard pixels of fast small drones.
"""

import json
import math

import cv2
import numpy as np
import pytest

from blendgen import conventions
from analytic import predicted_flow
from blendgen.exr import read_passes
from blendgen.export.samples import read_samples
from blendgen.export.source import RenderedSequence
from blendgen.formats.dpt import read_dpt
from blendgen.formats.pfm import read_pfm
from blendgen.formats.sintel_disparity import read_sintel_disparity
from conftest import blendgen, load_metadata, tiny_recipe, write_recipe
from targets import write_target_library

pytestmark = pytest.mark.render

FACING_CAMERA = [90, 0, 0]  # a plane's normal (local +z) turned to world -y, towards a camera looking +y


def panel(position, size, **extra):
    return {"shape": "plane", "size": [*size, 0], "position": position, "rotation": FACING_CAMERA, **extra}


def render(tmp_path, recipe, export=True):
    path = write_recipe(tmp_path, recipe)
    blendgen("render", path, "-o", tmp_path / "out", *([] if export else ["--no-export"]))
    return tmp_path / "out", tmp_path / "out" / "renders" / recipe["name"]


def target(name, points, library, **flight):
    return {"name": name, "library": str(library), "collection": "target", "rpm": 0,
            "flight": {"points": points, "smooth": False, **flight}}


def check_flow(out, render_dir):
    """The exported flow of every pixel, object edges included, equals the motion of its surface point."""
    seq = RenderedSequence.load(render_dir)
    name = seq.name
    for index in range(seq.frame_count):
        samples, _ = read_samples(seq, "left", index, with_flow=False)
        assert np.isfinite(samples.depth).sum() > 500
        for product, to_index in (("flow", index + 1), ("flow_backward", index - 1)):
            path = out / "training" / product / name / f"{conventions.frame_name(index + 1)}.flo"
            if not 0 <= to_index < seq.frame_count:
                assert not path.exists()  # unknown: no file, NaN in flow_npy
                continue
            exported = cv2.readOpticalFlow(str(path))
            truth = predicted_flow(seq, samples.depth, samples.objects, index, to_index)
            epe = np.linalg.norm(exported - truth, axis=-1)
            assert np.linalg.norm(truth, axis=-1).max() > 1.0  # the scene really moves
            assert epe.max() < 0.05, (product, index + 1, epe.max())
    last = np.load(out / "training" / "flow_npy" / name / f"{conventions.frame_name(seq.frame_count)}.npy")
    assert np.isnan(last[..., :2]).all()  # the last frame's forward flow is unknown


def test_flow_objects_moving_horizontally_and_vertically_camera_still(tmp_path):
    library = write_target_library(tmp_path / "target.blend")
    recipe = tiny_recipe(
        name="still", frames=3, resolution=[160, 120], render={"samples": 1},
        scene={"kind": "empty", "objects": [panel([0, 4, 1.5], [12, 8], texture="noise")]},
        camera={"fov": 60, "position": [0, -4, 1.5], "look_at": [0, 0, 1.5]},
        drones=[target("horizontal", [[-1.6, 0, 1.5], [-0.8, 0, 1.5]], library),
                target("vertical", [[1.1, 0.5, 0.8], [1.1, 0.5, 1.6]], library)])
    out, render_dir = render(tmp_path, recipe)
    check_flow(out, render_dir)


def test_flow_camera_moving_and_rotating_with_sky(tmp_path):
    library = write_target_library(tmp_path / "target.blend")
    recipe = tiny_recipe(
        name="moving", frames=3, resolution=[160, 120], render={"samples": 1},
        scene={"kind": "empty", "objects": [panel([0, 4, 0.6], [12, 2.4], texture="noise")]},
        # forward, rising and yawing right along an arc; the panel leaves sky above it
        camera={"fov": 60, "flight": {"points": [[-0.2, -5, 1.4], [0.0, -4.5, 1.5], [0.3, -4.0, 1.6]]}},
        drones=[target("spinner", [[-1.0, 1.0, 1.4], [0.0, 0.2, 1.6], [1.0, 1.0, 1.5]], library, smooth=True)])
    out, render_dir = render(tmp_path, recipe)
    meta = load_metadata(render_dir)
    check_flow(out, render_dir)
    # sky: no geometry, so the exported flow must be the rotation-induced flow at infinity (or invalid)
    passes = read_passes(render_dir / "left" / "frame_0001.exr")
    sky = ~np.isfinite(passes.depth)
    assert sky.sum() > 1000
    K = np.array(meta["intrinsics"]["left"])
    r1, r2 = (np.array(meta["frames"][i]["cameras"]["left"]["world_from_camera"])[:3, :3] for i in (0, 1))
    h, w = sky.shape
    rays = conventions.pixel_rays(K, w, h).reshape(-1, 3) @ (r2.T @ r1).T
    truth = (conventions.project(K, rays).reshape(h, w, 2)
             - np.stack(np.meshgrid(np.arange(w), np.arange(h)), -1))
    assert np.abs(truth[sky]).max() > 1.0  # the camera really rotates
    exported = cv2.readOpticalFlow(str(out / "training" / "flow" / "moving" / "frame_0001.flo"))
    invalid = cv2.imread(str(out / "training" / "invalid" / "moving" / "frame_0001.png"), cv2.IMREAD_GRAYSCALE) > 0
    valid_sky = sky & ~invalid
    assert np.allclose(exported[valid_sky], truth[valid_sky], atol=1e-3)
    assert (np.abs(exported[sky & invalid]) > 1e9).all()


@pytest.fixture(scope="module")
def plane_at_5m(tmp_path_factory):
    tmp_path = tmp_path_factory.mktemp("plane")
    recipe = tiny_recipe(
        name="plane", frames=2, resolution=[160, 120], render={"samples": 4},
        scene={"kind": "empty", "objects": [panel([0, 5, 1.5], [30, 30], texture="noise", texture_scale=3)]},
        camera={"fov": 60, "baseline": 0.12, "position": [0, 0, 1.5], "look_at": [0, 5, 1.5]},
        drones=[{"name": "away", "flight": {"points": [[0, -3, 1], [0.1, -3, 1]]}}],  # behind the camera
        outputs={"radial_depth": True})
    return render(tmp_path, recipe)


def test_planar_and_radial_depth_of_a_plane_at_known_distance(plane_at_5m):
    out, render_dir = plane_at_5m
    meta = load_metadata(render_dir)
    K = np.array(meta["intrinsics"]["left"])
    planar = read_dpt(out / "training" / "depth" / "plane" / "frame_0001.dpt")
    radial = read_dpt(out / "training" / "depth_radial" / "plane" / "frame_0001.dpt")
    h, w = planar.shape
    for r, c in ((h // 2, w // 2), (0, 0), (0, w - 1), (h - 1, 0), (h - 1, w - 1)):
        ray = np.array([(c - K[0, 2]) / K[0, 0], (r - K[1, 2]) / K[1, 1], 1.0])
        assert planar[r, c] == pytest.approx(5.0, rel=1e-4)
        assert radial[r, c] == pytest.approx(5.0 * np.linalg.norm(ray), rel=1e-4)


def test_ground_truth_disparity_is_the_actual_left_right_shift(plane_at_5m):
    out, render_dir = plane_at_5m
    meta = load_metadata(render_dir)
    f, baseline = meta["intrinsics"]["left"][0][0], meta["baseline"]
    disparity = read_sintel_disparity(out / "training" / "disparities" / "plane" / "frame_0001.png")
    assert np.allclose(disparity, f * baseline / 5.0, atol=2 ** -13)
    assert np.allclose(read_pfm(out / "training" / "disparities_pfm" / "plane" / "frame_0001.pfm"),
                       f * baseline / 5.0, atol=1e-4)
    left, right = (cv2.imread(str(render_dir / v / "frame_0001.png"), cv2.IMREAD_GRAYSCALE).astype(np.float64)
                   for v in ("left", "right"))
    # the right image shows every point d pixels further left: find the shift that best maps left onto right
    shifts = np.arange(0.0, 8.0, 0.05)
    errors = [np.abs(cv2.warpAffine(left, np.float32([[1, 0, -d], [0, 1, 0]]), left.shape[::-1],
                                    flags=cv2.INTER_CUBIC) - right)[:, 10:-10].mean() for d in shifts]
    assert shifts[int(np.argmin(errors))] == pytest.approx(f * baseline / 5.0, abs=0.15)
    sgbm = read_pfm(out / "training" / "disparities_sgbm" / "plane" / "frame_0001.pfm")
    matched = sgbm[sgbm > 0]
    assert matched.size > 0.5 * sgbm.size and np.median(matched) == pytest.approx(f * baseline / 5.0, abs=0.5)


def _corners(box):
    x, y, w, h = box
    return [x, y, x + w, y + h]


def _objects(out, seq):
    return json.loads((out / "training" / "objects" / f"{seq}.json").read_text())["objects"]


def test_boxes_truncation_and_occlusion(tmp_path):
    # camera at the origin looking +y, f = 80 / tan(30 deg) px at 160 px wide
    f, cx = 80 / math.tan(math.radians(30)), (160 - 1) / 2
    plate = write_target_library(tmp_path / "plate.blend", size=(0.8, 0.01, 0.8))  # faces the camera

    def hover(name, x, y, z, **extra):
        return {"rpm": 0, **extra, "name": name, "flight": {"points": [[x, y, z], [x, y + 1e-3, z]]}}

    def plate_at(name, x, y, z):
        return hover(name, x, y, z, library=str(plate), collection="target")

    recipe = tiny_recipe(
        name="boxes", frames=2, resolution=[160, 120], render={"samples": 1},
        scene={"kind": "empty", "objects": [
            # its right edge on the ray through the centre of plate 'hidden' (at 4 m, x = 1)
            panel([0.2, 2.0, 1.6], [0.6, 0.8], texture="none")]},
        camera={"fov": 60, "position": [0, 0, 1.5], "look_at": [0, 5, 1.5]},
        drones=[plate_at("clear", -0.8, 4, 2.3),
                plate_at("cut", (-0.5 - cx) / f * 4, 4, 1.5),  # centred on the image's left edge
                plate_at("hidden", 1.0, 4, 1.5),
                hover("quad", -0.3, 1.5, 1.1, model="large_quad")])
    out, _ = render(tmp_path, recipe)
    records = {r["name"]: r for r in _objects(out, "boxes") if r["frame"] == 1}
    for name in ("clear", "quad"):
        clear = records[name]
        assert clear["truncation"] == pytest.approx(0.0, abs=1e-6) and clear["occlusion"] < 0.02
        assert np.allclose(_corners(clear["box"]), _corners(clear["amodal_box"]), atol=1.0), name
    cut = records["cut"]
    assert cut["truncation"] == pytest.approx(0.5, abs=0.02) and cut["occlusion"] < 0.02
    assert cut["box"][0] == 0
    hidden = records["hidden"]
    assert hidden["truncation"] == pytest.approx(0.0, abs=1e-6)
    assert hidden["occlusion"] == pytest.approx(0.5, abs=0.03)
