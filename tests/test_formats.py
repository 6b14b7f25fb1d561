"""File-format layer: round trips, and read-back with the readers users actually use (OpenCV)."""

from __future__ import annotations


import cv2
import numpy as np
import OpenEXR
import pytest

from blendgen.atomic import atomic_write
from blendgen.conventions import project, world_to_camera
from blendgen.exr import read_channels, read_passes
from blendgen.formats.cam import read_cam, write_cam
from blendgen.formats.dpt import read_dpt, write_dpt
from blendgen.formats.flo import read_flo, write_flo
from blendgen.formats.flow_viz import FlowScale, color_wheel, flow_to_color, write_flow_viz
from blendgen.formats.kitti import read_kitti_disparity, read_kitti_flow, write_kitti_disparity, write_kitti_flow
from blendgen.formats.masks import read_mask8, read_mask16, read_png_rgb, write_mask8, write_mask16, write_png_rgb
from blendgen.formats.pfm import read_pfm, write_pfm
from blendgen.formats.npz import write_npz
from blendgen.formats.sintel_disparity import read_sintel_disparity, write_sintel_disparity
from blendgen.formats.spring import read_dsp5, read_flo5, write_dsp5, write_flo5

H, W = 5, 7  # non-square, so a swapped width/height or a transposed raster shows


@pytest.fixture
def rng():
    return np.random.default_rng(0)


def only_file(directory):
    return sorted(p.name for p in directory.iterdir())


# --- atomic writes -------------------------------------------------------------------------------


def test_atomic_write_replaces_on_success_with_hidden_same_suffix_temp(tmp_path):
    target = tmp_path / "a" / "b" / "frame_0001.png"
    with atomic_write(target) as tmp:
        assert tmp.parent == target.parent
        assert tmp.name.startswith(".frame_0001.tmp-") and tmp.suffix == ".png"
        tmp.write_bytes(b"new")
        assert not target.exists()
    assert target.read_bytes() == b"new"
    assert only_file(target.parent) == ["frame_0001.png"]


def test_atomic_write_error_leaves_nothing_and_keeps_existing_file(tmp_path):
    fresh = tmp_path / "fresh.flo"
    with pytest.raises(RuntimeError):
        with atomic_write(fresh) as tmp:
            tmp.write_bytes(b"partial")
            raise RuntimeError("boom")
    assert only_file(tmp_path) == []

    existing = tmp_path / "old.png"
    existing.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        with atomic_write(existing) as tmp:
            tmp.write_bytes(b"partial")
            raise RuntimeError("boom")
    assert existing.read_bytes() == b"old"
    assert only_file(tmp_path) == ["old.png"]


def test_writer_failing_midway_leaves_no_file_and_says_why(tmp_path):
    import errno
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (200, hard))  # writes past 200 bytes fail, as on a full disk
    try:
        with pytest.raises(OSError) as info:
            write_png_rgb(tmp_path / "m.png", np.random.default_rng(0).integers(0, 256, (64, 64, 3), dtype=np.uint8))
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
    assert info.value.errno == errno.EFBIG
    assert only_file(tmp_path) == []


# --- .flo ----------------------------------------------------------------------------------------


def test_flo_round_trip_and_unknown(tmp_path, rng):
    flow = rng.normal(0, 20, (H, W, 2)).astype(np.float32)
    invalid = np.zeros((H, W), bool)
    invalid[1, 2] = True
    flow[3, 4, 1] = np.nan
    write_flo(tmp_path / "f.flo", flow, invalid)
    got = read_flo(tmp_path / "f.flo")
    unknown = invalid.copy()
    unknown[3, 4] = True
    assert got.shape == (H, W, 2) and got.dtype == np.float32
    assert np.isnan(got[unknown]).all()
    np.testing.assert_array_equal(got[~unknown], flow[~unknown])


def test_flo_matches_opencv_both_ways(tmp_path, rng):
    flow = rng.normal(0, 20, (H, W, 2)).astype(np.float32)
    invalid = np.zeros((H, W), bool)
    invalid[0, 6] = True
    write_flo(tmp_path / "ours.flo", flow, invalid)
    cv_flow = cv2.readOpticalFlow(str(tmp_path / "ours.flo"))
    assert cv_flow.shape == (H, W, 2)
    np.testing.assert_array_equal(cv_flow[~invalid], flow[~invalid])
    np.testing.assert_array_equal(cv_flow[0, 6], [1e10, 1e10])

    assert cv2.writeOpticalFlow(str(tmp_path / "cv.flo"), flow)
    np.testing.assert_array_equal(read_flo(tmp_path / "cv.flo"), flow)


def test_flo_rejects_bad_tag_and_truncation(tmp_path):
    write_flo(tmp_path / "f.flo", np.zeros((H, W, 2)))
    data = (tmp_path / "f.flo").read_bytes()
    (tmp_path / "bad.flo").write_bytes(b"XXXX" + data[4:])
    (tmp_path / "short.flo").write_bytes(data[:-4])
    with pytest.raises(ValueError):
        read_flo(tmp_path / "bad.flo")
    with pytest.raises(ValueError):
        read_flo(tmp_path / "short.flo")


# --- .dpt / .cam ---------------------------------------------------------------------------------


def test_dpt_round_trip_and_layout(tmp_path, rng):
    depth = rng.uniform(0.5, 30, (H, W)).astype(np.float32)
    depth[0, 0] = np.inf
    write_dpt(tmp_path / "d.dpt", depth)
    np.testing.assert_array_equal(read_dpt(tmp_path / "d.dpt"), depth)
    raw = (tmp_path / "d.dpt").read_bytes()  # decoded as Sintel's own depth_read does
    assert np.frombuffer(raw[:4], "<f4")[0] == np.float32(202021.25) and raw[:4] == b"PIEH"
    assert np.frombuffer(raw[4:12], "<i4").tolist() == [W, H]
    np.testing.assert_array_equal(np.frombuffer(raw[12:], "<f4").reshape(H, W), depth)


def test_cam_round_trip_projects_like_conventions(tmp_path, rng):
    K = np.array([[700.0, 0, 639.5], [0, 710.0, 359.5], [0, 0, 1]])
    angle = 0.3
    pose = np.eye(4)
    pose[:3, :3] = [[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]]
    pose[:3, 3] = [1.0, -2.0, 3.0]
    write_cam(tmp_path / "c.cam", K, pose)
    K2, N = read_cam(tmp_path / "c.cam")
    np.testing.assert_array_equal(K2, K)
    np.testing.assert_allclose(N, np.linalg.inv(pose)[:3], atol=1e-15)
    points = rng.uniform(-5, 5, (10, 3)) + pose[:3, 3] + 10 * pose[:3, 2]  # in front of the camera
    homog = (K2 @ N @ np.c_[points, np.ones(10)].T).T
    np.testing.assert_allclose(homog[:, :2] / homog[:, 2:], project(K, world_to_camera(pose, points)), atol=1e-9)
    assert len((tmp_path / "c.cam").read_bytes()) == 4 + 21 * 8


# --- PFM -----------------------------------------------------------------------------------------


def test_pfm_round_trip_and_opencv(tmp_path, rng):
    grey = np.arange(H * W, dtype=np.float32).reshape(H, W)  # non-symmetric: row order matters
    rgb = rng.normal(size=(H, W, 3)).astype(np.float32)
    write_pfm(tmp_path / "g.pfm", grey)
    write_pfm(tmp_path / "c.pfm", rgb)
    np.testing.assert_array_equal(read_pfm(tmp_path / "g.pfm"), grey)
    np.testing.assert_array_equal(read_pfm(tmp_path / "c.pfm"), rgb)
    assert (tmp_path / "g.pfm").read_bytes().startswith(b"Pf\n7 5\n-1")

    np.testing.assert_array_equal(cv2.imread(str(tmp_path / "g.pfm"), cv2.IMREAD_UNCHANGED), grey)
    np.testing.assert_array_equal(cv2.imread(str(tmp_path / "c.pfm"), cv2.IMREAD_UNCHANGED), rgb[..., ::-1])

    assert cv2.imwrite(str(tmp_path / "cv_g.pfm"), grey)
    assert cv2.imwrite(str(tmp_path / "cv_c.pfm"), rgb[..., ::-1].copy())  # OpenCV arrays are BGR
    np.testing.assert_array_equal(read_pfm(tmp_path / "cv_g.pfm"), grey)
    np.testing.assert_array_equal(read_pfm(tmp_path / "cv_c.pfm"), rgb)


def test_pfm_big_endian(tmp_path):
    grey = np.arange(6, dtype=np.float32).reshape(2, 3)
    (tmp_path / "be.pfm").write_bytes(b"Pf\n3 2\n1.0\n" + grey[::-1].astype(">f4").tobytes())
    np.testing.assert_array_equal(read_pfm(tmp_path / "be.pfm"), grey)


# --- KITTI ---------------------------------------------------------------------------------------


def test_kitti_flow_matches_definition_with_opencv(tmp_path, rng):
    flow = rng.uniform(-100, 100, (H, W, 2))
    flow[0, 0] = [1000.0, -1000.0]  # beyond the representable range: clipped
    valid = np.ones((H, W), bool)
    valid[2, 3] = False
    flow[4, 1, 0] = np.nan  # non-finite is invalid too
    write_kitti_flow(tmp_path / "k.png", flow, valid)

    bgr = cv2.imread(str(tmp_path / "k.png"), cv2.IMREAD_UNCHANGED)
    assert bgr.dtype == np.uint16 and bgr.shape == (H, W, 3)
    b, g, r = (bgr[..., i].astype(np.float64) for i in range(3))
    ok = valid.copy()
    ok[4, 1] = False
    np.testing.assert_array_equal(b, ok.astype(float))
    expected = np.clip(flow, -512, 512 - 1 / 64)
    np.testing.assert_allclose(((r - 2**15) / 64)[ok], expected[..., 0][ok], atol=1 / 128)
    np.testing.assert_allclose(((g - 2**15) / 64)[ok], expected[..., 1][ok], atol=1 / 128)
    assert ((r - 2**15) / 64)[0, 0] == 512 - 1 / 64 and ((g - 2**15) / 64)[0, 0] == -512

    got, got_valid = read_kitti_flow(tmp_path / "k.png")
    np.testing.assert_array_equal(got_valid, ok)
    assert np.isnan(got[~ok]).all()
    np.testing.assert_allclose(got[ok], expected[ok], atol=1 / 128)


def test_kitti_disparity(tmp_path):
    disp = np.array([[0.0, 1.0, 12.34, np.inf], [200.5, 0.001, np.nan, 300.0]])  # 300 > 65535/256: clipped
    write_kitti_disparity(tmp_path / "d.png", disp)
    raw = cv2.imread(str(tmp_path / "d.png"), cv2.IMREAD_UNCHANGED)
    assert raw.dtype == np.uint16
    np.testing.assert_array_equal(raw, [[0, 256, round(12.34 * 256), 0], [200.5 * 256, 1, 0, 65535]])
    got, valid = read_kitti_disparity(tmp_path / "d.png")
    np.testing.assert_array_equal(valid, raw > 0)
    np.testing.assert_allclose(got[valid], [1.0, 12.34, 200.5, 1 / 256, 65535 / 256], atol=1 / 512)
    assert np.isnan(got[~valid]).all()


# --- Sintel disparity ----------------------------------------------------------------------------


def test_sintel_disparity_exact_to_2_pow_minus_14(tmp_path, rng):
    disp = rng.uniform(0, 1000, (H, W))
    disp[0, :5] = [np.nan, np.inf, -3.0, 0.0, 5000.0]  # invalid ones, then one beyond 1024 px
    write_sintel_disparity(tmp_path / "s.png", disp)
    rgb = cv2.imread(str(tmp_path / "s.png"), cv2.IMREAD_UNCHANGED)[..., ::-1].astype(np.float64)
    manual = 4 * rgb[..., 0] + rgb[..., 1] / 2**6 + rgb[..., 2] / 2**14  # Sintel's disparity_read
    got = read_sintel_disparity(tmp_path / "s.png")
    np.testing.assert_array_equal(got, manual)
    np.testing.assert_array_equal(got[0, :4], 0)
    good = np.ones((H, W), bool)
    good[0, :5] = False
    assert got[0, 4] == 1024 - 2**-14  # saturated
    err = disp[good] - got[good]
    assert (err >= 0).all() and (err < 2**-14).all()
    np.testing.assert_array_equal(rgb[..., 0][good], np.floor(disp[good] / 4))


# --- colour wheel --------------------------------------------------------------------------------


def test_spring_flo5_and_dsp5_round_trip_as_spring_reads_them(tmp_path, rng):
    import h5py

    flow = rng.normal(0, 20, (6, 9, 2)).astype(np.float32)
    flow[1, 2] = np.nan  # unknown
    disparity = rng.uniform(0, 40, (6, 9)).astype(np.float32)
    disparity[0, 0] = np.nan
    write_flo5(tmp_path / "a.flo5", flow)
    write_dsp5(tmp_path / "a.dsp5", disparity)
    np.testing.assert_array_equal(read_flo5(tmp_path / "a.flo5"), flow)  # NaN where NaN
    np.testing.assert_array_equal(read_dsp5(tmp_path / "a.dsp5"), disparity)
    with h5py.File(tmp_path / "a.flo5", "r") as f:  # what Spring's readFlo5Flow does
        dataset = f["flow"]
        assert dataset.dtype == np.float32 and dataset.compression == "gzip" and dataset.compression_opts == 5
        np.testing.assert_array_equal(dataset[()], flow)
    with h5py.File(tmp_path / "a.dsp5", "r") as f:  # readDsp5Disp
        np.testing.assert_array_equal(f["disparity"][()], disparity)
    write_flo5(tmp_path / "b.flo5", flow)
    assert (tmp_path / "a.flo5").read_bytes() == (tmp_path / "b.flo5").read_bytes()  # no timestamps
    with pytest.raises(ValueError):
        write_flo5(tmp_path / "c.flo5", disparity)
    with pytest.raises(ValueError):
        read_dsp5(tmp_path / "a.flo5")


def test_npz_is_byte_reproducible_and_loads(tmp_path, rng):
    arrays = {"ids": np.array([3, 5], np.uint16), "coverage": rng.random((2, 4, 5)).astype(np.float32)}
    write_npz(tmp_path / "a.npz", arrays)
    import time

    time.sleep(2.1)  # zip member times have a 2 s resolution
    write_npz(tmp_path / "b.npz", arrays)
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    with np.load(tmp_path / "a.npz") as npz:
        assert list(npz.files) == ["ids", "coverage"]
        np.testing.assert_array_equal(npz["coverage"], arrays["coverage"])


def test_color_wheel_layout():
    wheel = color_wheel()
    assert wheel.shape == (55, 3)
    np.testing.assert_array_equal(wheel[0], [255, 0, 0])  # red
    np.testing.assert_array_equal(wheel[15], [255, 255, 0])  # yellow after RY
    np.testing.assert_array_equal(wheel[21], [0, 255, 0])  # green after YG
    np.testing.assert_array_equal(wheel[25], [0, 255, 255])  # cyan after GC
    np.testing.assert_array_equal(wheel[36], [0, 0, 255])  # blue after CB
    np.testing.assert_array_equal(wheel[49], [255, 0, 255])  # magenta after BM


def test_flow_to_color_directions_and_unknown(tmp_path):
    flow = np.zeros((1, 5, 2), np.float32)
    flow[0, 1] = [4.0, 0.0]  # right
    flow[0, 2] = [-4.0, 0.0]  # left
    flow[0, 3] = [np.nan, 1.0]
    flow[0, 4] = [2.0, 0.0]  # half the max radius: paler red
    rgb = flow_to_color(flow)
    assert rgb.dtype == np.uint8 and rgb.shape == (1, 5, 3)
    np.testing.assert_array_equal(rgb[0, 0], [255, 255, 255])  # zero flow is white
    np.testing.assert_array_equal(rgb[0, 1], [255, 0, 0])  # +x is the wheel's start: red
    assert rgb[0, 2, 2] == 255 and rgb[0, 2, 0] == 0  # -x is cyan-blue
    np.testing.assert_array_equal(rgb[0, 3], [0, 0, 0])  # unknown is black
    np.testing.assert_array_equal(rgb[0, 4], [255, 127, 127])
    np.testing.assert_array_equal(flow_to_color(flow, max_radius=2.0)[0, 1], [191, 0, 0])  # beyond 1: 75%
    write_flow_viz(tmp_path / "v.png", flow)
    np.testing.assert_array_equal(read_png_rgb(tmp_path / "v.png"), rgb)



def test_flow_scale_is_the_rounded_up_99th_percentile_of_a_sequence():
    scale = FlowScale()
    assert scale.value() == 1.0  # no known flow yet: the smallest step
    slow = np.zeros((10, 10, 2), np.float32)
    slow[..., 0] = 2.0  # exactly on a step: at most 2 px/frame
    fast = np.full((10, 10, 2), np.nan, np.float32)  # unknown flow does not count
    fast[0, :2] = [0.0, -40.0]
    scale.add(slow)
    assert scale.value() == 2.0
    scale.add(fast)  # 100 of 102 known speeds at 2 px/frame: 98 % < 99 %, so up to the step holding 40
    assert scale.value() == 50.0
    again = FlowScale()
    again.add(fast)
    again.add(slow)
    assert again.value() == 50.0  # frames in any order
    slow[0, 0] = 1e10  # Middlebury's unknown, unread
    one = FlowScale()
    one.add(slow)
    assert one.counts.sum() == 99

# --- masks and RGB -------------------------------------------------------------------------------


def test_masks_and_rgb(tmp_path, rng):
    ids = rng.integers(0, 65536, (H, W)).astype(np.uint16)
    write_mask16(tmp_path / "i.png", ids)
    raw = cv2.imread(str(tmp_path / "i.png"), cv2.IMREAD_UNCHANGED)
    assert raw.dtype == np.uint16 and raw.shape == (H, W)
    np.testing.assert_array_equal(read_mask16(tmp_path / "i.png"), ids)
    with pytest.raises(ValueError):
        write_mask16(tmp_path / "bad.png", np.full((H, W), 70000))

    mask = rng.random((H, W)) > 0.5
    write_mask8(tmp_path / "m.png", mask)
    np.testing.assert_array_equal(cv2.imread(str(tmp_path / "m.png"), cv2.IMREAD_UNCHANGED), mask * 255)
    np.testing.assert_array_equal(read_mask8(tmp_path / "m.png"), mask)

    rgb = rng.integers(0, 256, (H, W, 3)).astype(np.uint8)
    rgb[0, 0] = [255, 0, 0]
    write_png_rgb(tmp_path / "c.png", rgb)
    np.testing.assert_array_equal(cv2.imread(str(tmp_path / "c.png"))[0, 0], [0, 0, 255])  # BGR on read
    np.testing.assert_array_equal(read_png_rgb(tmp_path / "c.png"), rgb)


# --- multilayer EXR ------------------------------------------------------------------------------


def blender_like_channels(layer, h, w, index_pass="Object Index"):
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    depth = np.where(yy > h // 2, 2.0 + yy / 10, 1e10).astype(np.float32)
    index = np.zeros((h, w), np.float32)
    index[1 : h // 2, 2 : w // 2] = 2.9999
    index[0, 0] = 1.0001
    channels = {f"{layer}.Depth.Z": depth, f"{layer}.{index_pass}.X": index}
    for i, c in enumerate("RGBA"):
        channels[f"{layer}.Combined.{c}"] = (xx / w + i).astype(np.float32)
    for i, c in enumerate("XYZW"):
        channels[f"{layer}.Vector.{c}"] = (yy * 0.5 - i).astype(np.float32)
    return channels


def write_exr(path, channels):
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    OpenEXR.File(header, dict(channels)).write(str(path))  # File() replaces the dict values in place


def test_read_passes(tmp_path):
    channels = blender_like_channels("ViewLayer", H, W)
    write_exr(tmp_path / "f.exr", channels)
    passes = read_passes(tmp_path / "f.exr")
    np.testing.assert_array_equal(passes.vector, np.stack([channels[f"ViewLayer.Vector.{c}"] for c in "XYZW"], -1))
    z = channels["ViewLayer.Depth.Z"]
    assert np.isinf(passes.depth[z >= 1e9]).all() and (passes.depth[z >= 1e9] > 0).all()
    np.testing.assert_array_equal(passes.depth[z < 1e9], z[z < 1e9])
    assert passes.index.dtype == np.int32
    np.testing.assert_array_equal(passes.index, np.rint(channels["ViewLayer.Object Index.X"]))
    assert passes.index[0, 0] == 1 and passes.index[1, 2] == 3
    assert passes.depth.shape == (H, W) and passes.vector.shape == (H, W, 4)

    got = read_channels(tmp_path / "f.exr")
    assert sorted(got) == sorted(channels)
    assert all(a.dtype == np.float32 for a in got.values())
    np.testing.assert_array_equal(got["ViewLayer.Vector.W"], channels["ViewLayer.Vector.W"])


def test_read_passes_other_layer_name_old_index_name_and_missing(tmp_path):
    channels = blender_like_channels("My Layer.001", H, W, index_pass="IndexOB")
    for c in "XYZW":
        del channels[f"My Layer.001.Vector.{c}"]
    for c in "RGBA":
        channels[f"Composite.Combined.{c}"] = np.zeros((H, W), np.float32)  # Blender's compositor layer
    write_exr(tmp_path / "f.exr", channels)
    passes = read_passes(tmp_path / "f.exr")
    assert passes.vector is None
    assert passes.index[1, 2] == 3

    write_exr(tmp_path / "two.exr", {**blender_like_channels("A", H, W), **blender_like_channels("B", H, W)})
    with pytest.raises(ValueError):
        read_passes(tmp_path / "two.exr")
    assert read_passes(tmp_path / "two.exr", layer="B").index[1, 2] == 3
