"""Built-in drone models and material variants, rendered at tiny size (example recipes: tests/test_scenes.py)."""

import numpy as np
import pytest

from blendgen import conventions
from blendgen.recipe import load_recipe
from blendgen.recipe.schema import DRONE_MATERIALS, DRONE_MODELS
from conftest import blendgen, drone_ids, load_metadata, tiny_recipe, write_recipe

# documented sizes (README, "Drone models"): x (right) by y (forward) by z (up), metres, rotor discs included
SIZES = {"micro_quad": (0.21, 0.24, 0.10), "large_quad": (0.50, 0.50, 0.18),
         "ardrone": (0.52, 0.45, 0.07), "hexacopter": (0.56, 0.51, 0.17)}
PROPELLER_COUNTS = {"micro_quad": 4, "large_quad": 4, "ardrone": 4, "hexacopter": 6}
PLACES = [(-0.35, 1.75), (0.35, 1.75), (-0.35, 1.25), (0.35, 1.25)]  # (x, z) in front of the camera


def test_schema_names_every_model_and_material():
    import bpy  # noqa: F401  (makes bmesh importable)

    from blendgen.blender.drone_models import MATERIALS, MODELS

    assert DRONE_MODELS == list(MODELS) == list(SIZES)
    assert DRONE_MATERIALS == list(MATERIALS)


def test_every_model_and_material_validates(tmp_path):
    drones = [{"name": f"{model}-{material}", "model": model, "material": material,
               "flight": {"points": [[0, 0, 1], [1, 0, 1]]}}
              for model in DRONE_MODELS for material in DRONE_MATERIALS]
    recipe = load_recipe(write_recipe(tmp_path, tiny_recipe(drones=drones)))
    assert [(d["model"], d["material"]) for d in recipe["drones"]] == \
        [(m, mat) for m in DRONE_MODELS for mat in DRONE_MATERIALS]
    assert load_recipe(write_recipe(tmp_path, tiny_recipe()))["drones"][0]["material"] == "plastic"


@pytest.fixture(scope="module")
def models_render(tmp_path_factory):
    folder = tmp_path_factory.mktemp("models")
    drones = [{"name": model, "model": model, "material": material, "rpm": 3000,
               "flight": {"points": [[x, 0, z], [x + 0.05, 0, z]], "smooth": False}}
              for model, material, (x, z) in zip(DRONE_MODELS, DRONE_MATERIALS, PLACES)]
    recipe = tiny_recipe(name="models", frames=2, resolution=[160, 120], render={"samples": 2},
                         camera={"fov": 60, "position": [0, -1.5, 1.5], "look_at": [0, 0, 1.5]}, drones=drones)
    blendgen("render", write_recipe(folder, recipe), "-o", folder / "out", "--no-export")
    return folder / "out" / "renders" / "models"



@pytest.mark.render
def test_every_builtin_model_renders_with_its_id(models_render):
    meta = load_metadata(models_render)
    K = np.array(meta["intrinsics"]["left"])
    for frame in meta["frames"]:
        index = drone_ids(models_render, frame["frame"])
        for drone in frame["drones"]:
            x, y = conventions.project(K, np.array([drone["position"]]))[0]
            assert index[round(y), round(x)] == drone["id"]
            assert (index == drone["id"]).sum() > 20
    for drone in meta["drones"]:
        assert len(drone["propellers"]) == PROPELLER_COUNTS[drone["model"]]


def _body_frame_extent(meshes, drone_id, parts, world_from_body):
    """(x, y, z) extent in the body frame of every part, propellers swept over a full turn."""
    body_from_world = np.linalg.inv(np.asarray(world_from_body))
    lows, highs = [], []
    for name, world_from_part in parts.items():
        pose = body_from_world @ np.asarray(world_from_part)
        vertices = meshes[f"{drone_id}/{name}/vertices"].astype(float)
        if "prop" in name:
            assert np.allclose(pose[:3, 2], [0, 0, 1], atol=1e-6)  # spins about the body's up axis
            radius = np.linalg.norm(vertices[:, :2], axis=1).max()
            centre, z = pose[:3, 3], vertices[:, 2] + pose[2, 3]
            lows.append([centre[0] - radius, centre[1] - radius, z.min()])
            highs.append([centre[0] + radius, centre[1] + radius, z.max()])
        else:
            points = vertices @ pose[:3, :3].T + pose[:3, 3]
            lows.append(points.min(axis=0))
            highs.append(points.max(axis=0))
    return np.max(highs, axis=0) - np.min(lows, axis=0)


@pytest.mark.render
def test_every_builtin_model_has_its_documented_size(models_render):
    meta = load_metadata(models_render)
    meshes = np.load(models_render / "meshes.npz")
    for drone, state in zip(meta["drones"], meta["frames"][0]["drones"]):
        extent = _body_frame_extent(meshes, drone["id"], state["parts"], state["world_from_body"])
        assert np.allclose(extent, SIZES[drone["model"]], atol=0.01), (drone["model"], extent)


@pytest.mark.render
def test_material_variants_are_set_on_the_overrides(models_render):
    import bpy

    from blendgen.blender.drone_models import MATERIALS, material_property

    bpy.ops.wm.open_mainfile(filepath=str(models_render / "scene.blend"))
    meta = load_metadata(models_render)
    for spec in meta["recipe"]["drones"]:
        body = next(o for o in bpy.data.objects[f"drone_{spec['name']}"].children_recursive
                    if o.override_library and o.override_library.reference.name == f"{spec['model']}_body")
        for key, value in MATERIALS[spec["material"]].items():
            assert body[material_property(key)] == pytest.approx(value)

