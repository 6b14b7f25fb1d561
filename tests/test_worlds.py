"""Worlds a drone camera sees: HDRIs by name, turned, over a shadow-catching ground, drawn from a folder;
clouds and haze on the physical sky; landscapes of terrain and trees, whose exact ground truth is checked
against depth + pose reprojection and the geometric z-test at every pixel, twigs against the sky included."""

import os

import cv2
import numpy as np
import pytest

from analytic import predicted_depth, predicted_flow
from blendgen import conventions
from blendgen.export.occlusion import flow_occlusions
from blendgen.export.samples import read_samples
from blendgen.export.source import RenderedSequence
from blendgen.exr import read_passes
from blendgen.formats.masks import read_mask8
from blendgen.recipe import RecipeError, load_recipe
from blendgen.recipe.hdri import BUILT_IN, built_in_folder
from conftest import REPO, blendgen, tiny_recipe, write_recipe

LANDSCAPES = sorted(p for p in (REPO / "scenes").glob("*.yaml") if "kind: landscape" in p.read_text())
TINY = ("--frames", "2", "--samples", "2")


def mono(tmp_path, name, scene, camera, drones=None, **changes):
    recipe = tiny_recipe(name=name, scene=scene, camera={"fov": 60, "baseline": None, **camera}, **changes)
    if drones is not None:
        recipe["drones"] = drones
    return write_recipe(tmp_path, recipe)


def render(tmp_path, recipe_path, *extra):
    blendgen("render", recipe_path, "-o", tmp_path / "out", *TINY, *extra)
    return RenderedSequence.load(tmp_path / "out" / "renders" / load_recipe(recipe_path)["name"])


def image(seq, frame=1):
    return cv2.imread(str(seq.exr("left", frame).with_suffix(".png")))[:, :, ::-1].astype(float)


# --- validation, no Blender -------------------------------------------------------------------------

def test_built_in_hdris_are_checked_in_the_bpy_wheel_and_kept_by_name(tmp_path):
    """The resolved recipe (metadata, the manifest's fingerprint) names them: no path of this install."""
    folder = built_in_folder()
    for name in BUILT_IN:
        assert os.path.isfile(os.path.join(folder, f"{name}.exr"))
        assert load_recipe(write_recipe(tmp_path, tiny_recipe(scene={"kind": "empty", "hdri": name})))["scene"][
            "hdri"] == name


def test_an_hdri_folder_draws_one_image_per_sequence_by_seed(tmp_path):
    folder = tmp_path / "skies"
    folder.mkdir()
    for name in ("a.hdr", "b.hdr"):
        assert cv2.imwrite(str(folder / name), np.ones((4, 8, 3), np.float32))
    (folder / "notes.txt").write_text("not an image")
    drawn = {seed: load_recipe(write_recipe(tmp_path, tiny_recipe(seed=seed, scene={"kind": "empty", "hdri": "skies"})))[
        "scene"]["hdri"] for seed in range(8)}
    assert set(drawn.values()) == {str(folder / "a.hdr"), str(folder / "b.hdr")}  # both drawn, only images
    again = load_recipe(write_recipe(tmp_path, tiny_recipe(seed=3, scene={"kind": "empty", "hdri": "skies"})))
    assert again["scene"]["hdri"] == drawn[3]


@pytest.mark.parametrize("scene, message", [
    ({"kind": "empty", "hdri": "forrest"}, r"scene\.hdri: expected one of city, .*, got 'forrest' \(did you mean 'forest'\?\)"),
    ({"kind": "empty", "hdri": "empty_folder"}, r"scene\.hdri: expected a folder holding \.hdr or \.exr files"),
    ({"kind": "empty", "hdri_rotation": 400}, r"scene\.hdri_rotation: expected a number in \[-360, 360\], got 400"),
    ({"kind": "field", "hdri": "forest", "clouds": {"cover": 0.5}}, r"scene\.clouds: expected no clouds with an hdri"),
    ({"kind": "field", "clouds": {"cover": 1.5}}, r"scene\.clouds\.cover: expected a number in \[0, 1\], got 1\.5"),
    ({"kind": "urban", "clouds": {"kind": "nimbus"}}, r"scene\.clouds\.kind: expected one of 'cumulus'"),
    ({"kind": "field", "haze": {"visibility": 1}}, r"scene\.haze\.visibility: expected a number in \[10, 1000000\], got 1"),
    ({"kind": "landscape", "ground": "gras"}, r"scene\.ground: expected one of .* \(did you mean 'grass'\?\)"),
    ({"kind": "landscape", "trees": [{"height": [20, 10]}]}, r"scene\.trees\[0\]\.height: expected \[min, max\]"),
    ({"kind": "landscape", "trees": [{"species": "palm"}]}, r"scene\.trees\[0\]\.species: expected one of"),
    ({"kind": "landscape", "trees": [{"count": 0}]}, r"scene\.trees\[0\]\.count: expected an integer in \[1, 20000\]"),
    ({"kind": "field", "relief": 3}, r"unknown key 'relief' for kind 'field' \(it belongs to kind 'landscape'\)"),
])
def test_world_key_errors(tmp_path, scene, message):
    (tmp_path / "empty_folder").mkdir()
    with pytest.raises(RecipeError, match=message) as error:
        load_recipe(write_recipe(tmp_path, tiny_recipe(scene=scene)))
    assert "\n" not in str(error.value)


# --- HDRIs ------------------------------------------------------------------------------------------

def quadrant_hdri(path, sun=False):
    """An equirectangular image whose four compass quadrants have their own colour, centred on the
    directions Blender maps to u = 0, 1/4, 1/2, 3/4: -x, +y, +x, -y; with ``sun`` a bright zenith cap."""
    colours = np.array([(0.9, 0.01, 0.01), (0.01, 0.9, 0.01), (0.01, 0.01, 0.9), (0.9, 0.9, 0.01)], np.float32)
    u = (np.arange(64) + 0.5) / 64
    sky = np.repeat(colours[np.round(4 * u).astype(int) % 4][None], 32, axis=0)
    if sun:
        sky[:2] = 3000.0
    assert cv2.imwrite(str(path), sky[..., ::-1].copy())
    return path


@pytest.mark.render
@pytest.mark.parametrize("rotation, quadrant", [(0, 1), (90, 2), (-90, 0)])
def test_hdri_rotation_turns_the_world_counter_clockwise(tmp_path, rotation, quadrant):
    hdri = quadrant_hdri(tmp_path / "quadrants.hdr")
    seq = render(tmp_path, mono(tmp_path, "turned", {"kind": "empty", "hdri": str(hdri), "hdri_rotation": rotation},
                                {"position": [0, 0, 1.5], "look_at": [0, 10, 1.5]}), "--resolution", "32x24")
    centre = image(seq)[8:16, 12:20].reshape(-1, 3).mean(0)
    expected = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0)][quadrant]  # +y shows what was turned onto it: +x, -x
    assert all((c > 60) == bool(e) for c, e in zip(centre, expected)), centre


@pytest.mark.render
def test_a_built_in_hdri_by_name_renders_as_its_file(tmp_path):
    camera = {"position": [0, 0, 1.5], "look_at": [0, 10, 3]}
    named, given = (render(tmp_path / name, mono(tmp_path, name, {"kind": "empty", "hdri": hdri}, camera),
                           "--resolution", "32x24", "--no-export")
                    for name, hdri in (("named", "forest"), ("file", os.path.join(built_in_folder(), "forest.exr"))))
    assert image(named).mean() > 10 and np.array_equal(image(named), image(given))


@pytest.mark.render
def test_hdri_ground_catches_shadows_and_is_background_in_the_labels(tmp_path):
    hdri = quadrant_hdri(tmp_path / "sun.hdr", sun=True)
    plate = {"shape": "box", "size": [1.2, 1.2, 0.05], "position": [0, 4, 1.0], "texture": "none"}
    seq = render(tmp_path, mono(tmp_path, "catcher", {"kind": "empty", "hdri": str(hdri), "hdri_ground": True,
                                                     "objects": [plate]},
                                {"position": [0, 0, 3], "look_at": [0, 4, 0]}), "--resolution", "80x60",
                 "--no-export")
    K, pose = seq.K(), seq.camera_pose(0)
    x, y = conventions.project(K, conventions.world_to_camera(pose, np.array([[0, 4, 0], [1.8, 4, 0]]))).round().astype(int).T
    picture = image(seq).sum(-1)
    shade, lit = picture[y[0] - 1:y[0] + 2, x[0] - 1:x[0] + 2].mean(), picture[y[1] - 1:y[1] + 2, x[1] - 1:x[1] + 2].mean()
    assert shade < 0.6 * lit  # the plate's shadow on the catcher, straight under it (zenith sun)
    passes = read_passes(seq.exr("left", 1))
    assert np.isinf(passes.depth[y[0], x[0]]) and np.isinf(passes.depth[y[1], x[1]])  # the HDRI's ground
    assert np.isfinite(passes.depth).sum() > 20  # the plate


# --- clouds and haze --------------------------------------------------------------------------------

@pytest.mark.render
def test_clouds_are_seeded_background_that_dims_the_sun_and_haze_veils_far_ground_only(tmp_path):
    camera = {"position": [0, 0, 30], "look_at": [0, 1000, 0], "clip": [0.1, 30000]}  # ground 30 m to km away

    def shot(name, seed=1, **weather):
        scene = {"kind": "field", "time_of_day": 11, "ground_size": 20000, **weather}
        seq = render(tmp_path / name, mono(tmp_path, name, scene, camera, seed=seed), "--resolution", "48x36",
                     "--no-export")
        return image(seq), read_passes(seq.exr("left", 1)).depth

    clear, depth = shot("clear")
    cumulus, cumulus_depth = shot("cumulus", clouds={"cover": 0.7, "kind": "cumulus"})
    other, _ = shot("seed2", seed=2, clouds={"cover": 0.7, "kind": "cumulus"})
    overcast, _ = shot("overcast", clouds={"cover": 1.0, "kind": "overcast"})
    hazy, hazy_depth = shot("hazy", haze={"visibility": 2000})
    sky, ground = np.isinf(depth), np.isfinite(depth)
    assert sky.sum() > 300 and ground.sum() > 300
    assert np.array_equal(depth, cumulus_depth) and np.array_equal(depth, hazy_depth)  # no geometry, no volume
    assert np.abs(cumulus - clear)[sky].mean() > 10 and np.abs(cumulus - other)[sky].mean() > 5  # seeded shapes
    assert overcast[ground].mean() < 0.75 * clear[ground].mean()  # the sun dimmed by thick cover
    change = np.abs(hazy - clear).sum(-1)
    far, near = ground & (depth > 400), ground & (depth < 80)
    assert far.sum() > 20 and near.sum() > 20
    assert change[far].mean() > 1.3 * change[near].mean()  # aerial perspective grows with distance (sRGB-compressed)


# --- landscapes: exact ground truth of terrain and trees ---------------------------------------------

@pytest.mark.render
@pytest.mark.parametrize("scene", LANDSCAPES, ids=lambda p: p.stem)
def test_landscape_static_world_flow_is_depth_and_pose_reprojection_and_occlusion_the_z_test(tmp_path, scene):
    assert len(LANDSCAPES) >= 3
    # sliding sideways and turning towards the first tree line: trees occlude terrain and sky
    recipe = tiny_recipe(name=scene.stem, scene=str(scene), resolution=[64, 48], frames=2,
                         camera={"fov": 60, "baseline": None, "look_at": [0, 110, 10],
                                 "flight": {"points": [[-4, -5, 2.5], [4, -5, 3.5]], "smooth": False}},
                         drones=[{"name": "quad", "model": "micro_quad",
                                  "flight": {"points": [[0, 8, 4], [1, 8, 4.2]], "smooth": False}}])
    out = tmp_path / "out"
    blendgen("render", write_recipe(tmp_path, recipe), "-o", out, *TINY)
    seq = RenderedSequence.load(out / "renders" / scene.stem)
    here, _ = read_samples(seq, "left", 0, with_flow=False)
    there, _ = read_samples(seq, "left", 1, with_flow=False)
    static = here.objects == 0  # neither a drone nor a moving part of the world (a wind turbine's rotor)
    finite = np.isfinite(here.depth)
    ratio = np.ones_like(here.depth)
    with np.errstate(invalid="ignore"):
        for axis in (0, 1):
            a, b = here.depth, np.roll(here.depth, 1, axis)
            ratio = np.maximum(ratio, np.nan_to_num(np.maximum(a / b, b / a), nan=1.0, posinf=1e9))
    edges = static & (ratio > 1.3)  # depth steps: twigs and crowns against far terrain or the sky
    assert (static & finite).sum() > 600 and (static & ~finite).sum() > 100 and edges.sum() > 30
    exported = cv2.readOpticalFlow(str(out / "training" / "flow" / scene.stem / "frame_0001.flo"))
    truth = predicted_flow(seq, here.depth, here.objects, 0, 1)
    error = np.linalg.norm(exported - truth, axis=-1)
    assert np.linalg.norm(truth, axis=-1)[static].max() > 2  # the world really moves
    assert np.percentile(error[static], 99) <= 0.05 and np.percentile(error[edges], 99) <= 0.05
    unmatched = read_mask8(out / "training" / "occlusions" / scene.stem / "frame_0001.png")
    hidden, leaving = flow_occlusions(truth.astype(np.float32), predicted_depth(seq, here.depth, here.objects, 0, 1)
                                      .astype(np.float32), there.depth)
    z_test = hidden | leaving  # the occlusion masks mark points hidden there and points leaving the frame
    assert hidden[static].any() and np.mean(unmatched[static] != z_test[static]) < 0.005
