"""Canonical labels: amodal silhouettes, visible boxes, truncation, occlusion, bearings."""

import json
import math

import numpy as np
import pytest
import synthetic as syn

from blendgen.export import export_sequence
from blendgen.export.objects import bearing, occlusion, visible_boxes
from blendgen.export import silhouettes
from blendgen.export.silhouettes import _amodal_area, _covered, clip_near, silhouette
from blendgen.export.visdrone import occlusion_level, visdrone_text
from blendgen.export.localisation import localisation_csv
from blendgen.lens import Lens

LABELS_ONLY = {k: False for k in ("flow", "depth", "disparity", "stereo_matching", "coco", "yolo")}


def export(tmp_path, name, setup):
    export_sequence(syn.build(tmp_path, name, setup), tmp_path, log=lambda _: None)
    return json.loads((tmp_path / "training" / "objects" / f"{name}.json").read_text())


def test_unoccluded_cube_mask_box_matches_amodal_box(tmp_path):
    setup = syn.Setup(width=64, height=48, focal=50.0, cameras=[syn.camera_pose()] * 2, outputs=LABELS_ONLY,
                      drones=[syn.Drone(3, (0.5, 0.5, 0.5), [(0.8, 6.0, -0.4), (-1.0, 7.0, 0.3)], name="alpha")])
    labels = export(tmp_path, "free", setup)
    assert labels["width"] == 64 and labels["height"] == 48 and labels["frame_count"] == 2
    assert [(o["frame"], o["id"], o["name"]) for o in labels["objects"]] == [(1, 3, "alpha"), (2, 3, "alpha")]
    for o in labels["objects"]:
        assert o["visible_pixels"] > 50
        np.testing.assert_allclose(o["box"], o["amodal_box"], atol=1.0)
        assert o["truncation"] == 0.0
        assert o["occlusion"] < 0.05


def test_cube_half_outside_the_frame_is_half_truncated(tmp_path):
    focal, width, depth = 60.0, 48, 6.0
    cx = (width - 1) / 2
    x_edge = (-0.5 - cx) / focal * (depth - 0.05)  # front face centre on the image's left edge
    setup = syn.Setup(width=width, height=33, focal=focal, cameras=[syn.camera_pose()], outputs=LABELS_ONLY,
                      drones=[syn.Drone(1, (0.6, 0.05, 0.6), [(x_edge, depth, 0.0)])])  # thin: little side face
    (o,) = export(tmp_path, "edge", setup)["objects"]
    assert o["truncation"] == pytest.approx(0.5, abs=0.05)
    # independent check: ray-cast the box into an image 20 px wider on each side
    wide = syn.Setup(width=width + 40, height=33, focal=focal, drones=setup.drones)
    _, index = syn.raycast(wide, syn.camera_pose(), 0)
    columns = np.arange(width + 40) - 20  # the narrow image's column each wide column shows
    inside = (index[:, (columns >= 0) & (columns <= width - 1)] > 0).sum()
    assert o["truncation"] == pytest.approx(1 - inside / (index > 0).sum(), abs=0.02)
    assert o["occlusion"] < 0.05
    assert o["amodal_box"][0] < 0 < o["amodal_box"][0] + o["amodal_box"][2]


def test_cube_half_behind_an_occluder_is_half_occluded(tmp_path):
    def hide_left_half(k, index):
        cols = np.flatnonzero(index.any(axis=0))
        index[:, : (cols[0] + cols[-1] + 1) // 2] = 0

    setup = syn.Setup(width=64, height=48, focal=50.0, cameras=[syn.camera_pose()], outputs=LABELS_ONLY,
                      drones=[syn.Drone(1, (0.5, 0.5, 0.5), [(0.0, 5.0, 0.0)])], edit_index=hide_left_half)
    (o,) = export(tmp_path, "hidden", setup)["objects"]
    assert o["occlusion"] == pytest.approx(0.5, abs=0.05)
    assert o["truncation"] == 0.0
    assert o["box"][2] < o["amodal_box"][2] / 2 + 1


def test_drone_behind_the_camera_or_out_of_view_is_recorded_invisible(tmp_path):
    setup = syn.Setup(cameras=[syn.camera_pose()] * 2, outputs=LABELS_ONLY,
                      drones=[syn.Drone(1, (0.2, 0.2, 0.2), [(0, -3.0, 0), (30.0, 3.0, 0)])])
    behind, beside = export(tmp_path, "gone", setup)["objects"]
    for o in (behind, beside):
        assert o["box"] is None and o["visible_pixels"] == 0 and o["occlusion"] == 1.0 and o["truncation"] == 1.0
    assert behind["amodal_box"] is None and beside["amodal_box"] is not None
    assert behind["position"] == pytest.approx([0, 0, -3.0]) and behind["distance"] == pytest.approx(3.0)
    csv = localisation_csv({"objects": [behind, beside]}).splitlines()
    assert csv[0] == "frame,time,id,name,class,x,y,z,distance,azimuth_deg,elevation_deg,vx,vy,vz,relative_speed,visible"
    assert csv[1].startswith("1,0.000000,1,drone1,drone,0.000000,0.000000,-3.000000,3.000000,180.000000,")
    assert csv[1].endswith(",0") and len(csv) == 3
    assert visdrone_text({"objects": [behind, beside]}) == ""


def test_bearing_signs():
    distance, azimuth, elevation = bearing([1.0, -1.0, 1.0])  # right of and above the optical axis
    assert distance == pytest.approx(math.sqrt(3))
    assert azimuth == pytest.approx(45.0)
    assert elevation == pytest.approx(math.degrees(math.atan2(1, math.sqrt(2))))


def test_visible_boxes_use_pixel_edge_coordinates():
    index = np.zeros((6, 8), np.int32)
    index[2:4, 3:7] = 5  # columns 3..6, rows 2..3
    assert visible_boxes(index, [5, 9]) == {5: (8, [3, 2, 4, 2]), 9: (0, None)}
    assert occlusion(8, 16) == 0.5 and occlusion(20, 16) == 0.0
    assert occlusion(0, 0) == 1.0 and occlusion(1, 0) == 0.0
    assert [occlusion_level(v) for v in (0.0, 0.005, 0.3, 0.5, 0.51)] == [0, 0, 1, 1, 2]


def test_rasteriser_counts_pixel_centres_of_overlapping_triangles():
    rng = np.random.default_rng(1)
    tris = rng.uniform(-3, 15, (40, 3, 2))
    ys, xs = np.mgrid[-10:25, -10:25]
    centres = np.stack([xs, ys], -1).reshape(-1, 2)[:, None, :]

    def inside(t):
        a, b, c = t[:, 0][None], t[:, 1][None], t[:, 2][None]
        def cross(p, q):
            d = centres - p
            return (q[..., 0] - p[..., 0]) * d[..., 1] - (q[..., 1] - p[..., 1]) * d[..., 0]
        e = np.stack([cross(a, b), cross(b, c), cross(c, a)])
        return ((e >= 0).all(0) | (e <= 0).all(0)).any(axis=1)

    assert _covered(tris) == inside(tris).sum()
    x, y = centres[:, 0, 0], centres[:, 0, 1]
    in_frame = inside(tris) & (x >= 0) & (x <= 9) & (y >= 2) & (y <= 7)
    assert _covered(tris, rows=(2, 7), cols=(0, 9)) == in_frame.sum()
    square = np.array([[[-0.5, -0.5], [9.5, -0.5], [9.5, 9.5]], [[-0.5, -0.5], [9.5, 9.5], [-0.5, 9.5]]])
    assert _covered(square) == 100  # a 10 x 10 px square, shared diagonal counted once
    assert _covered(np.concatenate([square, square[:, ::-1]])) == 100  # front and back faces


def test_near_plane_clipping_and_silhouette():
    tri = np.array([[[0.0, 0.0, 1.0], [1.0, 0.0, -1.0], [0.0, 1.0, -1.0]]])  # one vertex in front
    clipped = clip_near(tri, near=0.5)
    assert clipped.shape == (1, 3, 3) and (clipped[..., 2] >= 0.5 - 1e-12).all()
    quad = clip_near(np.array([[[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, -1.0]]]), near=0.5)
    assert quad.shape == (2, 3, 3) and (quad[..., 2] >= 0.5 - 1e-12).all()
    assert clip_near(-tri - 5).shape == (0, 3, 3)
    K = np.array([[10.0, 0, 4.5], [0, 10.0, 4.5], [0, 0, 1]])
    sil = silhouette(np.array([[[-0.2, -0.2, 1.0], [0.2, -0.2, 1.0], [0.2, 0.2, 1.0]]]), Lens(K), 10, 10)
    assert sil.amodal_box == pytest.approx([3.0, 3.0, 4.0, 4.0])
    assert sil.truncation == 0.0 and sil.area == sil.area_in_frame > 0


def test_huge_silhouettes_are_measured_on_a_shrunk_raster(monkeypatch):
    square = np.array([[[0.0, 0.0], [200.0, 0.0], [200.0, 100.0]], [[0.0, 0.0], [200.0, 100.0], [0.0, 100.0]]])
    exact = _amodal_area(square)
    monkeypatch.setattr(silhouettes, "MAX_ROW_SPANS", 50)
    assert _amodal_area(square) == pytest.approx(exact, rel=0.05)
