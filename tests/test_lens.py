"""Lens distortion (``camera.lens``): OpenCV's Brown–Conrady and fisheye models, their validation, the
calibration file, and the labels of real distorted Cycles renders against analytic geometry.

The analytic truth never uses blendgen.lens: each pixel's ray comes from OpenCV (``cv2.undistortPointsIter``,
``cv2.fisheye.undistortPoints``) with the calibration the export wrote, points are projected with
``cv2.projectPoints`` (``cv2.fisheye.projectPoints``), and the scene's planes and boxes are intersected
with those rays in closed form.
"""

import math

import cv2
import numpy as np
import pytest

from blendgen import conventions
from blendgen.formats.calibration import calibration_text, read_calibration
from blendgen.formats.dpt import read_dpt
from blendgen.export.samples import read_samples
from blendgen.formats.masks import read_mask8, read_mask16
from blendgen.formats.pfm import read_pfm
from blendgen.export.silhouettes import silhouette
from blendgen.export.source import RenderedSequence
from blendgen.exr import read_channels
from blendgen.batch import resolve_batch
from blendgen.lens import Lens, lens_problem
from blendgen.recipe import RecipeError, resolve_recipe
from conftest import blendgen, tiny_recipe, write_recipe
from targets import write_target_library

SUPERSAMPLE = {"brown_conrady": 1, "fisheye": 3}  # the fisheye's labels come from its super-resolved render
BASELINE = {"brown_conrady": 0.6, "fisheye": None}  # the Brown–Conrady camera is a stereo pair
LENSES = {
    "brown_conrady": {"model": "brown_conrady", "k1": -0.25, "k2": 0.08, "p1": 0.002, "p2": -0.003, "k3": -0.01},
    "fisheye": {"model": "fisheye", "k1": 0.05, "k2": -0.02, "k3": 0.01, "k4": -0.002},
}
CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-15)
W, H = 64, 48


def opencv_project(lens: Lens, points_cam: np.ndarray) -> np.ndarray:
    """Camera-frame points (N,3) -> pixels (N,2) with OpenCV's own projection of the lens's model."""
    points = np.ascontiguousarray(points_cam, dtype=np.float64).reshape(-1, 1, 3)
    D, zero = np.array(lens.distortion, dtype=np.float64), np.zeros(3)
    if lens.model == "fisheye":
        return cv2.fisheye.projectPoints(points, zero, zero, lens.K, D)[0][:, 0]
    return cv2.projectPoints(points, zero, zero, lens.K, D)[0][:, 0]


def opencv_rays(lens: Lens, pixels: np.ndarray) -> np.ndarray:
    """Pixels (N,2) -> normalised ray directions (N,3), z = 1, with OpenCV's undistortion."""
    src = np.ascontiguousarray(pixels, dtype=np.float64).reshape(-1, 1, 2)
    D = np.array(lens.distortion, dtype=np.float64)
    if lens.model == "fisheye":
        xy = cv2.fisheye.undistortPoints(src, lens.K, D, criteria=CRITERIA)[:, 0]
    else:
        xy = cv2.undistortPointsIter(src, lens.K, D, None, None, CRITERIA)[:, 0]
    return np.concatenate([xy, np.ones((len(xy), 1))], axis=1)


# --- the models, without Blender ------------------------------------------------------------------


@pytest.mark.parametrize("model", LENSES)
def test_lens_projects_as_opencv_and_opencv_undistorts_it_from_the_written_calibration(model, tmp_path):
    spec = LENSES[model]
    lens = Lens(conventions.intrinsics(W, H, 38.0), model, tuple(spec[k] for k in spec if k != "model")
                if model == "fisheye" else (spec["k1"], spec["k2"], spec["p1"], spec["p2"], spec["k3"]))
    assert lens_problem(lens, W, H) is None
    path = tmp_path / "calibration.yaml"
    path.write_text(calibration_text(lens, W, H))
    written, width, height = read_calibration(path)
    assert (width, height, written.model) == (W, H, model) and np.array_equal(written.K, lens.K)
    assert written.distortion == lens.distortion
    rng = np.random.default_rng(3)
    points = np.c_[rng.uniform(-1.2, 1.2, (500, 2)), rng.uniform(1.0, 3.0, (500, 1))]
    pixels = lens.project(points)
    assert np.abs(pixels - opencv_project(written, points)).max() < 1e-9
    normalised = points[:, :2] / points[:, 2:]
    assert np.abs(opencv_rays(written, pixels)[:, :2] - normalised).max() < 1e-9  # OpenCV inverts the model
    assert np.abs(lens.undistort(pixels) - normalised).max() < 1e-9
    rays = lens.rays(W, H)  # every pixel centre's ray projects back onto it
    grid = np.stack(np.meshgrid(np.arange(W), np.arange(H)), -1).reshape(-1, 2)
    assert np.abs(opencv_project(written, rays.reshape(-1, 3)) - grid).max() < 1e-9
    assert lens.project(np.array([[0.1, 0.2, -1.0]])).tolist() == [[pytest.approx(np.nan, nan_ok=True)] * 2]


def _resolved(tmp_path, **camera):
    recipe = tiny_recipe(name="lensed", resolution=[W, H], camera={"fov": 70, "baseline": None, **camera})
    return resolve_recipe(recipe, tmp_path / "lensed.yaml", {})


@pytest.mark.parametrize("lens, error", [
    ({"k1": 0.1}, "camera.lens.model: required key is missing"),
    ({"model": "fisheye", "p1": 0.1}, "camera.lens.p1: unknown key 'p1' for model 'fisheye' (it belongs to model "
     "'brown_conrady')"),
    ({"model": "brown_conrady", "k1": -0.9}, "camera.lens: expected a distortion that can be inverted over the frame"),
    ({"model": "brown_conrady", "k1": "x"}, "camera.lens.k1: expected a number"),
    ({"model": "pinhole"}, "camera.lens.model: expected one of 'brown_conrady', 'fisheye'"),
])
def test_bad_lenses_stop_with_one_line(tmp_path, lens, error):
    with pytest.raises(RecipeError) as caught:
        _resolved(tmp_path, lens=lens)
    assert error in str(caught.value) and "\n" not in str(caught.value)


def test_lens_validation_needs_the_frame_inside_the_model(tmp_path):
    wide = Lens(conventions.intrinsics(W, H, 24.0), "fisheye", (0.0, 0.0, 0.0, 0.0))  # 95 deg at the corners
    assert "within 90 deg" in lens_problem(wide, W, H)
    assert lens_problem(Lens(conventions.intrinsics(W, H, 24.0), "fisheye", (0.05, 0.0, 0.0, 0.0)), W, H) is None
    stereo = _resolved(tmp_path, baseline=0.1, lens=LENSES["fisheye"])
    assert stereo["outputs"]["disparity"] and not stereo["outputs"]["stereo_matching"]
    with pytest.raises(RecipeError, match="outputs.stereo_matching: expected false with camera.lens"):
        resolve_recipe(tiny_recipe(name="sgbm", camera={"fov": 70, "baseline": 0.1, "lens": LENSES["fisheye"]},
                                   outputs={"stereo_matching": True}), tmp_path / "sgbm.yaml", {})
    with pytest.raises(RecipeError, match="render.device: expected cpu with camera.lens"):
        resolve_recipe(tiny_recipe(name="gpu", camera={"fov": 70, "baseline": None, "lens": LENSES["fisheye"]},
                                   render={"device": "gpu"}), tmp_path / "gpu.yaml", {})
    assert _resolved(tmp_path, lens=LENSES["fisheye"])["camera"]["lens"] == LENSES["fisheye"]
    assert _resolved(tmp_path)["camera"]["lens"] is None


# --- real renders: a wall and a floor (planes), a box, a sliding plate, a crossing quad, the sky ------

PLATE = (0.01, 0.8, 0.8)  # thin along its local x: flying along +x, it faces the camera
BOX = ((-1.2, 5.0, 1.8), 0.6)  # centre, edge: above the horizon, clear of the floor line
WALL_Y, WALL_TOP = 10.0, 3.5  # above the wall: the sky (the world background)


@pytest.fixture(scope="module", params=list(LENSES))
def lensed(request, tmp_path_factory):
    folder = tmp_path_factory.mktemp(request.param)
    library = write_target_library(folder / "plate.blend", size=PLATE)
    recipe = tiny_recipe(
        name=f"lens_{request.param}", frames=3, resolution=[W, H], render={"samples": 2, "film_transparent": True},
        ground_truth={"supersample": SUPERSAMPLE[request.param]},
        scene={"kind": "empty", "objects": [
            {"shape": "plane", "size": [30, 4, 0], "position": [0, WALL_Y, 1.5], "rotation": [90, 0, 0],
             "texture": "noise"},
            {"shape": "plane", "size": [30, 30, 0], "position": [0, 5, 0], "texture": "noise"},
            {"shape": "box", "size": [BOX[1]] * 3, "position": list(BOX[0])}]},
        camera={"fov": 80, "baseline": BASELINE[request.param], "lens": LENSES[request.param],
                "look_at": [0, WALL_Y, 1.5],
                "flight": {"points": [[0, 0, 1.5], [0.3, 0.1, 1.6]], "smooth": False}},
        drones=[{"name": "quad", "model": "large_quad", "rpm": 9000,
                 "flight": {"points": [[-0.6, 1.6, 1.8], [0.6, 1.6, 1.8]], "smooth": False}},
                {"name": "plate", "library": str(library), "collection": "target", "rpm": 0,
                 "flight": {"points": [[0.6, 4, 1.0], [1.6, 4, 1.0]], "smooth": False}}])
    blendgen("render", write_recipe(folder, recipe), "-o", folder / "out")
    out = folder / "out"
    seq = RenderedSequence.load(out / "renders" / recipe["name"])
    lens, width, height = read_calibration(out / "training" / "calibration" / f"{seq.name}.yaml")
    assert (width, height) == (W, H)
    return out, seq, lens


def _slab(origin, direction, lo, hi):
    """Ray parameter (N,) of the first hit of rays origin + t direction (N,3) with the box [lo, hi]; inf = none."""
    with np.errstate(divide="ignore", invalid="ignore"):
        a, b = (lo - origin) / direction, (hi - origin) / direction
    near = np.nanmax(np.minimum(a, b), axis=1)
    far = np.nanmin(np.maximum(a, b), axis=1)
    return np.where((near <= far) & (near > 0), near, np.inf)


WALL, FLOOR, CUBE, PLATE_FACE = range(4)  # the analytic surfaces; the plate is object 2, the rest the scene (0)


def analytic_hits(seq, lens, index, pixels, view="left"):
    """(planar depth, surface: WALL .. PLATE_FACE, -1 = none) of the rays through ``pixels`` (N,2) at frame
    ``index``: the wall, the floor, the box and the plate, in closed form."""
    pose = seq.camera_pose(index, view)
    rays = opencv_rays(lens, pixels)
    origin, direction = pose[:3, 3], rays @ pose[:3, :3].T  # world frame; t is the planar depth (ray z = 1)
    origin = np.broadcast_to(origin, direction.shape)
    big = 1e3
    wall = _slab(origin, direction, np.array([-15, WALL_Y, -big]), np.array([15, WALL_Y + 1, WALL_TOP]))
    floor = _slab(origin, direction, np.array([-15, -10, -1.0]), np.array([15, 20, 0.0]))
    centre, edge = np.array(BOX[0]), BOX[1]
    box = _slab(origin, direction, centre - edge / 2, centre + edge / 2)
    body = np.asarray(next(d for d in seq.metadata["frames"][index]["drones"] if d["id"] == 2)["world_from_body"])
    local_origin = (origin - body[:3, 3]) @ body[:3, :3]
    plate = _slab(local_origin, direction @ body[:3, :3], -np.array(PLATE) / 2, np.array(PLATE) / 2)
    hits = np.stack([wall, floor, box, plate], axis=1)
    depth = hits.min(axis=1)
    return depth, np.where(np.isinf(depth), -1, np.argmin(hits, axis=1))


def sure_hits(seq, lens, index, step=0.01):
    """analytic_hits of every pixel centre (H,W), and where they are sure: the same surface for rays 0.01 px
    away in each direction (no edge passes that close)."""
    grid = np.stack(np.meshgrid(np.arange(W, dtype=float), np.arange(H, dtype=float)), -1).reshape(-1, 2)
    depth, surface = analytic_hits(seq, lens, index, grid)
    sure = np.ones(len(grid), bool)
    for offset in ([step, 0], [-step, 0], [0, step], [0, -step]):
        sure &= analytic_hits(seq, lens, index, grid + offset)[1] == surface
    return depth.reshape(H, W), surface.reshape(H, W), sure.reshape(H, W)


@pytest.mark.render
def test_depth_and_masks_are_the_distorted_rays_point_samples(lensed):
    out, seq, lens = lensed
    for index in range(seq.frame_count):
        name = conventions.frame_name(index + 1)
        depth = read_dpt(out / "training" / "depth" / seq.name / f"{name}.dpt")
        radial = read_dpt(out / "training" / "depth_radial" / seq.name / f"{name}.dpt")
        ids = read_mask16(out / "training" / "instance_masks" / seq.name / f"{name}.png")
        truth, surface, sure = sure_hits(seq, lens, index)
        analytic = sure & (ids != 1)  # the quad is not analytic: it hides what is behind it
        plate = surface == PLATE_FACE
        assert analytic.sum() > 0.8 * W * H and plate[analytic].sum() > 20 and (surface == CUBE).sum() > 10
        assert (ids[analytic] == np.where(plate, 2, 0)[analytic]).all()  # the plate's mask, pixel for pixel
        # the distance along the ray through the pixel centre (what Cycles renders): within float precision, or
        # within the change a 0.01 px shift of the ray makes; the planar depth is its z
        grid = np.stack(np.meshgrid(np.arange(W, dtype=float), np.arange(H, dtype=float)), -1).reshape(-1, 2)
        length = np.linalg.norm(opencv_rays(lens, grid), axis=1).reshape(H, W)
        sky = ~np.isfinite(truth)
        assert sky[analytic].sum() > 20 and (np.isinf(depth) == sky)[analytic].all()
        assert np.isinf(radial[sky & analytic]).all()
        finite = analytic & ~sky
        with np.errstate(invalid="ignore"):
            shift = np.max([np.abs(analytic_hits(seq, lens, index, grid + step)[0] * np.linalg.norm(
                opencv_rays(lens, grid + step), axis=1) - (truth * length).reshape(-1)).reshape(H, W)
                for step in ([0.01, 0], [0, 0.01])], axis=0)
            assert (np.abs(radial - truth * length) <= 1e-5 * truth * length + shift)[finite].all()
        assert np.allclose(depth[~sky], (radial / length)[~sky], rtol=1e-6)
        quad = ids == 1
        assert quad.sum() > 8 and (depth[quad] < truth[quad]).all()  # in front of what it hides


@pytest.mark.render
def test_rays_meet_the_floor_where_opencv_says_within_five_hundredths_of_a_pixel(lensed):
    """A floor point's planar depth changes with the ray's elevation: the rendered depth on the floor is
    that of OpenCV's ray through the pixel centre to within the depth change of a 0.05 px shift."""
    out, seq, lens = lensed
    depth = read_dpt(out / "training" / "depth" / seq.name / "frame_0001.dpt")
    grid = np.stack(np.meshgrid(np.arange(W, dtype=float), np.arange(H, dtype=float)), -1).reshape(-1, 2)
    truth, surface, sure = (a.reshape(-1) for a in sure_hits(seq, lens, 0))
    shifted = analytic_hits(seq, lens, 0, grid + [0, 0.05])[0]
    ids = read_mask16(out / "training" / "instance_masks" / seq.name / "frame_0001.png").reshape(-1)
    floor = sure & (surface == FLOOR) & (ids == 0)
    assert floor.sum() > 100
    with np.errstate(invalid="ignore"):  # inf - inf on the sky
        assert (np.abs(depth.reshape(-1) - truth) < np.abs(shifted - truth))[floor].all()


@pytest.mark.render
def test_straight_world_lines_bend_as_opencv_projects_them(lensed):
    """The floor meets the wall in a straight world line; below its projection (cv2.projectPoints of the
    line's points) the depth is the floor's, above it the wall's, at every pixel more than 0.05 px away."""
    out, seq, lens = lensed
    depth = read_dpt(out / "training" / "depth" / seq.name / "frame_0001.dpt")
    ids = read_mask16(out / "training" / "instance_masks" / seq.name / "frame_0001.png")
    line = np.c_[np.linspace(-15, 15, 20001), np.full(20001, WALL_Y), np.zeros(20001)]
    camera = conventions.world_to_camera(seq.camera_pose(0), line)
    curve = opencv_project(lens, camera[camera[:, 2] > 0.5])
    inside = (curve[:, 0] > 0) & (curve[:, 0] < W - 1)
    assert np.ptp(curve[inside, 1]) > 0.5  # it bends
    row = np.interp(np.arange(W), curve[:, 0], curve[:, 1])[None, :]
    rows = np.arange(H)[:, None]
    wall = depth > WALL_Y - 1e-3  # planar depth 10 on the wall (the camera looks along +y at frame 1)
    keep = (np.abs(rows - row) > 0.05) & (np.abs(rows - row) < 4) & (ids == 0)
    assert keep.sum() > 3 * W and ((rows < row) == wall)[keep].all()


@pytest.mark.render
def test_flow_is_the_rigid_motion_of_each_distorted_pixels_point_at_every_pixel(lensed):
    out, seq, lens = lensed
    grid = np.stack(np.meshgrid(np.arange(W, dtype=float), np.arange(H, dtype=float)), -1).reshape(-1, 2)
    rays = opencv_rays(lens, grid)
    for index in range(seq.frame_count):
        name = conventions.frame_name(index + 1)
        depth = read_dpt(out / "training" / "depth" / seq.name / f"{name}.dpt").reshape(-1)
        ids = read_mask16(out / "training" / "instance_masks" / seq.name / f"{name}.png").reshape(-1)
        truth_depth, _, sure = (a.reshape(-1) for a in sure_hits(seq, lens, index))
        analytic = sure & (ids != 1)
        depth = np.where(analytic, truth_depth, depth)  # the quad's own: its depth, checked above
        objects = read_samples_objects(seq, index)
        for product, to_index in (("flow", index + 1), ("flow_backward", index - 1)):
            if not 0 <= to_index < seq.frame_count:
                continue
            exported = cv2.readOpticalFlow(str(out / "training" / product / seq.name / f"{name}.flo")).reshape(-1, 2)
            pose, there = seq.camera_pose(index), seq.camera_pose(to_index)
            sky = np.isinf(depth)
            world = (rays * np.where(sky, 1.0, depth)[:, None]) @ pose[:3, :3].T + pose[:3, 3]
            for number, motion in seq.object_motions(index, to_index).items():
                mine = objects == number
                world[mine] = world[mine] @ motion[:3, :3].T + motion[:3, 3]
            seen = conventions.world_to_camera(there, world)
            seen[sky] = (rays[sky] @ pose[:3, :3].T) @ there[:3, :3]  # at infinity: the camera's rotation alone
            truth = opencv_project(lens, seen) - grid
            error = np.linalg.norm(exported - truth, axis=1)
            speed = np.linalg.norm(truth, axis=1)
            assert speed[ids == 2].min() > 3 and speed[ids == 1].min() > 10  # px/frame: the plate, the quad
            assert sky.sum() > 20 and speed[sky].min() > 0.2  # the camera turns
            assert error.max() < 0.05, f"{product} {name}: {error.max():.4f} px"


def read_samples_objects(seq, index):
    return read_samples(seq, "left", index, with_flow=False)[0].objects.reshape(-1)


@pytest.mark.render
def test_metadata_and_calibration_hold_the_lens(lensed):
    out, seq, lens = lensed
    model = seq.name.removeprefix("lens_")
    spec = LENSES[model]
    order = ("k1", "k2", "p1", "p2", "k3") if model == "brown_conrady" else ("k1", "k2", "k3", "k4")
    assert seq.metadata["lens"] == {"model": model, "distortion": [spec[k] for k in order]}
    assert lens.model == model and np.array_equal(lens.K, seq.K()) and list(lens.distortion) == [spec[k] for k in order]
    assert math.isclose(seq.K()[0, 0], W / 2 / math.tan(math.radians(40)))


def test_lenses_are_drawn_in_batches(tmp_path):
    recipe = tiny_recipe(name="drawn", resolution=[W, H], camera={
        "fov": 70, "baseline": None,
        "lens": {"choice": [None, {"model": "brown_conrady", "k1": {"range": [-0.15, 0.0]}},
                            {"model": "fisheye", "k1": {"range": [0.0, 0.1]}}]}})
    resolved = [r for _, r in resolve_batch(write_recipe(tmp_path, recipe), 12, 5)]
    lenses = [r["camera"]["lens"] for r in resolved]
    assert {None if lens is None else lens["model"] for lens in lenses} == {None, "brown_conrady", "fisheye"}
    k1 = [lens["k1"] for lens in lenses if lens is not None and lens["model"] == "brown_conrady"]
    assert len(set(k1)) == len(k1) and all(-0.15 <= k <= 0.0 for k in k1)


@pytest.mark.render
def test_coverage_is_the_share_of_sub_pixel_rays_through_the_lens_that_meet_the_plate(lensed):
    out, seq, lens = lensed
    k = seq.supersample
    if k == 1:
        pytest.skip("this lens is rendered without super-resolved ground truth")
    offsets = (np.arange(k) + 0.5) / k - 0.5  # sub-pixel centres, in standard pixels (conventions)
    x = (np.arange(W)[:, None] + offsets).reshape(-1)
    y = (np.arange(H)[:, None] + offsets).reshape(-1)
    fine = np.stack(np.meshgrid(x, y), -1).reshape(-1, 2)
    for index in range(seq.frame_count):
        name = conventions.frame_name(index + 1)
        surface = analytic_hits(seq, lens, index, fine)[1]
        sure = np.ones(len(fine), bool)
        for offset in ([0.01, 0], [-0.01, 0], [0, 0.01], [0, -0.01]):
            sure &= analytic_hits(seq, lens, index, fine + offset)[1] == surface
        per_pixel = conventions.subsamples((surface == PLATE_FACE).reshape(k * H, k * W), k).mean(axis=-1)
        all_sure = conventions.subsamples(sure.reshape(k * H, k * W), k).all(axis=-1)
        ids = read_mask16(out / "training" / "instance_masks" / seq.name / f"{name}.png")
        clear = all_sure & (cv2.dilate((ids == 1).astype(np.uint8), np.ones((5, 5), np.uint8)) == 0)  # not the quad
        with np.load(out / "training" / "coverage" / seq.name / f"{name}.npz") as npz:
            coverage = npz["coverage"][list(npz["ids"]).index(2)]
        partial = clear & (per_pixel > 0) & (per_pixel < 1)
        assert partial.sum() > 10 and np.allclose(coverage[clear], per_pixel[clear], atol=1e-6)


@pytest.mark.parametrize("model", LENSES)
def test_amodal_box_bounds_the_bent_edges(model):
    """A plate 1 m square at 2 m, straddling the optical axis: its edges bow outwards (barrel) between the
    corners; the amodal box is the box of its edges' projection (OpenCV's), not of its corners."""
    spec = LENSES[model]
    order = ("k1", "k2", "p1", "p2", "k3") if model == "brown_conrady" else ("k1", "k2", "k3", "k4")
    lens = Lens(conventions.intrinsics(W, H, 38.0), model, tuple(spec[k] for k in order))
    corners = np.array([[-0.5, -0.4, 2.0], [0.6, -0.4, 2.0], [0.6, 0.5, 2.0], [-0.5, 0.5, 2.0]])
    tris = np.stack([corners[[0, 1, 2]], corners[[0, 2, 3]]])
    box = silhouette(tris, lens, W, H).amodal_box
    t = np.linspace(0, 1, 4001)[:, None]
    outline = np.concatenate([a + t * (b - a) for a, b in zip(corners, np.roll(corners, -1, axis=0))])
    pixels = opencv_project(lens, outline)
    exact = [pixels[:, 0].min() + 0.5, pixels[:, 1].min() + 0.5, np.ptp(pixels[:, 0]), np.ptp(pixels[:, 1])]
    vertices = opencv_project(lens, corners)
    assert np.ptp(vertices[:, 1]) < exact[3] - 0.1  # the corners alone miss the bulge by more than 0.1 px
    assert np.abs(np.array(box) - exact).max() < 0.05


@pytest.mark.render
def test_the_image_is_rendered_through_the_same_lens(lensed):
    """With a transparent film the image's alpha is the geometry's coverage: opaque where the pixel's ray
    meets something, clear on the sky, wherever no edge lies within the pixel filter's reach."""
    out, seq, lens = lensed
    for index in range(seq.frame_count):
        alpha = read_channels(seq.exr("left", index + 1))["beauty.Combined.A"]
        _, surface, clear = sure_hits(seq, lens, index, step=1.1)  # no edge within the filter's 1.5 px square
        ids = read_mask16(out / "training" / "instance_masks" / seq.name / f"{conventions.frame_name(index + 1)}.png")
        clear &= cv2.dilate((ids == 1).astype(np.uint8), np.ones((5, 5), np.uint8)) == 0  # nor the quad's edges
        sky = surface == -1
        assert (sky & clear).sum() > 50 and (alpha[sky & clear] == 0).all() and (alpha[~sky & clear] == 1).all()


@pytest.mark.render
def test_stereo_disparity_and_occlusions_through_the_lens(lensed):
    """Disparity is that of the undistorted rectified pair, f B / Z; a left pixel's point is occluded in the
    right view when the right camera's ray to it meets the scene first (closed form), out of frame when
    it projects (cv2.projectPoints) outside the right image."""
    out, seq, lens = lensed
    if not seq.stereo:
        pytest.skip("a mono lens")
    baseline = seq.metadata["baseline"]
    grid = np.stack(np.meshgrid(np.arange(W, dtype=float), np.arange(H, dtype=float)), -1).reshape(-1, 2)
    rays = opencv_rays(lens, grid)
    for index in range(seq.frame_count):
        name = conventions.frame_name(index + 1)
        depth = read_dpt(out / "training" / "depth" / seq.name / f"{name}.dpt")
        disparity = read_pfm(out / "training" / "disparities_pfm" / seq.name / f"{name}.pfm")
        sky = np.isinf(depth)
        assert np.allclose(disparity[~sky], lens.K[0, 0] * baseline / depth[~sky], rtol=1e-6)
        assert (disparity[sky] == 0).all()
        truth, surface, sure = (a.reshape(-1) for a in sure_hits(seq, lens, index))
        ids = read_mask16(out / "training" / "instance_masks" / seq.name / f"{name}.png")
        quad_left = cv2.dilate((ids == 1).astype(np.uint8), np.ones((3, 3), np.uint8)).reshape(-1) > 0
        finite = np.isfinite(truth)  # the sky's points are not tested here
        world = (rays * np.where(finite, truth, 1.0)[:, None]) @ seq.camera_pose(index)[:3, :3].T
        point = conventions.world_to_camera(seq.camera_pose(index, "right"), world + seq.camera_pose(index)[:3, 3])
        landing = opencv_project(lens, point)
        seen_depth, seen_surface = analytic_hits(seq, lens, index, landing, view="right")
        visible = (seen_surface == surface) & np.isclose(seen_depth, point[:, 2], rtol=1e-6)
        outside = (landing[:, 0] < -0.5) | (landing[:, 0] > W - 0.5) | (landing[:, 1] < -0.5) | (
            landing[:, 1] > H - 0.5)
        # sure: an analytic point whose landing is at least a pixel from any edge of the right view, the quad's
        # included (the z-test looks at the 2x2 pixel centres around the landing point)
        calm = np.ones(len(grid), bool)
        for offset in ([1.0, 0], [-1.0, 0], [0, 1.0], [0, -1.0], [1, 1], [1, -1], [-1, 1], [-1, -1]):
            calm &= analytic_hits(seq, lens, index, landing + offset, view="right")[1] == seen_surface
        right_quad = seq.object_tables[0][read_samples(seq, "right", index, with_flow=False)[0].objects] == 1
        near_quad = cv2.dilate(right_quad.astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
        lands_near_quad = near_quad[np.clip(np.round(landing[:, 1]), 0, H - 1).astype(int),
                                    np.clip(np.round(landing[:, 0]), 0, W - 1).astype(int)]
        margin = (np.abs(landing[:, 0] + 0.5) > 1) & (np.abs(landing[:, 0] - W + 0.5) > 1)
        keep = sure & finite & ~quad_left & calm & ~lands_near_quad & margin
        occluded = read_mask8(out / "training" / "occlusions_stereo" / seq.name / f"{name}.png").reshape(-1)
        out_of_frame = read_mask8(out / "training" / "outofframe" / seq.name / f"{name}.png").reshape(-1)
        assert keep.sum() > 0.4 * W * H and (~visible & ~outside)[keep].sum() > 10 and outside[keep].sum() > 10
        assert (out_of_frame[keep] == outside[keep]).all()
        assert (occluded[keep] == (~visible & ~outside)[keep]).all()
