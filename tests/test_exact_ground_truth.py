"""The hard pixels, on real Cycles renders: object boundaries of fast drones, sub-pixel edges and
propeller blades, occlusions, super-resolved ground truth, all against analytic geometry.

A camera at the origin looks along +y (f = 80 / tan 30 deg px at 160 px wide, principal point
(79.5, 59.5)) at a textured wall; world x is image x, world z is image -y.
"""

import math

import cv2
import h5py
import numpy as np
import pytest

from analytic import box_rectangle, inside, near_edge, predicted_flow
from blendgen import conventions
from blendgen.export.samples import read_samples
from blendgen.export.source import RenderedSequence
from blendgen.exr import read_channels
from blendgen.formats.dpt import read_dpt
from blendgen.formats.masks import read_mask8, read_mask16
from conftest import blendgen, tiny_recipe, write_recipe
from targets import write_target_library

pytestmark = pytest.mark.render

W, H = 160, 120
F = 80 / math.tan(math.radians(30))
CX, CY = (W - 1) / 2, (H - 1) / 2
BASELINE = 0.3
QUAD_SPEED = 0.8  # m per frame at 2.5 m: 44 px/frame
SLIDE = 0.5  # m per frame of the sliding plate, at 4 m


def wall(y, size, z=1.5):
    return {"shape": "plane", "size": [*size, 0], "position": [0, y, z], "rotation": [90, 0, 0], "texture": "noise"}


def camera(baseline=BASELINE):
    return {"fov": 60, "baseline": baseline, "position": [0, 0, 1.5], "look_at": [0, 5, 1.5]}


def crossing_quad(z=2.3):
    return {"name": "quad", "model": "large_quad", "rpm": 9000,
            "flight": {"points": [[-QUAD_SPEED, 2.5, z], [QUAD_SPEED, 2.5, z]], "smooth": False}}


def plate(name, library, points):
    return {"name": name, "library": str(library), "collection": "target", "rpm": 0,
            "flight": {"points": points, "smooth": False}}


def render(folder, recipe):
    blendgen("render", write_recipe(folder, recipe), "-o", folder / "out")
    return folder / "out", RenderedSequence.load(folder / "out" / "renders" / recipe["name"])


def png(out, product, seq, frame):
    return out / "training" / product / seq.name / f"{conventions.frame_name(frame)}.png"


def boundary(mask):
    """Pixels of ``mask`` with a 4-neighbour outside it."""
    return mask & (cv2.erode(mask.astype(np.uint8), np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], np.uint8)) == 0)


# --- a fast quad crossing a wall and a plate sliding out of the frame, 16 beauty samples ---------------

SLIDER_SIZE = (0.01, 0.8, 0.8)  # thin along its local x: flying along +x, it faces the camera


@pytest.fixture(scope="module")
def crossing(tmp_path_factory):
    folder = tmp_path_factory.mktemp("crossing")
    library = write_target_library(folder / "slider.blend", size=SLIDER_SIZE)
    recipe = tiny_recipe(
        name="crossing", frames=3, resolution=[W, H], render={"samples": 16},
        scene={"kind": "empty", "objects": [wall(10, [30, 20])]}, camera=camera(),
        drones=[crossing_quad(), plate("slider", library, [[1.3, 4, 1.0], [1.3 + 2 * SLIDE, 4, 1.0]])])
    return render(folder, recipe)


def test_fast_drone_flow_is_its_rigid_motion_at_every_pixel_boundaries_included(crossing):
    out, seq = crossing
    drone_of, part_of = seq.object_tables
    for index in range(seq.frame_count):
        samples, _ = read_samples(seq, "left", index, with_flow=False)
        quad = drone_of[samples.objects] == 1
        edge = boundary(quad)
        assert quad.sum() > 80 and edge.sum() > 50 and (part_of[samples.objects] == 2).sum() > 5
        near = (cv2.dilate(quad.astype(np.uint8), np.ones((7, 7), np.uint8)) > 0) & ~quad  # within 3 px
        for product, to_index in (("flow", index + 1), ("flow_backward", index - 1)):
            if not 0 <= to_index < seq.frame_count:
                continue
            exported = cv2.readOpticalFlow(str(out / "training" / product / "crossing" /
                                                f"{conventions.frame_name(index + 1)}.flo"))
            truth = predicted_flow(seq, samples.depth, samples.objects, index, to_index)
            error = np.linalg.norm(exported - truth, axis=-1)
            assert np.linalg.norm(truth, axis=-1)[quad].min() > 20  # > 20 px/frame
            assert np.percentile(error[quad], 99) < 0.05 and error[edge].max() < 0.05
            assert np.percentile(error[near], 99) < 0.05
            assert error.max() < 0.05  # flow, depth and Object Index agree at every pixel


def test_depth_is_exact_on_every_pixel_of_plate_and_wall(crossing):
    out, seq = crossing
    for frame in (1, 2, 3):
        depth = read_dpt(out / "training" / "depth" / "crossing" / f"{conventions.frame_name(frame)}.dpt")
        ids = read_mask16(png(out, "instance_masks", seq, frame))
        assert np.allclose(depth[ids == 0], 10.0, rtol=1e-5)  # the wall: all that is not a drone
        assert np.allclose(depth[ids == 2], 4.0 - SLIDER_SIZE[0] / 2, atol=SLIDER_SIZE[0] + 1e-5)


def test_masks_follow_the_pixel_centre_rule(crossing):
    out, seq = crossing
    for index in range(seq.frame_count):
        rectangle = box_rectangle(seq, index, 2, SLIDER_SIZE)
        ids = read_mask16(png(out, "instance_masks", seq, index + 1))
        sure = ~near_edge(rectangle, W, H, 0.15)  # the back face peeks out by < 0.1 px at the corners
        assert ((ids == 2) == inside(rectangle, W, H))[sure].all()
        assert (ids == 2).sum() > 200


def test_parts_label_propeller_pixels_on_the_blades(crossing):
    out, seq = crossing
    frame = seq.metadata["frames"][1]
    parts = cv2.imread(str(png(out, "parts", seq, 2)), cv2.IMREAD_UNCHANGED)
    ids = read_mask16(png(out, "instance_masks", seq, 2))
    assert set(np.unique(parts)) == {0, 1, 2} and ((parts > 0) == (ids > 0)).all()
    depth = read_dpt(out / "training" / "depth" / "crossing" / "frame_0002.dpt")
    ys, xs = np.nonzero(parts == 2)
    points = conventions.pixel_rays(seq.K(), W, H)[ys, xs] * depth[ys, xs, None]
    pose = seq.camera_pose(1)
    world = points @ pose[:3, :3].T + pose[:3, 3]
    quad = next(d for d in frame["drones"] if d["id"] == 1)
    names = seq.metadata["drones"][0]["propellers"]
    local = [(world - np.asarray(quad["parts"][n])[:3, 3]) @ np.asarray(quad["parts"][n])[:3, :3] for n in names]
    # every propeller pixel shows a point on a blade: within a rotor radius (9 cm) of an axis, in its plane
    on_blade = np.any([(np.hypot(p[:, 0], p[:, 1]) < 0.092) & (np.abs(p[:, 2]) < 0.006) for p in local], axis=0)
    assert len(ys) > 5 and on_blade.all()


def _rows(*rectangles, pad=2):
    top = min(r[2] for r in rectangles) - pad
    bottom = max(r[3] for r in rectangles) + pad
    return (np.arange(H) >= top)[:, None] & (np.arange(H) <= bottom)[:, None] & np.ones((1, W), bool)


def test_flow_occlusions_and_out_of_frame_are_the_analytic_sets(crossing):
    out, seq = crossing
    shift = F * SLIDE / (4.0 - SLIDER_SIZE[0] / 2)  # px/frame of the plate's front face
    columns = np.arange(W)[None, :] * np.ones((H, 1))
    for index in range(seq.frame_count):
        here = box_rectangle(seq, index, 2, SLIDER_SIZE)
        plate_now = inside(here, W, H)
        for product, oof_product, to_index in (("occlusions", "outofframe_flow", index + 1),
                                               ("occlusions_backward", "outofframe_flow_backward", index - 1)):
            if not 0 <= to_index < seq.frame_count:
                continue
            there = box_rectangle(seq, to_index, 2, SLIDER_SIZE)
            window = _rows(here, there)  # rows of the plate only: the quad flies far above
            sure = window & ~near_edge(here, W, H, 1.0) & ~near_edge(there, W, H, 1.0)
            unmatched = read_mask8(png(out, product, seq, index + 1))
            out_of_frame = read_mask8(png(out, oof_product, seq, index + 1))
            # the wall behind where the plate will be is hidden; the plate's own points that move past the
            # right image edge are out of frame (the static wall never leaves it)
            hidden = inside(there, W, H) & ~plate_now
            leaving = plate_now & (columns + shift * (to_index - index) > W - 0.5)
            assert (out_of_frame[window] == leaving[window]).all() and (out_of_frame & ~window).sum() == 0
            assert (unmatched[sure] == (hidden | leaving)[sure]).all()
            assert hidden[sure].sum() > 50 and (leaving.sum() > 50) == (product == "occlusions" and index == 1)


def test_stereo_occlusions_and_out_of_frame_are_the_analytic_sets(crossing):
    out, seq = crossing
    wall_d, plate_d = F * BASELINE / 10.0, F * BASELINE / (4.0 - SLIDER_SIZE[0] / 2)
    x = np.arange(W)[None, :] * np.ones((H, 1))
    for index in range(seq.frame_count):
        left, right, top, bottom = box_rectangle(seq, index, 2, SLIDER_SIZE)
        occluded = read_mask8(png(out, "occlusions_stereo", seq, index + 1))
        # a wall point x is seen in the right view at x - wall_d, where the plate shows from left - plate_d on
        shadow = (x - wall_d >= left - plate_d) & (x < left)
        rows = inside((0, W, top, bottom), W, H)
        sure = rows & (np.abs(x - (left - plate_d + wall_d)) > 1) & (np.abs(x - left) > 1)
        assert (occluded[sure] == shadow[sure]).all() and shadow[sure].sum() > 50
        below_the_quad = np.arange(H)[:, None] > 50
        assert not occluded[below_the_quad & ~_rows((left, right, top, bottom))].any()
        out_of_frame = read_mask8(png(out, "outofframe", seq, index + 1))
        assert (out_of_frame == (x - wall_d < -0.5)).all()  # the wall fills the left edge


# --- super-resolved ground truth, k = 2: a static plate with an edge on a pixel centre, the quad -------

PLATE_SIZE = (0.7, 0.01, 0.7)
EDGE_COLUMN = 60  # the plate's left edge passes 0.001 px right of this column's centre


@pytest.fixture(scope="module")
def superres(tmp_path_factory):
    folder = tmp_path_factory.mktemp("superres")
    library = write_target_library(folder / "plate.blend", size=PLATE_SIZE)
    front = 4.0 - PLATE_SIZE[1] / 2
    left = (EDGE_COLUMN + 0.001 - CX) * front / F
    centre = [left + PLATE_SIZE[0] / 2, 4.0, 1.5]
    recipe = tiny_recipe(
        name="superres", frames=3, resolution=[W, H], render={"samples": 4},
        ground_truth={"supersample": 2},
        scene={"kind": "empty", "objects": [wall(10, [30, 6], z=0.0)]},  # wall below z = 3, sky above
        camera=camera(), drones=[crossing_quad(), plate("plate", library, [centre, [centre[0], 4.001, 1.5]])])
    return render(folder, recipe)


def coverage_of(out, seq, frame, drone):
    with np.load(out / "training" / "coverage" / seq.name / f"{conventions.frame_name(frame)}.npz") as npz:
        ids, shares = list(npz["ids"]), npz["coverage"]
    return shares[ids.index(drone)] if drone in ids else np.zeros((H, W), np.float32)


def test_coverage_of_a_sub_pixel_edge_and_of_a_whole_plate(superres):
    out, seq = superres
    k = 2
    rectangle = box_rectangle(seq, 0, 2, PLATE_SIZE)
    share = coverage_of(out, seq, 1, 2)
    rows = inside((0, W, rectangle[2], rectangle[3]), W, H, margin=1)[:, W // 2]
    assert rows.sum() > 15
    assert np.all(np.abs(share[rows, EDGE_COLUMN] - 0.5) <= 1 / k**2)  # half of the column is covered
    assert (share[rows, EDGE_COLUMN] == 0.5).all()  # exactly: two of its four sub-pixels
    assert (share[rows, EDGE_COLUMN - 1] == 0).all() and (share[rows, EDGE_COLUMN + 1] == 1).all()
    expected = conventions.subsamples(inside(rectangle, W, H, scale=k), k).mean(axis=-1)
    sure = ~near_edge(rectangle, W, H, 0.15)
    assert np.array_equal(share[sure], expected[sure])
    mask = read_mask16(png(out, "instance_masks", seq, 1)) == 2
    assert (mask == inside(rectangle, W, H))[sure].all()  # the standard mask: the pixel-centre rule


def test_detail_map_marks_the_crossing_drone_boundary_and_no_plane_pixel(superres):
    out, seq = superres
    for frame in (1, 2):
        detail = read_mask8(png(out, "detail", seq, frame))
        quad = coverage_of(out, seq, frame, 1)
        mixed = (quad > 0) & (quad < 1)
        assert mixed.sum() > 40 and detail[mixed].all()  # the drone boundary: drone and wall sub-pixels
        assert not detail[quad == 0].any()  # still wall, sky and plate: no pixel, edges of static things included


def test_super_resolved_flow_and_disparity_in_spring_files(superres):
    out, seq = superres
    k, spring = 2, out / "spring" / "train" / "superres"
    _, fine = read_samples(seq, "left", 0, with_flow=False)
    with h5py.File(spring / "flow_FW_left" / "flow_FW_left_0001.flo5", "r") as f:  # as Spring's readFlo5Flow
        flow = f["flow"][()]
    with h5py.File(spring / "disp1_left" / "disp1_left_0001.dsp5", "r") as f:  # as Spring's readDsp5Disp
        disparity = f["disparity"][()]
    assert flow.shape == (k * H, k * W, 2) and disparity.shape == (k * H, k * W)
    truth = predicted_flow(seq, fine.depth, fine.objects, 0, 1, scale=k)
    assert np.abs(flow - truth).max() < 0.05  # every sub-pixel, sky included, in standard-resolution px
    assert np.isinf(fine.depth).sum() > 1000 and (disparity[np.isinf(fine.depth)] == 0).all()
    plate_fine = seq.object_tables[0][fine.objects] == 2
    assert np.allclose(disparity[plate_fine], F * BASELINE / (4.0 - PLATE_SIZE[1] / 2), atol=2e-3)
    assert np.allclose(disparity[fine.objects == 0], np.where(np.isinf(fine.depth), 0, F * BASELINE / 10)[
        fine.objects == 0], rtol=1e-5)
    assert sorted(p.name for p in (spring / "flow_BW_left").iterdir()) == ["flow_BW_left_0002.flo5",
                                                                          "flow_BW_left_0003.flo5"]
    clean = out / "training" / "clean" / "superres" / "frame_0001.png"
    assert (spring / "frame_left" / "frame_left_0001.png").samefile(clean)
    assert (spring / "maps" / "detailmap_flow_FW_left" / "detailmap_flow_FW_left_0001.png").samefile(
        png(out, "detail", seq, 1))
    extrinsics = np.loadtxt(spring / "cam_data" / "extrinsics.txt").reshape(-1, 4, 4)
    assert np.allclose(extrinsics[1] @ seq.camera_pose(1), np.eye(4))
    assert np.allclose(np.loadtxt(spring / "cam_data" / "intrinsics.txt")[0], [F, F, CX, CY])


def test_rigid_and_sky_maps(superres):
    out, seq = superres
    for frame in (1, 2, 3):
        touched = (coverage_of(out, seq, frame, 1) > 0) | (coverage_of(out, seq, frame, 2) > 0)
        rigid, sky = (read_mask8(png(out, name, seq, frame)) for name in ("rigid", "sky"))
        assert (rigid == ~touched).all()
        # the wall's top edge (z = 3 at 10 m) is at image y = 38.7: sub-pixel rows 38.25 and 38.75
        sky_rows = (np.arange(H) <= 38)[:, None] & np.ones((1, W), bool)
        assert (sky == (sky_rows & ~touched)).all()


# --- super-resolved ground truth, k = 3: blades thinner than a pixel; centres are sub-pixels ---------------

@pytest.fixture(scope="module")
def thin_blades(tmp_path_factory):
    folder = tmp_path_factory.mktemp("blades")
    recipe = tiny_recipe(
        name="blades", frames=2, resolution=[96, 72], render={"samples": 1}, ground_truth={"supersample": 3},
        scene={"kind": "empty"},  # looking straight down on the quad 4 m below
        camera={"fov": 60, "baseline": None, "position": [0, 0, 4], "look_at": [0, 0.001, 0]},
        drones=[{"name": "far", "model": "large_quad", "rpm": 3000,  # blades 1.8 cm wide at 4 m: 0.37 px
                 "flight": {"points": [[0, 0, 0], [0, 0.001, 0]], "smooth": False}}])
    return render(folder, recipe)


def test_blades_thinner_than_a_pixel_appear_in_coverage_where_the_mask_misses_them(thin_blades):
    out, seq = thin_blades
    k = 3
    _, fine = read_samples(seq, "left", 0, with_flow=False)
    propeller_sub = conventions.subsamples(seq.object_tables[1][fine.objects] == conventions.PART_PROPELLER, k)
    mask = read_mask16(png(out, "instance_masks", seq, 1)) == 1
    share = coverage_of(out, seq, 1, 1)
    missed = (share > 0) & ~mask
    assert (missed & propeller_sub.any(axis=-1)).sum() >= 3  # blade sub-pixels in pixels the mask leaves out


def test_odd_supersample_takes_the_standard_ground_truth_from_the_central_sub_pixels(thin_blades):
    out, seq = thin_blades
    k = 3
    assert not any(".Depth." in name for name in read_channels(seq.exr("left", 1)))  # beauty only
    flow = cv2.readOpticalFlow(str(out / "training" / "flow" / "blades" / "frame_0001.flo"))
    with h5py.File(out / "spring" / "train" / "blades" / "flow_FW_left" / "flow_FW_left_0001.flo5", "r") as f:
        fine = f["flow"][()]
    assert np.array_equal(flow, fine[k // 2::k, k // 2::k])
    _, samples = read_samples(seq, "left", 0, with_flow=False)
    depth = read_dpt(out / "training" / "depth" / "blades" / "frame_0001.dpt")
    assert np.array_equal(depth, conventions.central_subsample(samples.depth, k))
    ids = read_mask16(png(out, "instance_masks", seq, 1))
    assert np.array_equal(ids, seq.object_tables[0][conventions.central_subsample(samples.objects, k)])
    assert (ids > 0).sum() > 10
