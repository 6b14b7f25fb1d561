"""The annotation exports of a rendered two-sequence dataset load unchanged in the tools users run, from
the roots docs/output.md names ("Loading the annotations"): pycocotools and torchvision, ultralytics,
TrackEval and py-motmetrics; MOTChallenge and VisDrone boxes in their own 1-based convention; drones and a
bird, each with its class in every format (TrackEval scores the drones and ignores the bird)."""

import json
import os
import shutil

import cv2
import numpy as np
import pytest
from pycocotools import mask as mask_utils
from pycocotools.coco import COCO

from blendgen.export import export_dataset
from blendgen.export.classes import BY_NAME, CLASSES
from blendgen.formats.masks import read_mask16
from conftest import blendgen, drone_ids, loader, tiny_recipe, write_recipe
from evaluators import motmetrics_scores, trackeval_scores

pytestmark = pytest.mark.render

FAST = {"flow": False, "stereo_matching": False}
TRACKEVAL = {"BENCHMARK": "blendgen", "SPLIT_TO_EVAL": "train"}  # docs/output.md


@pytest.fixture(scope="module")
def dataset(tiny_render, tmp_path_factory):
    """(root, {sequence: render folder}): the session's tiny render and a smaller mono sequence with two
    drones and a pigeon, exported together (YOLO: "pair" is train, "tiny" val)."""
    folder = tmp_path_factory.mktemp("loaders")
    pigeon = {"name": "pigeon", "model": "pigeon", "flight": {"points": [[0.5, 0.8, 1.9], [0.1, 0.8, 1.8]]}}
    recipe = tiny_recipe(name="pair", frames=3, resolution=[96, 72],
                         camera={"fov": 60, "position": [0, -2.5, 1.5], "look_at": [0, 0, 1.5]},
                         drones=tiny_recipe()["drones"][:2], birds=[pigeon], render={"samples": 1})
    blendgen("render", write_recipe(folder, recipe), "-o", folder / "pair", "--no-export")
    root = folder / "dataset"
    renders = {"pair": folder / "pair" / "renders" / "pair", "tiny": tiny_render[1]}
    for name, render_dir in renders.items():
        shutil.copytree(render_dir, root / "renders" / name)
    assert export_dataset(root, outputs=FAST, log=lambda _: None) == {"train": ["pair"], "val": ["tiny"]}
    return root, renders


def visible(root, sequence, object_class=None):
    """blendgen's canonical records of the sequence's visible drones and birds (training/objects/<seq>.json),
    or those of one ``object_class``."""
    labels = json.loads((root / "training" / "objects" / f"{sequence}.json").read_text())
    return labels, [o for o in labels["objects"] if o["box"] is not None and object_class in (None, o["class"])]


def rows(path):
    return [[float(v) for v in line.split(",")] for line in path.read_text().splitlines()]


def test_mot_and_visdrone_boxes_are_one_based_edges_of_the_rendered_mask(dataset):
    root, renders = dataset
    checked = 0
    for sequence, render_dir in renders.items():
        _, records = visible(root, sequence)
        mot = rows(root / "mot" / "blendgen-train" / sequence / "gt" / "gt.txt")
        visdrone = rows(root / "visdrone" / f"{sequence}.txt")
        assert len(mot) == len(visdrone) == len(records)
        for o, m, v in zip(sorted(records, key=lambda o: (o["frame"], o["id"])), mot, visdrone):
            ys, xs = np.nonzero(drone_ids(render_dir, o["frame"]) == o["id"])  # the Object Index pass
            first_column, first_row = xs.min() + 1, ys.min() + 1  # MOT's top-left pixel is (1, 1)
            expected = [first_column, first_row, xs.max() - xs.min() + 1, ys.max() - ys.min() + 1]
            assert m[:6] == v[:6] == [o["frame"], o["id"], *expected]
            assert m[6:8] == ([1, 1] if o["class"] == "drone" else [0, 8])  # birds: distractors, not considered
            assert m[8] == pytest.approx(1 - o["occlusion"], abs=1e-6)
            assert v[6:8] == ([1, 11] if o["class"] == "drone" else [0, 0])  # birds: ignored regions
            checked += 1
    assert checked >= 10 and len(visible(root, "pair", "bird")[1]) == 3


def test_coco_images_resolve_under_the_dataset_root_and_masks_decode_to_the_instance_masks(dataset):
    root, renders = dataset
    coco = COCO(str(root / "annotations" / "coco_instances.json"))
    assert len(coco.getImgIds()) == 3 + 4
    for image in coco.loadImgs(coco.getImgIds()):
        assert cv2.imread(str(root / image["file_name"])).shape == (image["height"], image["width"], 3)
        ids = read_mask16(root / "training" / "instance_masks" / image["sequence"] / os.path.basename(
            image["file_name"]))
        annotations = coco.loadAnns(coco.getAnnIds(imgIds=[image["id"]]))
        assert sorted(a["track_id"] for a in annotations) == sorted(set(np.unique(ids)) - {0})
        for a in annotations:
            np.testing.assert_array_equal(coco.annToMask(a), ids == a["track_id"])
            np.testing.assert_array_equal(mask_utils.decode(a["segmentation"]), ids == a["track_id"])
    assert len(coco.getAnnIds()) == sum(len(visible(root, s)[1]) for s in renders)
    assert [c["name"] for c in coco.loadCats(coco.getCatIds())] == [c.name for c in CLASSES]
    for name in ("drone", "bird"):
        assert len(coco.getAnnIds(catIds=[BY_NAME[name].coco])) == sum(len(visible(root, s, name)[1]) for s in renders)


def test_torchvision_coco_detection_reads_the_same_root(dataset):
    datasets = loader("torchvision.datasets")
    root, _ = dataset
    coco = datasets.CocoDetection(root=str(root), annFile=str(root / "annotations" / "coco_instances.json"))
    image, targets = coco[len(coco) - 1]
    assert image.size == (160, 120) and targets and all(t["image_id"] == coco.ids[-1] for t in targets)


@pytest.fixture
def ultralytics_offline(monkeypatch, tmp_path):
    """ultralytics' data utilities with their settings in a temporary folder and no network: YOLO_OFFLINE
    skips the connectivity probe; check_font, the download of a plotting font at the end of
    check_det_dataset (no part of the dataset check), returns None as it does when the download fails."""
    monkeypatch.setenv("YOLO_OFFLINE", "1")
    monkeypatch.setenv("YOLO_CONFIG_DIR", str(tmp_path / "config"))
    utils = loader("ultralytics.data.utils")
    monkeypatch.setattr(utils, "check_font", lambda font: None)
    return utils


def test_ultralytics_loads_a_moved_or_copied_dataset(dataset, ultralytics_offline, tmp_path, monkeypatch):
    from ultralytics.cfg import get_cfg
    from ultralytics.data.build import build_yolo_dataset
    from ultralytics.utils import DEFAULT_CFG

    root, _ = dataset
    original = tmp_path / "original"
    shutil.copytree(root, original, ignore=lambda folder, _: ["renders"] if folder == str(root) else [])
    moved = tmp_path / "elsewhere" / "moved"
    moved.parent.mkdir()
    original.rename(moved)
    copied = tmp_path / "copied"
    shutil.copytree(moved, copied)
    monkeypatch.chdir(moved.parent)
    cases = {"moved/yolo/data.yaml": moved / "yolo",  # relative to the working directory
             str(copied / "yolo" / "data.yaml"): copied / "yolo"}  # the copy, its source still there
    for yaml_path, yolo in cases.items():
        data = ultralytics_offline.check_det_dataset(yaml_path)
        assert data["train"] == str(yolo / "images" / "train") and data["val"] == str(yolo / "images" / "val")
        assert data["names"] == {c.yolo: c.name for c in CLASSES} and data["nc"] == len(CLASSES)
    cfg = get_cfg(DEFAULT_CFG, {"imgsz": 160})
    for split, sequence in (("train", "pair"), ("val", "tiny")):
        built = build_yolo_dataset(cfg, data[split], batch=2, data=data, mode=split)
        found, missing, empty, corrupt, total = ultralytics_offline.load_dataset_cache_file(
            copied / "yolo" / "labels" / f"{split}.cache")["results"]
        labels, records = visible(root, sequence)
        assert corrupt == missing == 0 and found == total == len(built.labels) == labels["frame_count"]
        w, h = labels["width"], labels["height"]
        for label in built.labels:
            frame = int(label["im_file"].rsplit("_", 1)[1][:4])
            assert label["im_file"] == str(copied / "yolo" / "images" / split / f"{sequence}_frame_{frame:04d}.png")
            assert label["shape"] == (h, w)
            boxes = [[(x + bw / 2) / w, (y + bh / 2) / h, bw / w, bh / h]
                     for o in records if o["frame"] == frame for x, y, bw, bh in [o["box"]]]
            np.testing.assert_allclose(label["bboxes"].reshape(-1, 4), np.reshape(boxes, (-1, 4)), atol=1e-6)
        classes = np.concatenate([label["cls"].ravel() for label in built.labels])
        for name in ("drone", "bird"):
            assert (classes == BY_NAME[name].yolo).sum() == len(visible(root, sequence, name)[1])
        assert len(classes) == len(records)
    item = built[0]  # val: letterboxed image and its boxes
    assert item["img"].shape[0] == 3 and len(item["bboxes"]) == len(built.labels[0]["bboxes"])


def result_rows(gt_path, edit=None):
    """The gt rows (drones and birds) as a tracker's MOTChallenge result rows (frame,id,left,top,w,h,conf,
    -1,-1,-1), each passed through ``edit(index, values)`` (None drops the row)."""
    out = []
    for index, values in enumerate(rows(gt_path)):
        values = edit(index, values) if edit else values
        if values is not None:
            out.append(",".join(f"{v:g}" for v in values[:6]) + ",1,-1,-1,-1\n")
    return "".join(out)


def test_trackeval_and_motmetrics_score_the_mot_folder_as_documented(dataset, tmp_path):
    root, renders = dataset
    sequences = (root / "mot" / "seqmaps" / "blendgen-train.txt").read_text().split()
    assert sequences == ["name", *sorted(renders)]
    gt = {s: root / "mot" / "blendgen-train" / s / "gt" / "gt.txt" for s in renders}
    trackers = {
        "perfect": lambda i, v: v,
        "shifted": lambda i, v: [v[0], v[1], v[2] + 3, *v[3:]] if i == 0 else v,  # one box 3 px right
        "missing": lambda i, v: None if i == 0 else v,  # one box left out
        "no_birds": lambda i, v: None if v[7] == BY_NAME["bird"].mot else v,  # the drones alone
    }
    for name, edit in trackers.items():
        for sequence, path in gt.items():
            target = tmp_path / "trackers" / "blendgen-train" / name / "data" / f"{sequence}.txt"
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(result_rows(path, edit if sequence == "tiny" or name == "no_birds" else None))
    scores = trackeval_scores({**TRACKEVAL, "GT_FOLDER": str(root / "mot"),
                               "TRACKERS_FOLDER": str(tmp_path / "trackers")})
    counts = {s: visible(root, s, "drone")[1] for s in renders}
    for sequence in renders:
        for tracker in ("perfect", "no_birds"):  # boxes on the bird neither count nor cost
            perfect = scores[tracker][sequence]
            assert perfect["HOTA"] == perfect["MOTA"] == perfect["IDF1"] == 1.0
            assert perfect["GT_Dets"] == perfect["Dets"] == len(counts[sequence])
            assert perfect["GT_IDs"] == len({o["id"] for o in counts[sequence]})
    assert len(result_rows(gt["pair"]).splitlines()) == len(counts["pair"]) + 3  # the perfect one has the bird's
    assert scores["perfect"]["COMBINED_SEQ"]["GT_Dets"] == sum(map(len, counts.values()))
    tiny = len(counts["tiny"])
    assert scores["shifted"]["tiny"]["HOTA"] < 1 and scores["shifted"]["pair"]["HOTA"] == 1
    assert scores["missing"]["tiny"]["MOTA"] == pytest.approx(1 - 1 / tiny)
    for name in ("perfect", "shifted", "missing"):  # py-motmetrics reads the same files and agrees
        tracked = tmp_path / "trackers" / "blendgen-train" / name / "data" / "tiny.txt"
        mota, idf1, frames = motmetrics_scores(gt["tiny"], tracked)
        assert mota == pytest.approx(scores[name]["tiny"]["MOTA"]) and frames == 4
        assert idf1 == pytest.approx(scores[name]["tiny"]["IDF1"])
