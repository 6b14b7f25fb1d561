"""Aircraft, the distractors beside birds: every model rendered in one sky with a drone and a bird, linked
from the generated library at its documented size with its own id and class in every label format (read
back with pycocotools, TrackEval and ultralytics); a helicopter's main and tail rotors turning at the
recipe's rpm and gear ratio (in the saved scene.blend and in the metadata); exact flow on the moving
helicopter, rotors and boundaries included; aircraft keys and their validation."""

import json
import math
import re

import cv2
import numpy as np
import pytest

from analytic import predicted_flow
from blendgen import conventions
from blendgen.export.classes import BY_NAME, CLASSES
from blendgen.export.samples import read_samples
from blendgen.export.source import RenderedSequence
from blendgen.formats.masks import read_mask16
from blendgen.recipe import RecipeError, load_recipe
from blendgen.recipe.aircraft import HABITS, MODELS, PRESETS
from conftest import blendgen, loader, tiny_recipe, write_recipe
from evaluators import trackeval_scores

# documented sizes (docs/recipe.md, "Aircraft"), metres, along the body's axes x (right), y (forward), z (up)
SIZES = {"airliner": {"x": 35.8, "y": 37.6}, "light_aircraft": {"x": 11.0, "y": 8.28},
         "helicopter": {"rotor": 10.16, "y": 9.5}, "glider": {"x": 17.0, "y": 8.35},
         "balloon": {"x": 17.0, "z": 24.0}, "kite": {"x": 0.8, "z": 1.0}}
KINDS = {"airliner": "airplane", "light_aircraft": "airplane", "helicopter": "helicopter", "glider": "glider",
         "balloon": "balloon", "kite": "kite"}  # each model's kind: its object class
FPS, FRAMES = 24, 5
RPM = 300.0  # the helicopter's main rotor: 12.5 frames a turn
PLACES = {"helicopter": (-1.0, 0.0, -4.0), "kite": (-1.6, -9.0, 1.8), "light_aircraft": (-14.0, 25.0, 14.0),
          "glider": (13.0, 30.0, 10.0), "airliner": (-45.0, 160.0, 75.0), "balloon": (45.0, 110.0, 30.0)}


def flyer(name, x, y, z, dx=0.4, **keys):
    """Flying ``dx`` m along +x over the sequence."""
    return {"name": name, **keys, "flight": {"points": [[x, y, z], [x + dx, y, z]], "smooth": False}}


def test_every_model_validates_with_its_habits(tmp_path):
    assert MODELS == list(PRESETS) == list(SIZES) == list(HABITS)
    fleet = [flyer(model, 0, 0, 1, model=model) for model in MODELS]
    recipe = load_recipe(write_recipe(tmp_path, tiny_recipe(aircraft=fleet)))
    for craft in recipe["aircraft"]:
        assert craft["design"] == PRESETS[craft["model"]] and craft["design"]["kind"] == KINDS[craft["model"]]
        assert {k: craft[k] for k in HABITS[craft["model"]]} == HABITS[craft["model"]]
    slow = load_recipe(write_recipe(tmp_path, tiny_recipe(aircraft=[flyer("h", 0, 0, 1, model="helicopter", rpm=0,
                                                                          design={"blades": 4})])))["aircraft"][0]
    assert slow["rpm"] == 0 and slow["design"]["blades"] == 4 and slow["color"] == HABITS["helicopter"]["color"]
    assert load_recipe(write_recipe(tmp_path, tiny_recipe()))["aircraft"] == []
    negatives = load_recipe(write_recipe(tmp_path, tiny_recipe(drones=[], aircraft=fleet[:1])))
    assert negatives["drones"] == [] and len(negatives["aircraft"]) == 1


@pytest.mark.parametrize("keys, expected", [
    ({"model": "jumbo"}, r"aircraft\[0\]\.model: expected one of 'airliner', .*'kite', got 'jumbo'"),
    ({"rpm": 100}, r"aircraft\[0\]\.rpm: expected 0 or no rpm for a glider of model glider \(nothing on it turns\), "
                   r"got 100"),
    ({"design": {"wingspan": 50}}, r"aircraft\[0\]\.design\.wingspan: expected a number in \[5, 40\], got 50"),
    ({"design": {"rotor_diameter": 9}}, r"aircraft\[0\]\.design\.rotor_diameter: unknown key 'rotor_diameter' for a "
                                        r"glider design \(model glider; it belongs to helicopter designs\)"),
    ({"design": {"chord": 5}}, r"aircraft\[0\]\.design\.chord: expected a number in \[0\.2, 3\], got 5"),
    ({"design": {"chord": 2.9, "length": 5}}, r"aircraft\[0\]\.design\.chord: expected a chord of at most half the "
                                              r"length \(2\.500 m\), got 2\.9"),
    ({"design": {"kind": "kite"}}, r"aircraft\[0\]\.design\.kind: expected 'glider' \(the kind of model glider\), "
                                   r"got 'kite'"),
    ({"name": "alpha"}, r"aircraft\[0\]\.name: expected a name no drone has, got 'alpha' \(already used by drones\[0\]\)"),
    ({"flight": {"points": [[0, 0, 1], [1, 0, 1]], "yaw": 30}},
     r"aircraft\[0\]\.flight: expected no yaw .* for a glider with attitude dynamic.*"),
    ({"attitude": "level", "attitude_jitter": 2}, r"aircraft\[0\]\.attitude_jitter: expected 0 with attitude level.*"),
])
def test_aircraft_errors_are_one_line(tmp_path, keys, expected):
    with pytest.raises(RecipeError) as info:
        load_recipe(write_recipe(tmp_path, tiny_recipe(aircraft=[{**flyer("a", 0, 0, 1, model="glider"), **keys}])))
    text = str(info.value)
    assert "\n" not in text and re.fullmatch(r".*\.yaml:\d+: " + expected, text), text


@pytest.mark.parametrize("model, design, expected", [
    ("helicopter", {"rotor_diameter": 12, "length": 8}, r"design\.rotor_diameter: expected a main rotor that clears "
                                                          r"the tail rotor: radii of at most 5\.120 m together .*"),
    ("balloon", {"height": 20}, r"design\.height: expected a height of at least 1\.3 x the diameter \(22\.100 m.*"),
    ("balloon", {"gores": 15}, r"design\.gores: expected an even count .*, got 15"),
])
def test_design_checks(tmp_path, model, design, expected):
    with pytest.raises(RecipeError, match=r"aircraft\[0\]\." + expected):
        load_recipe(write_recipe(tmp_path, tiny_recipe(aircraft=[flyer("a", 0, 0, 1, model=model, design=design)])))


def test_aircraft_keys_are_drawn_in_batches(tmp_path):
    """A batch draws each sequence's model, a design key and the rpm; every sequence validates."""
    from blendgen.batch import resolve_batch

    craft = {**flyer("craft", 0, 40, 20), "model": {"choice": ["light_aircraft", "helicopter"]},
             "rpm": {"range": [300, 2500]}, "design": {"blades": {"choice": [2, 3, 4]}}}
    balloon = {**flyer("balloon", 0, 60, 30), "model": "balloon", "design": {"diameter": {"range": [14.0, 18.4]}}}
    path = write_recipe(tmp_path, tiny_recipe(name="fleet", drones=[], aircraft=[craft, balloon]))
    sequences = [resolved for _, resolved in resolve_batch(path, 12, 3)]
    models = {r["aircraft"][0]["model"] for r in sequences}
    assert models == {"light_aircraft", "helicopter"}
    assert all(300 <= r["aircraft"][0]["rpm"] <= 2500 and r["aircraft"][0]["design"]["blades"] in (2, 3, 4)
               for r in sequences)
    diameters = [r["aircraft"][1]["design"]["diameter"] for r in sequences]
    assert all(14 <= d <= 18.4 for d in diameters) and len(set(diameters)) == len(diameters)
    assert [r["aircraft"][1]["design"]["kind"] for r in sequences] == ["balloon"] * 12


@pytest.fixture(scope="module")
def sky(tmp_path_factory):
    """Every aircraft model, a pigeon and a micro quad over an empty world, flying along +x; the helicopter
    close to the camera and below it (its rotor disc seen from above), its rotors at RPM."""
    folder = tmp_path_factory.mktemp("aircraft")
    fleet = [flyer(model, *place, model=model, **({"rpm": RPM} if model == "helicopter" else {}))
             for model, place in PLACES.items()]
    recipe = tiny_recipe(
        name="fleet", fps=FPS, frames=FRAMES, resolution=[160, 120], render={"samples": 1}, scene={"kind": "empty"},
        camera={"fov": 70, "baseline": None, "position": [0, -14, 3], "look_at": [0, 0, 3]},
        drones=[flyer("quad", 1.2, -11.0, 2.4, dx=0.1, model="micro_quad")],
        birds=[flyer("pigeon", 3.0, -9.0, 4.6, dx=0.2, model="pigeon")], aircraft=fleet,
        outputs={"backward_flow": False, "depth": False, "radial_depth": False, "localisation": False,
                 "torchvision": False})
    blendgen("render", write_recipe(folder, recipe), "-o", folder / "out")
    return folder / "out", RenderedSequence.load(folder / "out" / "renders" / "fleet")


def states(seq, name):
    drone = next(d for d in seq.metadata["drones"] if d["name"] == name)
    return drone, [next(s for s in f["drones"] if s["id"] == drone["id"]) for f in seq.metadata["frames"]]


def local(state, part):
    """body_from_part of a metadata state."""
    return np.linalg.inv(np.asarray(state["world_from_body"])) @ np.asarray(state["parts"][part])


@pytest.mark.render
def test_every_aircraft_renders_with_its_own_id_and_class_at_its_documented_size(sky):
    out, seq = sky
    meta = seq.metadata
    assert [(d["name"], d["class"]) for d in meta["drones"]] == \
        [("quad", "drone"), ("pigeon", "bird"), *((model, KINDS[model]) for model in PLACES)]
    assert [d["id"] for d in meta["drones"]] == list(range(1, 9))  # ids go on after the drones' and birds'
    assert len({o["index"] for o in meta["objects"]}) == len(meta["objects"])
    for frame in range(1, FRAMES + 1):
        ids = read_mask16(out / "training" / "instance_masks" / "fleet" / f"{conventions.frame_name(frame)}.png")
        assert all((ids == d["id"]).sum() > 8 for d in meta["drones"]), [(ids == d["id"]).sum() for d in meta["drones"]]
    meshes = np.load(seq.directory / "meshes.npz")
    for model, size in SIZES.items():
        drone, (first, *_) = states(seq, model)
        assert drone["model"] == model and drone["collection"] == model and drone["library"] == "drones.blend"
        points = {part: meshes[f"{drone['id']}/{part}/vertices"] @ local(first, part)[:3, :3].T + local(first, part)[:3, 3]
                  for part in drone["parts"]}
        # a helicopter's length is its fuselage's (the tail rotor reaches beyond it); else every part
        measured = points[f"{model}_body"] if model == "helicopter" else np.concatenate(list(points.values()))
        extent = dict(zip("xyz", measured.max(axis=0) - measured.min(axis=0)))
        if model == "helicopter":
            rotor = meshes[f"{drone['id']}/helicopter_prop_main/vertices"]
            extent["rotor"] = 2 * np.hypot(rotor[:, 0], rotor[:, 1]).max()
        for axis, metres in size.items():
            assert extent[axis] == pytest.approx(metres, rel=0.02), (model, axis, extent)
    propellers = {d["name"]: d["propellers"] for d in meta["drones"] if d["name"] in PLACES}
    assert propellers == {"airliner": [], "light_aircraft": ["light_aircraft_prop_1"],
                          "helicopter": ["helicopter_prop_main", "helicopter_prop_tail"], "glider": [], "balloon": [],
                          "kite": []}


@pytest.mark.render
def test_helicopter_rotors_turn_at_the_recipes_rpm_and_gear_ratio(sky):
    import bpy

    _, seq = sky
    drone, frames = states(seq, "helicopter")
    ratio = PRESETS["helicopter"]["tail_ratio"]
    per_frame = {"main": 2 * math.pi * RPM / 60 / FPS, "tail": 2 * math.pi * RPM * ratio / 60 / FPS}
    # the metadata: rotor angles about the rotors' own axes, and the parts' poses, advance by rpm / 60 / fps turns
    angles = np.array([state["propeller_angles"] for state in frames])
    for k, rotor in enumerate(("main", "tail")):
        step = np.diff(np.unwrap(angles[:, k]))
        assert np.allclose((step - per_frame[rotor] + math.pi) % (2 * math.pi) - math.pi, 0, atol=1e-5), (rotor, step)
    main = [local(state, "helicopter_prop_main") for state in frames]
    turned = [math.atan2(m[1, 0], m[0, 0]) for m in main]
    assert np.allclose(np.diff(np.unwrap(turned)), per_frame["main"], atol=1e-5)
    # the saved scene: keyed over one turn, repeated for ever (2 s, beyond the rendered frames)
    bpy.ops.wm.open_mainfile(filepath=str(seq.directory / "scene.blend"))
    scene = bpy.context.scene
    rotors = {rotor: next(o for o in bpy.data.objects if o.override_library
                          and o.override_library.reference.name == f"helicopter_prop_{rotor}") for rotor in per_frame}
    for rotor, obj in rotors.items():
        values = []
        for t in np.arange(1, 49, 0.25):
            scene.frame_set(int(t), subframe=t - int(t))
            values.append(obj.rotation_euler.z)
        speed = np.diff(values) / 0.25
        assert np.allclose(speed, per_frame[rotor], rtol=1e-4), rotor
    assert rotors["main"].rotation_mode == rotors["tail"].rotation_mode == "ZYX"


@pytest.mark.render
def test_flow_on_a_moving_helicopter_is_rigid_part_motion_at_every_pixel(sky):
    out, seq = sky
    drone_of, part_of = seq.object_tables
    helicopter = states(seq, "helicopter")[0]["id"]
    rotor_pixels = 0
    for index in range(seq.frame_count - 1):
        samples, _ = read_samples(seq, "left", index, with_flow=False)
        exported = cv2.readOpticalFlow(str(out / "training" / "flow" / "fleet" / f"{conventions.frame_name(index + 1)}.flo"))
        truth = predicted_flow(seq, samples.depth, samples.objects, index, index + 1)
        mask = drone_of[samples.objects] == helicopter
        edge = mask & (cv2.erode(mask.astype(np.uint8), np.ones((3, 3), np.uint8)) == 0)
        rotor = mask & (part_of[samples.objects] == conventions.PART_PROPELLER)
        assert mask.sum() > 300 and edge.sum() > 100 and rotor.sum() > 20
        rotor_pixels += rotor.sum()
        assert np.abs(exported - truth).max() < 0.05  # every pixel, the rotors' and boundaries included
        assert np.linalg.norm(truth, axis=-1)[rotor].max() > 5  # the blades sweep pixels a frame
    assert rotor_pixels > 100


@pytest.mark.render
def test_every_class_loads_with_its_own_id_in_pycocotools_and_trackeval(sky, tmp_path):
    from pycocotools.coco import COCO

    out, seq = sky
    labels = json.loads((out / "training" / "objects" / "fleet.json").read_text())
    visible = [o for o in labels["objects"] if o["box"] is not None]
    names = [c.name for c in CLASSES]
    assert names == ["drone", "bird", "airplane", "helicopter", "glider", "balloon", "kite"]
    assert sorted({o["class"] for o in visible}, key=names.index) == names
    coco = COCO(str(out / "annotations" / "coco_instances.json"))
    assert [(c["id"], c["name"]) for c in coco.loadCats(coco.getCatIds())] == list(enumerate(names, start=1))
    for name in names:
        annotations = coco.loadAnns(coco.getAnnIds(catIds=[BY_NAME[name].coco]))
        assert sorted(a["track_id"] for a in annotations) == sorted(o["id"] for o in visible if o["class"] == name)
    gt = out / "mot" / "blendgen-train" / "fleet" / "gt" / "gt.txt"
    rows = [line.split(",") for line in gt.read_text().splitlines()]
    drones = {o["id"] for o in visible if o["class"] == "drone"}
    assert all((r[6], r[7]) == (("1", "1") if int(r[1]) in drones else ("0", "8")) for r in rows)
    visdrone = [line.split(",") for line in (out / "visdrone" / "fleet.txt").read_text().splitlines()]
    assert all((r[6], r[7]) == (("1", "11") if int(r[1]) in drones else ("0", "0")) for r in visdrone)
    # TrackEval: a tracker boxing every object, aircraft included, is perfect on the drones (they are distractors)
    tracker = tmp_path / "trackers" / "blendgen-train" / "all" / "data" / "fleet.txt"
    tracker.parent.mkdir(parents=True)
    tracker.write_text("".join(",".join(r[:6]) + ",1,-1,-1,-1\n" for r in rows))
    scores = trackeval_scores({"BENCHMARK": "blendgen", "SPLIT_TO_EVAL": "train", "GT_FOLDER": str(out / "mot"),
                               "TRACKERS_FOLDER": str(tmp_path / "trackers")})["all"]["fleet"]
    assert scores["HOTA"] == scores["MOTA"] == 1.0 and scores["GT_Dets"] == scores["Dets"] == FRAMES


@pytest.mark.render
def test_ultralytics_reads_every_class_with_its_own_id(sky, tmp_path, monkeypatch):
    out, _ = sky
    visible = [o for o in json.loads((out / "training" / "objects" / "fleet.json").read_text())["objects"] if o["box"]]
    names = [c.name for c in CLASSES]
    monkeypatch.setenv("YOLO_OFFLINE", "1")
    monkeypatch.setenv("YOLO_CONFIG_DIR", str(tmp_path / "config"))
    utils = loader("ultralytics.data.utils")
    monkeypatch.setattr(utils, "check_font", lambda font: None)
    from ultralytics.cfg import get_cfg
    from ultralytics.data.build import build_yolo_dataset
    from ultralytics.utils import DEFAULT_CFG

    data = utils.check_det_dataset(str(out / "yolo" / "data.yaml"))
    assert data["names"] == dict(enumerate(names)) and data["nc"] == len(names)
    built = build_yolo_dataset(get_cfg(DEFAULT_CFG, {"imgsz": 160}), data["train"], batch=1, data=data, mode="train")
    classes = np.concatenate([label["cls"].ravel() for label in built.labels])
    for name in names:
        assert (classes == BY_NAME[name].yolo).sum() == sum(o["class"] == name for o in visible)


@pytest.mark.render
def test_the_statistics_report_shows_every_class_in_its_own_row(sky, tmp_path):
    from blendgen.stats import compute_stats
    from blendgen.stats.report import write_report

    out, seq = sky
    stats = compute_stats(out, [])
    summary = stats["datasets"][0]["summary"]
    assert summary["drones"] == 1  # the drone counts count drones only
    objects = {name: sum(d["class"] == name for d in seq.metadata["drones"]) for name in summary["classes"]}
    assert objects == {"airplane": 2, "balloon": 1, "bird": 1, "drone": 1, "glider": 1, "helicopter": 1, "kite": 1}
    assert all(summary["classes"][name]["objects"] == n for name, n in objects.items())
    write_report(stats, tmp_path / "report")
    page = (tmp_path / "report" / "report.html").read_text()
    table = page.split("<h3>Object classes</h3>")[1].split("</table>")[0]
    rows = [re.findall(r"<td[^>]*>(.*?)</td>", row) for row in table.split("<tr>")[2:]]
    assert [r[1:3] for r in rows] == [[name, str(n)] for name, n in sorted(objects.items())]


@pytest.mark.render
def test_aircraft_meshes_are_the_same_on_every_run(tmp_path):
    """Each model's generated meshes: the same vertices and faces, in the same order, from two builds."""
    import bpy

    from blendgen.blender import drone_models

    def build(path):
        bpy.ops.wm.read_factory_settings(use_empty=True)
        drone_models.write_library(path, PRESETS)
        bpy.ops.wm.read_factory_settings(use_empty=True)
        with bpy.data.libraries.load(str(path)) as (source, target):
            target.meshes = sorted(source.meshes)
        return {mesh.name: (np.array([v.co for v in mesh.vertices]), np.array([list(p.vertices) for p in mesh.polygons],
                                                                            dtype=object), [p.material_index for p in mesh.polygons])
                for mesh in target.meshes}

    first, second = build(tmp_path / "a.blend"), build(tmp_path / "b.blend")
    assert sorted(first) == sorted(second) and {f"{m}_body" for m in MODELS} <= set(first)
    for name, (vertices, faces, slots) in first.items():
        other = second[name]
        assert np.array_equal(vertices, other[0]) and faces.tolist() == other[1].tolist() and slots == other[2], name
