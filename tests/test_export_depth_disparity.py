"""Depth and disparity export: planar/radial depth, cameras, ground-truth and stereo-matched disparity."""

import numpy as np
import pytest
import synthetic as syn

from blendgen.export import export_sequence
from blendgen.export.depth import background_mask
from blendgen.export.disparity import disparity_range
from blendgen.formats.cam import read_cam
from blendgen.formats.dpt import read_dpt
from blendgen.formats.kitti import read_kitti_disparity
from blendgen.formats.pfm import read_pfm
from blendgen.formats.sintel_disparity import read_sintel_disparity

BASELINE = 0.12
FOCAL = 40.0


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    root = tmp_path_factory.mktemp("depth")
    setup = syn.Setup(
        width=64, height=41, focal=FOCAL, baseline=BASELINE,
        cameras=[syn.camera_pose(position=(0.1 * k, 0, 0)) for k in range(2)],
        drones=[syn.Drone(1, (0.5, 0.5, 0.5), [(0.3, 2.5, 0.2)] * 2)],  # front face at y = 2.0
        outputs={"radial_depth": True, "flow": False, "coco": False, "yolo": False, "mot": False},
    )
    render = syn.build(root, "st", setup)
    export_sequence(render, root, log=lambda _: None)
    depth, index = syn.raycast(setup, setup.cameras[0], 0)
    return root, setup, depth, index


def product(root, name, frame, suffix):
    return root / "training" / name / "st" / f"frame_{frame:04d}{suffix}"


def test_planar_and_radial_depth(exported):
    root, setup, raw, index = exported
    planar = read_dpt(product(root, "depth", 1, ".dpt"))
    drone = index > 0
    assert np.isinf(planar[~drone]).all() and (planar[~drone] > 0).all()
    front = drone & (np.abs(raw - 2.0) < 1e-9)  # pixels on the front face, z = 2 m
    assert front.sum() > 20
    np.testing.assert_allclose(planar[front], 2.0, rtol=1e-6)
    radial = read_dpt(product(root, "depth_radial", 1, ".dpt"))
    y, x = np.argwhere(front)[0]
    K = setup.K
    ray = np.array([(x - K[0, 2]) / FOCAL, (y - K[1, 2]) / FOCAL, 1.0])
    assert radial[y, x] == pytest.approx(2.0 * np.linalg.norm(ray), rel=1e-6)
    assert np.isinf(radial[~drone]).all()


def test_camdata_holds_K_and_world_to_camera(exported):
    root, setup, _, _ = exported
    K, N = read_cam(product(root, "camdata_left", 2, ".cam"))
    np.testing.assert_allclose(K, setup.K)
    np.testing.assert_allclose(N, np.linalg.inv(setup.cameras[1])[:3], atol=1e-12)


def test_ground_truth_disparity_in_three_formats(exported):
    root, _, raw, index = exported
    drone = index > 0
    expected = np.where(drone, FOCAL * BASELINE / np.where(drone, raw, 1.0), 0.0)
    pfm = read_pfm(product(root, "disparities_pfm", 1, ".pfm"))
    np.testing.assert_allclose(pfm, expected, rtol=1e-6)
    assert (pfm[~drone] == 0).all()
    sintel = read_sintel_disparity(product(root, "disparities", 1, ".png"))
    np.testing.assert_allclose(sintel, expected, atol=2**-14)
    kitti, valid = read_kitti_disparity(product(root, "disparities_kitti", 1, ".png"))
    np.testing.assert_array_equal(valid, drone)
    np.testing.assert_allclose(kitti[drone], expected[drone], atol=1 / 512)


def test_stereo_matched_disparity_finds_the_shift(exported):
    root, _, _, _ = exported
    matched = read_pfm(product(root, "disparities_sgbm", 1, ".pfm"))
    assert matched.shape == (41, 64) and (matched >= 0).all()
    centre = matched[8:-8, 24:-8]  # the synthetic right view is the left one shifted by 8 px
    assert np.median(centre) == pytest.approx(8.0, abs=0.5)


def test_mono_sequence_has_no_disparity(tmp_path):
    setup = syn.Setup(cameras=[syn.camera_pose()] * 2, drones=[syn.Drone(1, (0.5, 0.5, 0.5), [(0, 5, 0)] * 2)])
    export_sequence(syn.build(tmp_path, "mono", setup), tmp_path, log=lambda _: None)
    assert not (tmp_path / "training" / "disparities").exists()
    assert not (tmp_path / "training" / "clean_right").exists()
    assert (tmp_path / "training" / "clean" / "mono" / "frame_0002.png").exists()


def test_background_threshold_and_disparity_range():
    depth = np.array([[1.0, 4.9e8, 5e8, 1e10, np.inf, np.nan]], np.float32)
    np.testing.assert_array_equal(background_mask(depth), [[False, False, True, True, True, True]])
    assert disparity_range(0.0, 640) == 16
    assert disparity_range(15.0, 640) == 16 and disparity_range(15.5, 640) == 32
    assert disparity_range(1000.0, 100) == 96
