"""Dataset-wide export and the annotation formats, checked with their own evaluators."""

import json

import cv2
import numpy as np
import pytest
import synthetic as syn
import yaml
from pycocotools import mask as mask_utils

from blendgen.export import export_dataset
from blendgen.export.classes import CLASSES
from blendgen.export.files import place_rgb_png
from blendgen.export.outputs import resolve_outputs
from blendgen.export.yolo import split_sequences
from evaluators import coco_self_ap, motmetrics_scores

FAST = {"flow": False, "stereo_matching": False}


def two_drones(frames=4):
    return syn.Setup(
        width=64, height=48, focal=50.0, cameras=[syn.camera_pose(yaw=0.01 * k) for k in range(frames)],
        drones=[syn.Drone(1, (0.4, 0.4, 0.4), [(-1.5 + 0.5 * k, 7.0, 0.0) for k in range(frames)], name="alpha"),
                syn.Drone(2, (0.3, 0.3, 0.3), [(1.2, 5.0, 0.6 - 0.3 * k) for k in range(frames)], name="bravo")],
    )


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("dataset")
    syn.build(root, "alpha_seq", two_drones())
    syn.build(root, "bravo_seq", syn.Setup(cameras=[syn.camera_pose()] * 2,
                                           drones=[syn.Drone(4, (0.5, 0.5, 0.5), [(0.0, 6.0, 0.0)] * 2)]))
    splits = export_dataset(root, outputs=FAST, log=lambda _: None)
    return root, splits


def labels(root, seq):
    return json.loads((root / "training" / "objects" / f"{seq}.json").read_text())


def test_coco_loads_and_evaluates_perfectly_against_itself(dataset):
    root, _ = dataset
    for iou_type in ("bbox", "segm"):
        gt, ap = coco_self_ap(root / "annotations" / "coco_instances.json", iou_type)
        assert ap == pytest.approx(1.0)
    assert len(gt.getImgIds()) == 4 + 2 and gt.loadCats([1])[0]["name"] == "drone"
    image = gt.loadImgs([1])[0]
    assert image["file_name"] == "training/clean/alpha_seq/frame_0001.png" and (root / image["file_name"]).exists()
    assert image["sequence"] == "alpha_seq" and image["frame"] == 1
    first = gt.loadAnns(gt.getAnnIds(imgIds=[1]))[0]
    decoded = mask_utils.decode(first["segmentation"])
    assert decoded.sum() == first["area"]
    ys, xs = np.nonzero(decoded)
    assert first["bbox"] == [xs.min(), ys.min(), xs.max() - xs.min() + 1, ys.max() - ys.min() + 1]
    assert {"track_id", "distance", "truncation", "occlusion"} <= set(first)


def test_mot_ground_truth_scores_perfectly_against_itself(dataset):
    root, _ = dataset
    folder = root / "mot" / "blendgen-train" / "alpha_seq"
    assert motmetrics_scores(folder / "gt" / "gt.txt") == (1.0, 1.0, 4)
    row = (folder / "gt" / "gt.txt").read_text().splitlines()[0].split(",")
    assert row[0] == "1" and row[6:8] == ["1", "1"]
    seqinfo = (folder / "seqinfo.ini").read_text()
    assert "seqLength=4" in seqinfo and "imWidth=64" in seqinfo and "imDir=img1" in seqinfo
    assert (folder / "img1" / "000004.png").exists()
    assert (root / "mot" / "seqmaps" / "blendgen-train.txt").read_text() == "name\nalpha_seq\nbravo_seq\n"


def test_yolo_labels_parse_back_to_the_boxes(dataset):
    root, splits = dataset
    assert splits == {"train": ["alpha_seq"], "val": ["bravo_seq"]}
    data = yaml.safe_load((root / "yolo" / "data.yaml").read_text())
    assert data["train"] == "images/train" and data["val"] == "images/val" and data["names"] == {
        0: "drone", 1: "bird", 2: "airplane", 3: "helicopter", 4: "glider", 5: "balloon", 6: "kite"}
    objects = [o for o in labels(root, "alpha_seq")["objects"] if o["frame"] == 2 and o["box"]]
    rows = (root / "yolo" / "labels" / "train" / "alpha_seq_frame_0002.txt").read_text().splitlines()
    assert len(rows) == len(objects) == 2
    for row, o in zip(rows, objects):
        cls, cx, cy, w, h = row.split()
        box = [float(cx) * 64 - float(w) * 32, float(cy) * 48 - float(h) * 24, float(w) * 64, float(h) * 48]
        assert cls == "0"
        np.testing.assert_allclose(box, o["box"], atol=1e-4)
    image = cv2.imread(str(root / "yolo" / "images" / "val" / "bravo_seq_frame_0001.png"))
    assert image.shape == (33, 48, 3)


def test_visdrone_and_localisation_rows(dataset):
    root, _ = dataset
    rows = (root / "visdrone" / "alpha_seq.txt").read_text().splitlines()
    visible = [o for o in labels(root, "alpha_seq")["objects"] if o["box"]]
    assert len(rows) == len(visible)
    first = rows[0].split(",")
    assert first[:2] == ["1", str(visible[0]["id"])] and first[6:8] == ["1", "11"]
    csv = (root / "localisation" / "alpha_seq.csv").read_text().splitlines()
    assert len(csv) == 1 + 4 * 2


def test_export_is_deterministic_and_prunes_stale_yolo_files(dataset):
    root, _ = dataset
    (root / "yolo" / "labels" / "train" / "gone_frame_0001.txt").write_text("0 0.5 0.5 0.1 0.1\n")
    export_dataset(root, outputs=FAST, log=lambda _: None)
    assert not (root / "yolo" / "labels" / "train" / "gone_frame_0001.txt").exists()
    assert not list(root.rglob(".*tmp-*"))


def test_every_product_is_deterministic(tmp_path):
    setup = two_drones(frames=3)
    setup.baseline = 0.12
    syn.build(tmp_path, "again", setup)

    def snapshot():
        export_dataset(tmp_path, log=lambda _: None)
        return {p: p.read_bytes() for p in sorted(tmp_path.rglob("*")) if p.is_file() and "renders" not in p.parts}

    first = snapshot()
    assert any("disparities_sgbm" in p.parts for p in first) and any("flow_viz" in p.parts for p in first)
    assert snapshot() == first


def test_splits_and_outputs_flags():
    assert split_sequences(["only"]) == {"train": ["only"], "val": []}
    assert split_sequences(list("gfedcba")) == {"train": list("acdef"), "val": ["b", "g"]}
    metadata = {"recipe": {"outputs": {"radial_depth": False, "coco": True, "masks": False, "mot": False}}}
    assert resolve_outputs(metadata, {"mot": True}) == {**resolve_outputs({}), "radial_depth": False}
    defaults = resolve_outputs({})
    assert not defaults.pop("preview") and all(defaults.values())  # every product but the opt-in preview
    with pytest.raises(ValueError, match="unknown outputs"):
        resolve_outputs({}, {"sgbm": True})


def test_single_sequence_dataset_puts_everything_in_train(tmp_path):
    syn.build(tmp_path, "solo", syn.Setup(cameras=[syn.camera_pose()] * 2,
                                          drones=[syn.Drone(1, (0.5, 0.5, 0.5), [(0.0, 6.0, 0.0)] * 2)]))
    assert export_dataset(tmp_path, outputs=FAST, log=lambda _: None) == {"train": ["solo"], "val": []}
    assert yaml.safe_load((tmp_path / "yolo" / "data.yaml").read_text())["val"] == "images/train"


def test_rgba_renders_become_rgb_clean_images(tmp_path):
    rgba = np.zeros((4, 5, 4), np.uint8)
    rgba[..., 1], rgba[..., 3] = 200, 255
    cv2.imwrite(str(tmp_path / "a.png"), rgba)
    place_rgb_png(tmp_path / "a.png", tmp_path / "out" / "b.png")
    assert cv2.imread(str(tmp_path / "out" / "b.png"), cv2.IMREAD_UNCHANGED).shape == (4, 5, 3)
    cv2.imwrite(str(tmp_path / "c.png"), rgba[..., :3])
    place_rgb_png(tmp_path / "c.png", tmp_path / "out" / "d.png")
    assert (tmp_path / "out" / "d.png").samefile(tmp_path / "c.png")  # RGB: hard-linked


def test_every_format_gives_each_class_its_own_id(tmp_path):
    """A drone, a bird and one aircraft of each kind: COCO categories 1-7 and YOLO classes 0-6 in the class
    table's order; MOT class 8 (a distractor) and VisDrone category 0 (ignored region) for every distractor,
    none considered; the labels and localisation name each class."""
    names = ["drone", "bird", "airplane", "helicopter", "glider", "balloon", "kite"]
    assert [c.name for c in CLASSES] == names
    syn.build(tmp_path, "sky", syn.Setup(
        width=160, height=48, focal=50.0, cameras=[syn.camera_pose()] * 2, outputs=FAST,
        drones=[syn.Drone(k + 1, (0.3, 0.2, 0.2), [(-3.0 + k, 7.0, 0.1 * k)] * 2, name=f"o{k}", object_class=name)
                for k, name in enumerate(names)]))
    export_dataset(tmp_path, outputs=FAST, log=lambda _: None)
    records = labels(tmp_path, "sky")["objects"]
    assert [(o["id"], o["class"]) for o in records] == list(enumerate(names, start=1)) * 2
    assert all(o["box"] for o in records)
    coco = json.loads((tmp_path / "annotations" / "coco_instances.json").read_text())
    assert coco["categories"] == [{"id": k, "name": name, "supercategory": name} for k, name in enumerate(names, 1)]
    assert [(a["track_id"], a["category_id"]) for a in coco["annotations"]] == [(k, k) for k in range(1, 8)] * 2
    yolo = (tmp_path / "yolo" / "labels" / "train" / "sky_frame_0001.txt").read_text().splitlines()
    assert [row.split()[0] for row in yolo] == [str(k) for k in range(7)]
    mot = [row.split(",") for row in (tmp_path / "mot" / "blendgen-train" / "sky" / "gt" / "gt.txt").read_text().splitlines()]
    assert [(r[1], r[6], r[7]) for r in mot] == [("1", "1", "1"), *((str(k), "0", "8") for k in range(2, 8))] * 2
    visdrone = [row.split(",") for row in (tmp_path / "visdrone" / "sky.txt").read_text().splitlines()]
    assert [(r[1], r[6], r[7]) for r in visdrone] == [("1", "1", "11"), *((str(k), "0", "0") for k in range(2, 8))] * 2
    localisation = (tmp_path / "localisation" / "sky.csv").read_text().splitlines()
    assert [row.split(",")[4] for row in localisation] == ["class", *names, *names]
