"""Flow export: Vector-pass signs, background rotation flow, unknown ends, occlusions, file formats."""

import math

import cv2
import numpy as np
import pytest
import synthetic as syn

from blendgen.export import export_sequence
from blendgen.export.flow import rotation_flow
from blendgen.formats.flo import read_flo
from blendgen.formats.kitti import read_kitti_flow
from blendgen.formats.masks import read_mask8

YAW = 0.03  # rad per frame, camera turning right
VECTOR = np.array([1.5, -2.0, 3.0, 0.5], np.float32)  # Blender (X, Y, Z, W) on drone pixels
FLOW_ONLY = {k: False for k in ("depth", "disparity", "stereo_matching", "masks", "coco", "yolo",
                                "mot", "visdrone", "localisation")}


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    root = tmp_path_factory.mktemp("flow")
    setup = syn.Setup(
        width=49, height=33, focal=40.0,
        cameras=[syn.camera_pose(yaw=YAW * k) for k in range(3)],
        drones=[syn.Drone(1, (0.5, 0.5, 0.5), [(0.0, 8.0, 0.0)] * 3)],
        vector=lambda k, index, depth: np.where((index > 0)[..., None], VECTOR, 0),
        outputs=FLOW_ONLY,
    )
    render = syn.build(root, "yaw", setup)
    export_sequence(render, root, log=lambda _: None)
    return root, setup


def npy(root, frame):
    return np.load(root / "training" / "flow_npy" / "yaw" / f"frame_{frame:04d}.npy")


def test_vector_pass_signs_on_drone_pixels(exported):
    root, setup = exported
    _, index = syn.raycast(setup, setup.cameras[1], 1)
    flow = npy(root, 2)
    assert flow.dtype == np.float32 and flow.shape == (33, 49, 4)
    drone = index > 0
    assert drone.sum() > 10
    # forward = (-Z, +W), backward = (X, -Y): Blender's raster y points up
    np.testing.assert_array_equal(flow[drone], np.tile([-3.0, 0.5, 1.5, 2.0], (drone.sum(), 1)))


def test_background_gets_the_rotation_flow_of_infinity(exported):
    root, setup = exported
    f, cx, cy = setup.focal, (49 - 1) / 2, (33 - 1) / 2
    flow = npy(root, 1)
    for x, y in [(3, 16), (40, 16), (5, 2), (44, 30)]:
        X = (x - cx) / f
        expected_x = cx + f * math.tan(math.atan(X) - YAW)  # yawing right moves the world left
        expected_y = cy + (y - cy) / (X * math.sin(YAW) + math.cos(YAW))
        assert flow[y, x, 0] == pytest.approx(expected_x - x, abs=1e-4)
        assert flow[y, x, 1] == pytest.approx(expected_y - y, abs=1e-4)
    # backward of frame 2 undoes it
    back = npy(root, 2)[..., 2:]
    X = (3 - cx) / f
    assert back[16, 3, 0] == pytest.approx(cx + f * math.tan(math.atan(X) + YAW) - 3, abs=1e-4)


def test_sequence_ends_are_unknown_not_zero(exported):
    root, _ = exported
    assert np.isnan(npy(root, 1)[..., 2:]).all() and np.isfinite(npy(root, 1)[..., :2]).all()
    assert np.isnan(npy(root, 3)[..., :2]).all() and np.isfinite(npy(root, 3)[..., 2:]).all()
    flow_dir = root / "training" / "flow" / "yaw"
    assert sorted(p.name for p in flow_dir.iterdir()) == ["frame_0001.flo", "frame_0002.flo"]
    back_dir = root / "training" / "flow_backward" / "yaw"
    assert sorted(p.name for p in back_dir.iterdir()) == ["frame_0002.flo", "frame_0003.flo"]
    assert not read_mask8(root / "training" / "invalid" / "yaw" / "frame_0001.png").any()


def test_flo_files_equal_the_npy_tensor(exported):
    root, _ = exported
    for frame in (1, 2):
        flo = cv2.readOpticalFlow(str(root / "training" / "flow" / "yaw" / f"frame_{frame:04d}.flo"))
        np.testing.assert_array_equal(flo, npy(root, frame)[..., :2])
    back = read_flo(root / "training" / "flow_backward" / "yaw" / "frame_0003.flo")
    np.testing.assert_array_equal(back, npy(root, 3)[..., 2:])
    kitti, valid = read_kitti_flow(root / "training" / "flow_kitti" / "yaw" / "frame_0001.png")
    assert valid.all()
    np.testing.assert_allclose(kitti, npy(root, 1)[..., :2], atol=1 / 128)


def test_occlusions_mark_pixels_leaving_the_frame(exported):
    root, _ = exported
    occluded = read_mask8(root / "training" / "occlusions" / "yaw" / "frame_0001.png")
    out_of_frame = read_mask8(root / "training" / "outofframe_flow" / "yaw" / "frame_0001.png")
    u = npy(root, 1)[16, :, 0]
    assert u[0] < -0.5  # the leftmost column leaves the image
    assert occluded[16, 0] and out_of_frame[16, 0]
    assert not occluded[16, 5:12].any()  # the background only turns: nothing covers it


def test_rotation_flow_is_zero_without_rotation_and_nan_behind():
    K = np.array([[10.0, 0, 3.5], [0, 10.0, 2.5], [0, 0, 1]])
    a = syn.camera_pose(position=(1, 2, 3))
    assert np.abs(rotation_flow(K, a, syn.camera_pose(position=(5, 0, 0)), 8, 6)).max() < 1e-12
    turned = rotation_flow(K, a, syn.camera_pose(yaw=math.pi), 8, 6)
    assert np.isnan(turned).all()


def test_backward_flow_files_can_be_switched_off(tmp_path):
    setup = syn.Setup(cameras=[syn.camera_pose(yaw=YAW * k) for k in range(2)],
                      outputs={**FLOW_ONLY, "backward_flow": False})
    export_sequence(syn.build(tmp_path, "fwd", setup), tmp_path, log=lambda _: None)
    assert not (tmp_path / "training" / "flow_backward").exists()
    assert np.isfinite(np.load(tmp_path / "training" / "flow_npy" / "fwd" / "frame_0002.npy")[..., 2:]).all()
    assert (tmp_path / "training" / "occlusions" / "fwd" / "frame_0001.png").exists()
