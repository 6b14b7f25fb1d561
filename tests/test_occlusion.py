"""Geometric occlusion masks against analytic scenes (no Blender): moved depths, the z-test, stereo."""

import numpy as np
import synthetic as syn

from blendgen.conventions import OCCLUSION_TOLERANCE, intrinsics, pixel_rays
from blendgen.export.occlusion import flow_occlusions, moved_depth, stereo_occlusions

W, H, F = 40, 30, 30.0
K = intrinsics(W, H, F)


def test_moved_depth_follows_the_camera_and_each_object():
    depth = np.full((H, W), 10.0, np.float32)
    depth[:, :5] = np.inf  # background
    objects = np.zeros((H, W), np.int32)
    objects[10:20, 10:20] = 3
    start, ahead = syn.camera_pose(), syn.camera_pose(position=(0.0, 2.0, 0.0))  # 2 m forward
    motion = np.eye(4)
    motion[1, 3] = 4.0  # object 3 moves 4 m away along the view direction
    z = moved_depth(depth, objects, pixel_rays(K, W, H), start, ahead, {3: motion})
    assert np.allclose(z[objects == 0][np.isfinite(z[objects == 0])], 8.0)
    assert np.allclose(z[objects == 3], 12.0)
    assert np.isposinf(z[:, :5]).all()
    behind = moved_depth(depth, objects, pixel_rays(K, W, H), start, syn.camera_pose(position=(0.0, 11.0, 0.0)), {})
    assert (behind[:, 5:] < 0).all() and np.isposinf(behind[:, :5]).all()  # background stays in front


def test_z_test_marks_points_that_land_behind_a_nearer_surface():
    depth_there = np.full((H, W), 10.0, np.float32)
    depth_there[:, 20:] = 5.0  # a near plate covers the right half at t+1
    flow = np.zeros((H, W, 2), np.float32)
    flow[..., 0] = 3.0
    z = np.full((H, W), 10.0, np.float32)  # the wall point stays at 10 m
    occluded, out = flow_occlusions(flow, z, depth_there)
    x = np.arange(W)
    landing = x + 3.0
    assert (occluded[0] == (landing >= 20) & (landing <= W - 1)).all()
    assert (out[0] == (landing > W - 0.5)).all() and not (occluded & out).any()
    # between pixel centres the farthest neighbour decides: a landing point half a pixel beside the
    # plate's first column still sees the wall there, and is not marked
    flow[..., 0] = 2.5
    occluded, _ = flow_occlusions(flow, z, depth_there)
    assert not occluded[0, 17] and occluded[0, 18]
    # the relative tolerance: a point within it of the surface is the surface itself
    occluded, _ = flow_occlusions(flow, np.float32(5.0 * (1 + OCCLUSION_TOLERANCE / 2)) + 0 * z, depth_there)
    assert not occluded.any()


def test_background_points_are_occluded_by_geometry_and_unknown_flow_is_neither():
    depth_there = np.full((H, W), np.inf, np.float32)
    depth_there[5:10, 5:10] = 3.0  # a drone appears in front of the sky
    flow = np.zeros((H, W, 2), np.float32)
    flow[0, 0] = np.nan
    occluded, out = flow_occlusions(flow, np.full((H, W), np.inf, np.float32), depth_there)
    assert occluded[5:10, 5:10].all() and occluded.sum() == 25 and not out.any()
    behind = np.full((H, W), -1.0, np.float32)  # points behind the other camera are out of frame
    occluded, out = flow_occlusions(flow, behind, depth_there)
    assert not occluded.any() and out.sum() == H * W - 1 and not out[0, 0]


def test_stereo_occlusion_of_a_wall_behind_a_plate():
    # wall at 10 m (disparity 1.5 px), plate at 2 m (7.5 px) over left columns 20..34
    baseline, w = 0.5, 60
    left = np.full((H, w), 10.0, np.float32)
    left[:, 20:35] = 2.0
    right = np.full((H, w), 10.0, np.float32)
    right[:, 13:27] = 2.0  # its right-view centres 12.5..26.5
    occluded, out = stereo_occlusions(left, right, F, baseline)
    # the wall seen beside the plate's left edge, x - 1.5 in [12.5, 26.5]: x = 14..19 (not the plate);
    # all but the pixel at the shadow's edge are marked, nothing else
    assert occluded[:, 15:20].all() and not occluded[:, :14].any() and not occluded[:, 20:].any()
    assert (out == (np.arange(w) - 1.5 < -0.5)[None, :]).all()
