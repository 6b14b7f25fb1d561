"""The procedural drone family: every preset and a few designs rendered at tiny size in one scene, linked
from the generated library, at their documented sizes; design keys and their validation."""

import math
import re

import numpy as np
import pytest

from blendgen import conventions
from blendgen.recipe import RecipeError, load_recipe
from blendgen.recipe.family import PRESETS, collection_name
from blendgen.recipe.schema import DRONE_MATERIALS
from conftest import blendgen, drone_ids, load_metadata, tiny_recipe, write_recipe

# documented sizes (docs/recipe.md, "Drone models"): x (right) by y (forward) by z (up), metres, rotor discs
# included
SIZES = {"micro_quad": (0.21, 0.24, 0.10), "large_quad": (0.50, 0.50, 0.18), "ardrone": (0.52, 0.45, 0.07),
         "hexacopter": (0.56, 0.51, 0.17), "racer_250": (0.304, 0.304, 0.05), "camera_quad": (0.488, 0.488, 0.196),
         "hexa_900": (1.28, 1.16, 0.328), "f450": (0.573, 0.573, 0.225), "mavic": (0.455, 0.429, 0.122),
         "matrice": (1.167, 1.167, 0.502), "hubsan_x4": (0.12, 0.12, 0.044), "fixed_wing": (1.50, 1.00, 0.27)}
PROPELLER_COUNTS = {"micro_quad": 4, "large_quad": 4, "ardrone": 4, "hexacopter": 6, "racer_250": 4,
                    "camera_quad": 4, "hexa_900": 6, "f450": 4, "mavic": 4, "matrice": 4, "hubsan_x4": 4,
                    "fixed_wing": 1}
# designs beyond the presets: rotor counts, frames, body shapes, gear and boxes the presets do not show
VARIANTS = {
    "tri": ("racer_250", {"rotors": 3, "frame": "plus", "body": "box", "landing_gear": "legs", "blades": 2}),
    "octo": ("large_quad", {"rotors": 8, "arm_length": 0.3, "prop_diameter": 0.2, "guards": True, "leds": True}),
    "h6": ("hexacopter", {"frame": "h", "body": "open", "landing_gear": "skids", "payload": True, "gimbal": True}),
    "puller": ("fixed_wing", {"prop": "puller", "blades": 3, "gimbal": False}),
}
# looking straight down from 7 m: (x, y, z) of every drone; the small ones fly higher, nearer the camera, and
# fill the image's upper half, the large ones the lower half
PLACES = {"micro_quad": (-1.1, 0.8, 4.5), "racer_250": (-0.55, 0.8, 4.5), "racer_250_b": (0.0, 0.8, 4.5),
          "tri": (0.55, 0.8, 4.5), "ardrone": (1.1, 0.8, 4.5), "camera_quad": (-0.5, 0.3, 4.5),
          "large_quad": (-1.2, -0.75, 1.0), "hexacopter": (-0.3, -0.75, 1.0), "h6": (0.6, -0.75, 1.0),
          "octo": (1.7, -0.75, 1.0), "hexa_900": (-2.5, -1.5, 1.0), "fixed_wing": (-0.5, -1.95, 1.0),
          "puller": (1.6, -1.95, 1.0), "hubsan_x4": (0.1, 0.3, 4.5), "mavic": (0.75, 0.3, 4.5),
          "f450": (2.8, -0.75, 1.0), "matrice": (-2.6, 0.5, 1.0)}


def test_schema_names_every_model_and_material():
    import bpy  # noqa: F401  (makes bmesh importable)

    from blendgen.blender.drone_models import MATERIALS

    assert list(PRESETS) == list(SIZES)
    assert DRONE_MATERIALS == list(MATERIALS)


def test_every_model_and_material_validates(tmp_path):
    drones = [{"name": f"{model}-{material}", "model": model, "material": material,
               "flight": {"points": [[0, 0, 1], [1, 0, 1]]}}
              for model in PRESETS for material in DRONE_MATERIALS]
    recipe = load_recipe(write_recipe(tmp_path, tiny_recipe(drones=drones)))
    assert [(d["model"], d["material"]) for d in recipe["drones"]] == \
        [(m, mat) for m in PRESETS for mat in DRONE_MATERIALS]
    assert all(d["design"] == PRESETS[d["model"]] for d in recipe["drones"])
    assert load_recipe(write_recipe(tmp_path, tiny_recipe()))["drones"][0]["material"] == "plastic"


def drone(name, **keys):
    return {"name": name, "flight": {"points": [[0, 0, 1], [1, 0, 1]]}, **keys}


def resolved(tmp_path, *drones, seed=1):
    return load_recipe(write_recipe(tmp_path, tiny_recipe(seed=seed, drones=list(drones))))["drones"]


def test_designs_override_presets_and_equal_designs_share_a_collection(tmp_path):
    eight = {"rotors": 8, "frame": "plus", "prop_diameter": 0.14}
    a, b, c, d = resolved(tmp_path, drone("a", model="hexacopter", design=eight),
                          drone("b", model="hexacopter", design=dict(reversed(eight.items()))),
                          drone("c", model="hexacopter"), drone("d", model="fixed_wing", design={"wingspan": 2}))
    assert a["design"] == {**PRESETS["hexacopter"], **eight} == b["design"]
    assert collection_name("hexacopter", a["design"]) == collection_name("hexacopter", b["design"])
    assert re.fullmatch(r"hexacopter_[0-9a-f]{8}", collection_name("hexacopter", a["design"]))
    assert collection_name("hexacopter", c["design"]) == "hexacopter"
    assert d["design"]["wingspan"] == 2 and d["design"]["kind"] == "fixed_wing"


def test_random_members_are_seeded_per_drone_and_keep_given_keys(tmp_path):
    one = resolved(tmp_path, drone("a", model="random"), drone("b", model="random", design={"rotors": 6}))
    again = resolved(tmp_path, drone("a", model="random"), drone("b", model="random", design={"rotors": 6}))
    other = resolved(tmp_path, drone("a", model="random"), seed=2)
    assert one == again and one[0]["design"] != one[1]["design"] and other[0]["design"] != one[0]["design"]
    assert one[1]["design"]["rotors"] == 6
    designs = [resolved(tmp_path, drone("a", model="random"), seed=s)[0]["design"] for s in range(12)]
    assert {d["rotors"] for d in designs} > {4} and len({d["body"] for d in designs}) > 1


@pytest.mark.parametrize("keys, expected", [
    ({"model": "hexacopter", "design": {"rotors": 5}}, r"drones\[0\]\.design\.rotors: expected 3, 4, 6 or 8 rotors, got 5"),
    ({"model": "racer_250", "design": {"rotors": 3, "frame": "h"}},
     r"drones\[0\]\.design\.frame: expected x or plus for 3 rotors .*"),
    ({"model": "racer_250", "design": {"prop_diameter": 0.2}},
     r"drones\[0\]\.design\.prop_diameter: expected a diameter below the 0\.177 m between neighbouring motors .*"),
    ({"model": "racer_250", "design": {"arm_length": 3}},
     r"drones\[0\]\.design\.arm_length: expected a number in \[0\.03, 2\], got 3"),
    ({"model": "racer_250", "design": {"wingspan": 2}},
     r"drones\[0\]\.design\.wingspan: unknown key 'wingspan' for a multirotor design .*fixed_wing designs\)"),
    ({"model": "racer_250", "design": {"blade": 3}}, r".*design\.blade: unknown key 'blade' \(did you mean 'blades'\?\)"),
    ({"model": "fixed_wing", "design": {"kind": "multirotor"}},
     r"drones\[0\]\.design\.kind: expected 'fixed_wing' \(the kind of model fixed_wing\), got 'multirotor'"),
    ({"model": "random", "design": {"landing_gear": "wheels"}},
     r"drones\[0\]\.design\.landing_gear: expected one of 'none', 'legs', 'skids', got 'wheels'"),
    ({"model": "racer_250", "design": [1]}, r"drones\[0\]\.design: expected a design mapping .*"),
    ({"model": "moth"}, r"drones\[0\]\.model: expected one of 'micro_quad', .*'random', got 'moth'"),
    ({"attitude": "level", "attitude_jitter": 2}, r"drones\[0\]\.attitude_jitter: expected 0 with attitude level.*"),
    ({"max_tilt": 90}, r"drones\[0\]\.max_tilt: expected a number in \[1, 89\], got 90"),
    ({"model": "fixed_wing", "flight": {"points": [[0, 0, 1], [1, 0, 1]], "yaw": 30}},
     r"drones\[0\]\.flight: expected no yaw .* for a fixed-wing drone with attitude dynamic.*"),
])
def test_design_errors_are_one_line(tmp_path, keys, expected):
    with pytest.raises(RecipeError) as info:
        resolved(tmp_path, drone("a", **keys))
    text = str(info.value)
    assert "\n" not in text and re.fullmatch(r".*\.yaml:\d+: " + expected, text), text


@pytest.fixture(scope="module")
def family_render(tmp_path_factory):
    folder = tmp_path_factory.mktemp("family")
    drones = []
    for k, (name, (x, y, z)) in enumerate(PLACES.items()):
        model, design = VARIANTS.get(name, (name.removesuffix("_b"), None))
        drones.append({"name": name, "model": model, **({"design": design} if design else {}),
                       "material": DRONE_MATERIALS[k % 4], "color": [0.9, 0.3 + 0.04 * k, 0.1],
                       "accent": [0.1, 0.1, 0.04 * k], "rpm": 3000,
                       "flight": {"points": [[x, y, z], [x, y + 0.001, z]], "smooth": False}})
    recipe = tiny_recipe(name="family", frames=2, resolution=[320, 240], render={"samples": 1},
                         camera={"fov": 60, "position": [0, 0, 7], "look_at": [0, 0.0001, 0]}, drones=drones)
    blendgen("render", write_recipe(folder, recipe), "-o", folder / "out", "--no-export")
    return folder / "out" / "renders" / "family"


@pytest.mark.render
def test_every_family_member_renders_with_its_own_id(family_render):
    meta = load_metadata(family_render)
    K = np.array(meta["intrinsics"]["left"])
    for frame in meta["frames"]:
        index = drone_ids(family_render, frame["frame"])
        for state in frame["drones"]:
            x, y = conventions.project(K, np.array([state["position"]]))[0]
            assert index[round(y), round(x)] == state["id"]
            assert (index == state["id"]).sum() > 20
    by_name = {d["name"]: d for d in meta["drones"]}
    assert by_name["racer_250"]["collection"] == by_name["racer_250_b"]["collection"] == "racer_250"
    assert by_name["racer_250"]["id"] != by_name["racer_250_b"]["id"]
    assert len({o["index"] for o in meta["objects"]}) == len(meta["objects"])  # every part its own index
    for name, d in by_name.items():
        model = VARIANTS.get(name, (name.removesuffix("_b"),))[0]
        counts = {"tri": 3, "octo": 8, "h6": 6}
        assert len(d["propellers"]) == counts.get(name, PROPELLER_COUNTS[model])
        states = [next(s for s in f["drones"] if s["id"] == d["id"]) for f in meta["frames"]]
        axis = 1 if model == "fixed_wing" else 2  # the spin axis (local Z) along the body's +Y or +Z
        for state in states:
            body_from_world = np.linalg.inv(np.asarray(state["world_from_body"]))
            for prop in d["propellers"]:
                assert (body_from_world @ np.asarray(state["parts"][prop]))[axis, 2] == pytest.approx(1, abs=1e-6)
        turned = [(b - a + np.pi) % (2 * np.pi) - np.pi for a, b in zip(*(s["propeller_angles"] for s in states))]
        assert np.allclose(np.abs(turned), 2 * np.pi * 3000 / 60 / meta["fps"] % (2 * np.pi), atol=1e-4)


def _extent(meshes, drone_id, parts, world_from_body):
    """(x, y, z) extent in the body frame of every part, propellers swept over a full turn about their axis."""
    body_from_world = np.linalg.inv(np.asarray(world_from_body))
    points = []
    for name, world_from_part in parts.items():
        pose = body_from_world @ np.asarray(world_from_part)
        vertices = meshes[f"{drone_id}/{name}/vertices"].astype(float)
        turns = np.linspace(0, 2 * np.pi, 73) if "prop" in name else [0.0]
        for a in turns:
            spin = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
            points.append(vertices @ (pose[:3, :3] @ spin).T + pose[:3, 3])
    points = np.concatenate(points)
    return points.max(axis=0) - points.min(axis=0)


@pytest.mark.render
def test_every_preset_has_its_documented_size(family_render):
    meta = load_metadata(family_render)
    meshes = np.load(family_render / "meshes.npz")
    checked = set()
    for d, state in zip(meta["drones"], meta["frames"][0]["drones"]):
        if d["model"] in SIZES and d["name"] not in VARIANTS:
            extent = _extent(meshes, d["id"], state["parts"], state["world_from_body"])
            assert np.allclose(extent, SIZES[d["model"]], rtol=0.02), (d["model"], extent)
            checked.add(d["model"])
    assert checked == set(SIZES)


@pytest.mark.render
def test_drones_are_linked_overrides_with_their_material_and_accent(family_render):
    import bpy

    from blendgen.blender.drone_models import ACCENT_PROPERTY, MATERIALS, material_property

    bpy.ops.wm.open_mainfile(filepath=str(family_render / "scene.blend"))
    meta = load_metadata(family_render)
    library = bpy.data.libraries[0]
    assert len(bpy.data.libraries) == 1 and library.filepath.endswith("drones.blend")
    for spec, d in zip(meta["recipe"]["drones"], meta["drones"]):
        parts = [o for o in bpy.data.objects[f"drone_{spec['name']}"].children_recursive if o.type == "MESH"]
        assert sorted(o.override_library.reference.name for o in parts) == sorted(d["parts"])
        assert all(o.data.library == library for o in parts)  # the mesh data stays in the library: linked
        body = next(o for o in parts if o.override_library.reference.name == f"{d['collection']}_body")
        for key, value in MATERIALS[spec["material"]].items():
            assert body[material_property(key)] == pytest.approx(value)
        assert list(body[ACCENT_PROPERTY]) == pytest.approx(spec["accent"])
