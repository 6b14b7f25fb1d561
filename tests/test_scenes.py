"""Every built-in scene and example recipe validates and renders at tiny size; a user .blend environment
and an HDRI world; the scene keys' validation."""

import math

import cv2
import numpy as np
import pytest
import yaml

from blendgen.batch import is_batch, resolve_batch
from blendgen.exr import read_passes
from blendgen.recipe import RecipeError, load_recipe
from blendgen.recipe.schema import sun_position
from conftest import REPO, blendgen, load_metadata, tiny_recipe, write_recipe

# batch recipes (batch.yaml, sim2real.yaml) are templates expanded by `blendgen batch`, not sequence recipes
RECIPES = sorted((REPO / "recipes").glob("*.yaml"))
BATCHES = [p for p in RECIPES if is_batch(yaml.safe_load(p.read_text()))]
EXAMPLES = [p for p in RECIPES if p not in BATCHES]
TINY = ("--frames", "2", "--resolution", "80x60", "--samples", "2", "--no-export")


def render(tmp_path, recipe_path):
    blendgen("render", recipe_path, "-o", tmp_path / "out", *TINY)
    render_dir = tmp_path / "out" / "renders" / load_recipe(recipe_path)["name"]
    passes = read_passes(render_dir / "left" / "frame_0001.exr")
    image = cv2.imread(str(render_dir / "left" / "frame_0001.png"))[:, :, ::-1]
    return load_metadata(render_dir), passes, image


def scene_recipe(tmp_path, scene, **changes):
    recipe = tiny_recipe(name=f"scene_{scene['kind']}", scene=scene, **changes)
    recipe["camera"].update({"baseline": None, "position": [0.0, -3.0, 1.5]})
    return write_recipe(tmp_path, recipe)


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_recipe_validates(path):
    load_recipe(path)


@pytest.mark.parametrize("path", BATCHES, ids=[p.stem for p in BATCHES])
def test_example_batch_recipe_validates(path):
    assert len(resolve_batch(path, 8, 0)) == 8


@pytest.mark.render
@pytest.mark.parametrize("path", [p for p in EXAMPLES if p.stem != "demo"], ids=lambda p: p.stem)
def test_example_recipe_renders(tmp_path, path):
    # demo.yaml renders in tests/test_render.py
    meta, passes, image = render(tmp_path, path)
    assert 5 < image.mean() < 250 and image.std() > 3  # lit, not blown out, not flat
    depth = passes.depth
    if meta["scene"] in ("lab", "corridor"):  # closed rooms: no background anywhere
        assert np.all(depth < 1e6)
    else:  # outdoors the sky is world background: infinite depth, rotation-only flow
        assert np.any(depth >= 1e6)


@pytest.mark.render
@pytest.mark.parametrize("scene", [
    {"kind": "field", "time_of_day": 6.5}, {"kind": "field", "time_of_day": 23},
    {"kind": "urban", "time_of_day": 12, "street_length": 40}, {"kind": "lab", "size": [6, 8, 3]},
    {"kind": "corridor", "width": 3, "length": 12}, {"kind": "empty"},
], ids=lambda s: "-".join(map(str, s.values())))
def test_built_in_scene_renders(tmp_path, scene):
    _, _, image = render(tmp_path, scene_recipe(tmp_path, scene))
    assert 1 < image.mean() < 250


def write_environment(path):
    """A user .blend with two scenes: 'studio' (red backdrop, a box with pass index 5, a camera) and
    'other' (green backdrop)."""
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    for name, colour in (("studio", (0.8, 0.05, 0.05)), ("other", (0.05, 0.8, 0.05))):
        scene = bpy.data.scenes.new(name)
        material = bpy.data.materials.new(f"{name}_backdrop")
        if bpy.app.version < (5, 0, 0):
            material.use_nodes = True
        material.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (*colour, 1.0)
        mesh = bpy.data.meshes.new(f"{name}_backdrop")
        mesh.from_pydata([(-20, 6, -5), (20, 6, -5), (20, 6, 15), (-20, 6, 15)], [], [(0, 1, 2, 3)])
        mesh.materials.append(material)
        scene.collection.objects.link(bpy.data.objects.new(f"{name}_backdrop", mesh))
        props = bpy.data.collections.new(f"{name}_props")
        scene.collection.children.link(props)
        box = bpy.data.objects.new(f"{name}_box", mesh)
        # in front of the camera, with a pass index that no drone part has
        box.pass_index, box.location, box.scale = 999, (-1.0, -2, 1.0), (0.05, 0.05, 0.05)
        props.objects.link(box)
        scene.collection.objects.link(bpy.data.objects.new(f"{name}_camera", bpy.data.cameras.new(name)))
        light = bpy.data.objects.new(f"{name}_sun", bpy.data.lights.new(name, "SUN"))
        scene.collection.objects.link(light)
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.read_factory_settings(use_empty=True)
    return path


@pytest.mark.render
def test_user_blend_environment_scene_by_name(tmp_path):
    library = write_environment(tmp_path / "environment.blend")
    meta, passes, image = render(tmp_path, scene_recipe(tmp_path, {"kind": "blend", "file": str(library),
                                                                   "scene_name": "studio"}))
    red, green = image[..., 0].astype(float).mean(), image[..., 1].astype(float).mean()
    assert red > 2 * green  # the studio's red backdrop, not the other scene's green one
    box = passes.depth < 1.5  # the box, 1.3 m ahead
    assert box.sum() > 100 and (passes.index[box] == 0).all()  # its pass index 999 was cleared
    import bpy

    with bpy.data.libraries.load(str(tmp_path / "out" / "renders" / meta["sequence"] / "scene.blend")) as (saved, _):
        names = set(saved.objects)
    assert {"studio_backdrop", "studio_box", "studio_sun"} <= names  # nested collections too
    assert not names & {"studio_camera", "other_backdrop"}
    with pytest.raises(AssertionError, match="no scene 'stduio'"):
        render(tmp_path / "typo", scene_recipe(tmp_path, {"kind": "blend", "file": str(library),
                                                          "scene_name": "stduio"}))


@pytest.mark.render
def test_hdri_world_lights_and_fills_the_background(tmp_path):
    sky = np.zeros((32, 64, 3), np.float32)
    sky[:16] = (2.0, 0.6, 0.1)   # BGR: blue above the horizon
    sky[16:] = (0.1, 0.5, 1.5)   # orange below
    hdri = tmp_path / "sky.hdr"
    assert cv2.imwrite(str(hdri), sky)
    _, passes, image = render(tmp_path, scene_recipe(tmp_path, {"kind": "empty", "hdri": str(hdri)}))
    top, bottom = image[:10].reshape(-1, 3).mean(0), image[-10:].reshape(-1, 3).mean(0)
    assert top[2] > top[0] and bottom[0] > bottom[2]  # RGB: blue sky above, orange ground below
    assert np.all(passes.depth[passes.index == 0] >= 1e6)  # the HDRI is world background


def test_time_of_day_moves_the_sun():
    assert sun_position(6) == (0.0, 90.0)      # sunrise in the east
    assert sun_position(12) == (60.0, 180.0)   # noon in the south
    assert sun_position(18)[1] == 270.0 and abs(sun_position(18)[0]) < 1e-9
    assert sun_position(0)[0] == -60.0         # midnight: night lighting
    assert math.isclose(sun_position(9)[0], 60 * math.sin(math.pi / 4), abs_tol=1e-6)


@pytest.mark.parametrize("scene, message", [
    ({"kind": "corridor", "widht": 3}, r"scene\.widht: unknown key 'widht' \(did you mean 'width'\?\)"),
    ({"kind": "field", "width": 3},
     r"scene\.width: unknown key 'width' for kind 'field' \(it belongs to kind 'corridor'\)"),
    ({"kind": "lab", "time_of_day": 3},
     r"unknown key 'time_of_day' for kind 'lab' \(it belongs to kind 'field' or 'urban' or 'landscape'\)"),
    ({"kind": "field", "time_of_day": 7, "sun_azimuth": 3}, r"expected only one of 'time_of_day' and 'sun_azimuth'"),
    ({"kind": "field", "time_of_day": 25}, r"scene\.time_of_day: expected a number in \[0, 24\], got 25"),
    ({"kind": "urban", "building_height": [30, 10]}, r"scene\.building_height: expected \[min, max\] with min <= max"),
    ({"kind": "corridor", "line_width": 2}, r"scene\.line_width: expected a width below the corridor's \(2 m\)"),
    ({"kind": "blend"}, r"scene\.file: required key is missing"),
    ({"kind": "blend", "file": "nowhere.blend"}, r"scene\.file: expected the path of an existing \.blend file"),
    ({"kind": "empty", "hdri": "sky.png"}, r"scene\.hdri: expected a \.hdr or \.exr file"),
])
def test_scene_key_errors(tmp_path, scene, message):
    with pytest.raises(RecipeError, match=message):
        load_recipe(write_recipe(tmp_path, tiny_recipe(scene=scene)))


def test_scene_defaults_per_kind(tmp_path):
    corridor = load_recipe(write_recipe(tmp_path, tiny_recipe(scene={"kind": "corridor"})))["scene"]
    assert corridor == {"kind": "corridor", "width": 2.0, "height": 2.6, "length": 40.0, "door_spacing": 5.0,
                        "line_width": 0.05, "light_strength": 1.0, "objects": [], "hdri": None,
                        "hdri_strength": 1.0, "hdri_rotation": 0.0, "hdri_ground": False}
    dusk = load_recipe(write_recipe(tmp_path, tiny_recipe(scene={"kind": "urban", "time_of_day": 17})))["scene"]
    assert (dusk["sun_elevation"], dusk["sun_azimuth"]) == sun_position(17)
