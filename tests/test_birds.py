"""Birds, the distractors: every model rendered in one sky with a drone, linked from the generated library
at its documented size with its own id; wings beating at the recipe's frequency (in the saved scene.blend
and in the metadata's part poses); exact flow on the flapping wings; bird keys and their validation."""

import json
import math
import re

import cv2
import numpy as np
import pytest

from analytic import predicted_flow
from blendgen import conventions
from blendgen.export.samples import read_samples
from blendgen.export.source import RenderedSequence
from blendgen.formats.masks import read_mask16
from blendgen.recipe import RecipeError, load_recipe
from blendgen.recipe.birds import HABITS, MODELS, PRESETS
from conftest import blendgen, tiny_recipe, write_recipe

# documented sizes (docs/recipe.md, "Birds"): wingspan x length, metres
SIZES = {"sparrow": (0.24, 0.15), "swallow": (0.33, 0.18), "pigeon": (0.66, 0.32), "gull": (1.40, 0.60),
         "raptor": (1.20, 0.52)}
FPS, FRAMES = 24, 9
FLAPPING = {"flapper": 3.0, "pigeon_flap": 6.0}  # Hz: beats of 8 and 4 frames
GLIDERS = {"sparrow": (-0.6, -2.277, 2.039), "swallow": (0.55, -2.277, 2.039), "pigeon": (-1.1, -0.968, 2.813),
           "gull": (-1.4, -0.555, 1.021), "raptor": (1.4, -0.555, 1.021)}


def flyer(name, x, y, z, **keys):
    """Flying 0.3 m along +y over the sequence, nose along it."""
    return {"name": name, **keys, "flight": {"points": [[x, y, z], [x, y + 0.3, z]], "smooth": False}}


def test_every_model_validates_with_its_habits(tmp_path):
    assert MODELS == list(PRESETS) == list(SIZES) == list(HABITS)
    birds = [flyer(model, 0, 0, 1, model=model) for model in MODELS]
    recipe = load_recipe(write_recipe(tmp_path, tiny_recipe(birds=birds)))
    for bird in recipe["birds"]:
        assert bird["design"] == PRESETS[bird["model"]]
        assert {k: bird[k] for k in HABITS[bird["model"]]} == HABITS[bird["model"]]
    glider = load_recipe(write_recipe(tmp_path, tiny_recipe(birds=[flyer("g", 0, 0, 1, model="gull", flap_hz=0,
                                                                          color=[1, 1, 1])])))["birds"][0]
    assert glider["flap_hz"] == 0 and glider["color"] == [1, 1, 1] and glider["accent"] == HABITS["gull"]["accent"]
    assert load_recipe(write_recipe(tmp_path, tiny_recipe()))["birds"] == []


@pytest.mark.parametrize("keys, expected", [
    ({"flap_hz": 31}, r"birds\[0\]\.flap_hz: expected a number in \[0, 30\], got 31"),
    ({"model": "crow"}, r"birds\[0\]\.model: expected one of 'sparrow', .*'raptor', got 'crow'"),
    ({"design": {"wingspan": 0.2}}, r"birds\[0\]\.design\.wingspan: expected a wingspan of at least 0\.8 x the "
                                    r"length \(0\.256 m; .*\), got 0\.2"),
    ({"design": {"chord": 0.5}}, r"birds\[0\]\.design\.chord: expected a chord of at most the wing's length .*"),
    ({"design": {"rotors": 4}}, r"birds\[0\]\.design\.rotors: unknown key 'rotors' \(expected one of kind, .*\)"),
    ({"design": {"tip": "square"}}, r"birds\[0\]\.design\.tip: expected one of 'rounded', 'pointed', 'slotted'.*"),
    ({"rpm": 100}, r"birds\[0\]\.rpm: unknown key 'rpm' .*"),
    ({"name": "alpha"}, r"birds\[0\]\.name: expected a name no drone has, got 'alpha' \(already used by drones\[0\]\)"),
    ({"flight": {"points": [[0, 0, 1], [1, 0, 1]], "yaw": 30}},
     r"birds\[0\]\.flight: expected no yaw .* for a bird with attitude dynamic.*"),
])
def test_bird_errors_are_one_line(tmp_path, keys, expected):
    with pytest.raises(RecipeError) as info:
        load_recipe(write_recipe(tmp_path, tiny_recipe(birds=[{**flyer("b", 0, 0, 1, model="pigeon"), **keys}])))
    text = str(info.value)
    assert "\n" not in text and re.fullmatch(r".*\.yaml:\d+: " + expected, text), text


@pytest.fixture(scope="module")
def sky(tmp_path_factory):
    """Seen from behind and above: a flapping gull near the camera, a flapping pigeon, every model gliding
    and a micro quad, flying along +y."""
    folder = tmp_path_factory.mktemp("sky")
    birds = [flyer("flapper", 0, -1.795, 2.622, model="gull", flap_hz=FLAPPING["flapper"]),
             flyer("pigeon_flap", 1.0, -0.714, 2.654, model="pigeon", flap_hz=FLAPPING["pigeon_flap"])]
    birds += [flyer(model, *place, model=model, flap_hz=0) for model, place in GLIDERS.items()]
    recipe = tiny_recipe(
        name="sky", fps=FPS, frames=FRAMES, resolution=[160, 120], render={"samples": 1}, scene={"kind": "empty"},
        camera={"fov": 60, "baseline": None, "position": [0, -4, 4], "look_at": [0, 0, 1.5]},
        drones=[flyer("quad", 0, -1.218, 0.905, model="micro_quad")], birds=birds,
        outputs={"backward_flow": False, "depth": False, "radial_depth": False, "coco": False, "yolo": False,
                 "mot": False, "visdrone": False, "localisation": False, "torchvision": False})
    blendgen("render", write_recipe(folder, recipe), "-o", folder / "out")
    return folder / "out", RenderedSequence.load(folder / "out" / "renders" / "sky")


def states(seq, name):
    drone = next(d for d in seq.metadata["drones"] if d["name"] == name)
    return drone, [next(s for s in f["drones"] if s["id"] == drone["id"]) for f in seq.metadata["frames"]]


def local(state, part):
    """body_from_part of a metadata state."""
    return np.linalg.inv(np.asarray(state["world_from_body"])) @ np.asarray(state["parts"][part])


def flap_angle(body_from_part):
    """The angle about the part's Y axis (a wing's hinge, the body's forward axis), rad."""
    return math.atan2(body_from_part[0, 2], body_from_part[0, 0])


@pytest.mark.render
def test_every_bird_model_renders_with_its_own_id_at_its_documented_size(sky):
    out, seq = sky
    meta = seq.metadata
    assert [(d["name"], d["class"]) for d in meta["drones"]] == \
        [("quad", "drone"), *((name, "bird") for name in ["flapper", "pigeon_flap", *GLIDERS])]
    assert [d["id"] for d in meta["drones"]] == list(range(1, 9))  # ids go on from the drones'
    assert len({o["index"] for o in meta["objects"]}) == len(meta["objects"])
    meshes = np.load(seq.directory / "meshes.npz")
    for frame in range(1, FRAMES + 1):
        ids = read_mask16(out / "training" / "instance_masks" / "sky" / f"{conventions.frame_name(frame)}.png")
        assert all((ids == d["id"]).sum() > 8 for d in meta["drones"])
    for model in GLIDERS:
        drone, (first, *_) = states(seq, model)
        assert drone["model"] == model and drone["collection"] == model and drone["library"] == "drones.blend"
        assert len(drone["wings"]) == 4 and set(drone["wings"]) < set(drone["parts"])
        points = np.concatenate([meshes[f"{drone['id']}/{part}/vertices"] @ local(first, part)[:3, :3].T
                                 + local(first, part)[:3, 3] for part in drone["parts"]])
        extent = points.max(axis=0) - points.min(axis=0)  # gliding: the wings spread level
        assert extent[:2] == pytest.approx(SIZES[model], rel=0.02), (model, extent)
        assert np.asarray(first["world_from_body"])[:3, 1] == pytest.approx([0, 1, 0], abs=1e-6)  # nose along +y


@pytest.mark.render
def test_birds_are_linked_overrides_whose_wings_beat_at_the_recipes_frequency(sky):
    import bpy

    _, seq = sky
    bpy.ops.wm.open_mainfile(filepath=str(seq.directory / "scene.blend"))
    scene = bpy.context.scene
    (library,) = bpy.data.libraries
    assert library.filepath.endswith("drones.blend")
    arms = {}
    for name in ["flapper", "pigeon_flap", *GLIDERS]:
        drone, _ = states(seq, name)
        root = bpy.data.objects[f"bird_{name}"]
        parts = [o for o in root.children_recursive if o.type == "MESH"]
        assert sorted(o.override_library.reference.name for o in parts) == sorted(drone["parts"])
        assert all(o.data.library == library for o in parts)  # the mesh data stays in the library: linked
        arms[name] = [next(o for o in parts if o.override_library.reference.name == f"{drone['collection']}_{arm}")
                      for arm in ("arm_left", "arm_right")]
    times = np.arange(1, 49, 0.125)  # 2 s, beyond the rendered frames: the beat repeats for ever
    angles = {name: [] for name in arms}
    for t in times:
        scene.frame_set(int(t), subframe=t - int(t))
        for name, (left, right) in arms.items():
            body = np.linalg.inv(np.array(bpy.data.objects[f"bird_{name}"].matrix_world))
            angles[name].append((flap_angle(body @ np.array(left.matrix_world)),
                                 flap_angle(body @ np.array(right.matrix_world))))
    for name, sampled in angles.items():
        left, right = np.array(sampled).T
        assert np.allclose(left, -right, atol=1e-6)  # mirrored: both wings up together
        if name not in FLAPPING:
            assert np.abs(left).max() < 1e-6  # gliding, wings level
            continue
        rising = np.flatnonzero((left[:-1] < 0) & (left[1:] >= 0))
        crossings = times[rising] - left[rising] / (left[rising + 1] - left[rising]) * 0.125
        beats = len(crossings) - 1
        assert beats >= 5 and FPS / ((crossings[-1] - crossings[0]) / beats) == pytest.approx(FLAPPING[name], rel=1e-3)
        amplitude = HABITS["gull" if name == "flapper" else "pigeon"]["flap_amplitude"]
        # within 3 %: the keys are 24 points of a beat, linear between them
        assert math.degrees(np.abs(left).max()) == pytest.approx(amplitude, rel=0.03)
        # the metadata's part poses hold the same angles, one beat = fps / flap_hz frames apart
        drone, frames = states(seq, name)
        arm = f"{drone['collection']}_arm_left"
        recorded = np.array([flap_angle(local(state, arm)) for state in frames])
        assert recorded == pytest.approx(left[::8][:FRAMES], abs=1e-5)
        period = round(FPS / FLAPPING[name])
        assert recorded[period:] == pytest.approx(recorded[:-period], abs=1e-5)
        assert recorded[period // 2:] == pytest.approx(-recorded[:-(period // 2)], abs=1e-5)  # half a beat
        assert np.ptp(recorded) > math.radians(amplitude)


@pytest.mark.render
def test_flow_on_flapping_wings_is_their_rigid_part_motion_at_every_pixel(sky):
    out, seq = sky
    drone_of, part_of = seq.object_tables
    flapper = states(seq, "flapper")[0]["id"]
    fastest = 0.0
    for index in range(seq.frame_count - 1):
        samples, _ = read_samples(seq, "left", index, with_flow=False)
        exported = cv2.readOpticalFlow(str(out / "training" / "flow" / "sky" / f"{conventions.frame_name(index + 1)}.flo"))
        truth = predicted_flow(seq, samples.depth, samples.objects, index, index + 1)
        wing = (drone_of[samples.objects] == flapper) & (part_of[samples.objects] == conventions.PART_WING)
        edge = wing & (cv2.erode(wing.astype(np.uint8), np.ones((3, 3), np.uint8)) == 0)
        assert wing.sum() > 150 and edge.sum() > 60
        fastest = max(fastest, np.linalg.norm(truth, axis=-1)[wing].max())
        assert np.abs(exported - truth).max() < 0.05  # every pixel, the wings' boundaries included
        parts = cv2.imread(str(out / "training" / "parts" / "sky" / f"{conventions.frame_name(index + 1)}.png"),
                           cv2.IMREAD_UNCHANGED)
        assert np.array_equal(parts, part_of[samples.objects])
    assert fastest > 12  # px/frame, at the wing tips


@pytest.mark.render
def test_a_sequence_of_birds_only_is_a_set_of_labelled_negatives(tmp_path):
    """No drone at all (Drone-vs-Bird negatives): the bird is labelled in every format, as a bird."""
    recipe = tiny_recipe(name="negatives", frames=2, resolution=[64, 48], render={"samples": 1},
                         camera={"fov": 60, "position": [0, -3, 1.5], "look_at": [0, 0, 1.5]}, drones=[],
                         birds=[flyer("gull", -0.3, 0.6, 1.5, model="gull")])
    out = tmp_path / "out"
    blendgen("render", write_recipe(tmp_path, recipe), "-o", out)
    mask = read_mask16(out / "training" / "instance_masks" / "negatives" / "frame_0001.png")
    assert set(np.unique(mask)) == {0, 1}
    coco = json.loads((out / "annotations" / "coco_instances.json").read_text())
    assert [a["category_id"] for a in coco["annotations"]] == [2, 2]
    rows = (out / "mot" / "blendgen-train" / "negatives" / "gt" / "gt.txt").read_text().split()
    assert [row.split(",")[6:8] for row in rows] == [["0", "8"], ["0", "8"]]  # ignored, distractor class
    labels = sorted((out / "yolo" / "labels").rglob("negatives_*.txt"))
    assert [path.read_text().split()[0] for path in labels] == ["1", "1"]
    with pytest.raises(RecipeError, match=r"drones: expected at least one drone \(or, for a sequence of negatives"):
        load_recipe(write_recipe(tmp_path, {**recipe, "birds": []}))
