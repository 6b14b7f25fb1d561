"""The sim-to-real scoring code (blendgen/sim2real) against hand-computed cases: COCO AP at each IoU,
F1-optimal recall, confusions, ROC AUC, clip-bootstrap intervals, crops, and the crop proxy on separable
toy data."""

import dataclasses

import cv2
import numpy as np
import pytest
import yaml

from blendgen.errors import UserError
from blendgen.sim2real.crops import BACKGROUND, BIRD, DRONE, cut_crops
from blendgen.sim2real.detection import Detection, loosened, score_detections
from blendgen.sim2real.metrics import bootstrap_intervals, classification_scores, roc_auc
from blendgen.sim2real.yolo_sets import object_extent, parse_box_padding, read_yolo_set
from conftest import loader


def write_set(root, frames, size=(96, 64), names=("drone", "bird"), manifest=None, background=200):
    """A YOLO set of flat images with dark squares where ``frames[name]`` = [(class, x, y, w, h), ...] puts them."""
    (root / "images" / "test").mkdir(parents=True)
    (root / "labels" / "test").mkdir(parents=True)
    (root / "data.yaml").write_text(yaml.safe_dump({"names": dict(enumerate(names))}))
    width, height = size
    for name, objects in frames.items():
        image = np.full((height, width, 3), background, np.uint8)
        lines = []
        for k, x, y, w, h in objects:
            image[int(y):int(y + h), int(x):int(x + w)] = 30 if k == 0 else 120
            lines.append(f"{k} {(x + w / 2) / width} {(y + h / 2) / height} {w / width} {h / height}\n")
        cv2.imwrite(str(root / "images" / "test" / f"{name}.png"), image)
        (root / "labels" / "test" / f"{name}.txt").write_text("".join(lines))
    if manifest:
        (root / "manifest.csv").write_text("file,video,subset\n" + "".join(f"{f},{v},{s}\n" for f, v, s in manifest))
    return read_yolo_set(root)


@pytest.fixture
def boxes_set(tmp_path):
    """Drones of extents 10, 20 and 40 px (one per size bin) and a bird, on three frames."""
    return write_set(tmp_path, {
        "clip_frame_0001": [(0, 5, 5, 10, 8), (1, 60, 30, 12, 12)],
        "clip_frame_0002": [(0, 30, 10, 20, 14)],
        "other_frame_0001": [(0, 20, 10, 40, 30)],
    }, size=(128, 64))


def perfect(dataset, score=0.9):
    return [Detection(i, tuple(box), score, name) for i, im in enumerate(dataset.images)
            for box, name in zip(im.boxes, im.classes)]


def test_a_perfect_detector_scores_ap_1_at_every_iou_and_size(boxes_set):
    figures = score_detections(boxes_set, perfect(boxes_set))["figures"]
    for iou in (0.1, 0.25, 0.5):
        assert figures[f"drone@{iou:g}"]["ap"] == pytest.approx(1.0)
        assert figures[f"bird@{iou:g}"]["ap"] == pytest.approx(1.0)
        assert figures[f"drone@{iou:g}"]["ap_by_size"] == pytest.approx({"small": 1.0, "medium": 1.0, "large": 1.0})
        assert figures[f"drone@{iou:g}"]["f1_optimal"]["recall"] == 1.0
    assert figures["drone@0.1"]["objects"] == 3
    assert figures["confusions"]["drones_taken_for_birds"] == 0


def test_a_box_shifted_by_half_its_size_scores_0_at_iou_half_and_1_at_a_tenth(boxes_set):
    # shifted right by half its width: IoU = (w/2 h) / (3/2 w h) = 1/3
    shifted = [Detection(d.image, (d.box[0] + d.box[2] / 2, *d.box[1:]), d.score, d.category) for d in perfect(boxes_set)]
    figures = score_detections(boxes_set, shifted)["figures"]
    assert figures["drone@0.5"]["ap"] == 0
    assert figures["drone@0.25"]["ap"] == pytest.approx(1.0)
    assert figures["drone@0.1"]["ap"] == pytest.approx(1.0)


def test_ap_recall_and_confusions_of_a_mixed_detector(boxes_set):
    detections = perfect(boxes_set)
    # the 40 px drone is boxed as a bird only; a false drone in empty sky scores above the true ones
    detections = [d if d.image != 2 else Detection(2, d.box, 0.9, "bird") for d in detections]
    detections.append(Detection(0, (100, 40, 10, 10), 0.95, "drone"))
    figures = score_detections(boxes_set, detections)["figures"]
    drone = figures["drone@0.1"]
    # ranked: FP (0.95), TP, TP: precision at recall 1/3, 2/3 is 1/2, 2/3 -> COCO's interpolated AP
    recall_points = np.linspace(0, 1, 101)
    precision = np.where(recall_points <= 2 / 3, 2 / 3, 0.0)
    assert drone["ap"] == pytest.approx(precision.mean())
    assert drone["f1_optimal"]["recall"] == pytest.approx(2 / 3)
    assert drone["ap_by_size"]["large"] == 0
    assert figures["confusions"]["drones_taken_for_birds"] == pytest.approx(1 / 3)


def test_loose_boxes_are_binned_by_the_object_they_hold(boxes_set):
    # with box_padding 3 every drone is under 16 px: they all fall in "small"
    figures = score_detections(boxes_set, perfect(boxes_set), box_padding=3)["figures"]
    assert figures["drone@0.1"]["ap_by_size"] == {"small": pytest.approx(1.0), "medium": None, "large": None}


def test_tight_detections_are_loosened_to_the_loose_set_convention(tmp_path):
    # the real set's median drone: a 33 x 26 box around a 10 x 6 drone (its README); a tight, centred
    # detection has IoU 60 / 858 = 0.07 with it, loosened by 3.3 it is 33 x 19.8 inside it: IoU 0.76
    dataset = write_set(tmp_path, {"clip_frame_0001": [(0, 40, 20, 33, 26)]}, size=(128, 64))
    tight = [Detection(0, (51.5, 30, 10, 6), 0.9, "drone")]
    assert score_detections(dataset, tight, box_padding={"drone": 3.3})["figures"]["drone@0.1"]["ap"] == 0
    figures = score_detections(dataset, loosened(tight, {"drone": 3.3}), box_padding={"drone": 3.3})["figures"]
    assert figures["drone@0.5"]["ap"] == pytest.approx(1.0)
    assert figures["drone@0.5"]["ap_by_size"] == {"small": pytest.approx(1.0), "medium": None, "large": None}
    assert loosened(tight, {"bird": 6.5}) == tight  # a class the padding does not name keeps its box


def test_drone_detections_on_aircraft_negatives_are_counted_per_subset(tmp_path):
    dataset = write_set(tmp_path, {"plane_f0001": [], "heli_f0001": [], "drone_f0001": [(0, 10, 10, 8, 8)]},
                        manifest=[("plane_f0001.png", "plane", "negative_airplane"),
                                  ("heli_f0001.png", "heli", "negative_helicopter"),
                                  ("drone_f0001.png", "drone", "drone")])
    index = {im.path.stem: i for i, im in enumerate(dataset.images)}
    detections = [Detection(index["drone_f0001"], (10, 10, 8, 8), 0.9, "drone"),
                  Detection(index["plane_f0001"], (50, 20, 9, 9), 0.95, "drone"),
                  Detection(index["plane_f0001"], (70, 20, 9, 9), 0.1, "drone")]  # below the F1 threshold
    confusions = score_detections(dataset, detections)["figures"]["confusions"]
    assert confusions["drone_detections_per_negative_image"] == {"negative_airplane": 1.0, "negative_helicopter": 0.0}
    assert [im.group for im in dataset.images] == ["drone", "heli", "plane"]


def test_roc_auc_by_hand():
    assert roc_auc(np.array([0.8, 0.9]), np.array([0.1, 0.2, 0.3])) == 1.0
    assert roc_auc(np.array([0.1]), np.array([0.9])) == 0.0
    assert roc_auc(np.array([0.5, 0.9]), np.array([0.5, 0.1])) == pytest.approx(0.875)  # one tie of four pairs
    assert roc_auc(np.array([]), np.array([0.2])) is None


def test_classification_scores_by_hand():
    labels = np.array([DRONE, DRONE, DRONE, BIRD, BACKGROUND, BACKGROUND])
    predicted = np.array([DRONE, BIRD, DRONE, BIRD, BACKGROUND, DRONE])
    probabilities = np.eye(3)[predicted] * 0.8 + 0.2 / 3
    scores = classification_scores(probabilities, labels, np.array([10, 20, 40, 5, 0, 0.0]))
    assert scores["accuracy"] == pytest.approx(4 / 6)
    assert scores["recall"] == pytest.approx({"drone": 2 / 3, "bird": 1.0, "background": 0.5})
    assert scores["drones_called_birds"] == pytest.approx(1 / 3)
    assert scores["confusion"]["counts"] == [[2, 1, 0], [0, 1, 0], [1, 0, 1]]
    assert [scores["drone_recall_by_size"][k]["recall"] for k in ("small", "medium", "large")] == [1.0, 0.0, 1.0]


def test_clip_bootstrap_intervals_by_hand():
    labels = np.array([DRONE, BACKGROUND, DRONE, BACKGROUND])
    perfect = np.eye(3)[labels]
    # clip a right, clip b wrong: a resample of two clips is aa, ab or ba, bb (accuracy 1, 0.5, 0.5, 0)
    half = np.eye(3)[[DRONE, BACKGROUND, BIRD, DRONE]]
    groups = np.array(["a", "a", "b", "b"])
    one_clip = bootstrap_intervals(half, labels, np.array(["a"] * 4))
    assert one_clip["accuracy"] == [0.5, 0.5]  # every resample is the whole set
    assert one_clip["drone_recall"] == [0.5, 0.5]
    mixed = bootstrap_intervals(half, labels, groups, versus=perfect)
    assert mixed["accuracy"] == [0.0, 1.0]  # aa and bb each come a quarter of the time
    assert mixed["difference"]["accuracy"]["value"] == -0.5
    assert mixed["difference"]["accuracy"]["interval"] == [-1.0, 0.0]
    same = bootstrap_intervals(perfect, labels, groups, versus=perfect)
    assert all(same[figure] == [1.0, 1.0] for figure in ("accuracy", "drone_recall", "auc_drone_vs_background"))
    assert same["auc_drone_vs_bird"] is None  # no bird in the set
    assert same["difference"]["accuracy"] == {"value": 0.0, "interval": [0.0, 0.0]}
    assert bootstrap_intervals(half, labels, groups, seed=3) == bootstrap_intervals(half, labels, groups, seed=3)


def test_crops_are_centred_on_their_objects_and_backgrounds_touch_no_box(tmp_path):
    dataset = write_set(tmp_path, {"a_frame_0001": [(0, 40, 20, 8, 8), (1, 10, 40, 6, 6)],
                                   "a_frame_0002": []}, size=(96, 64))
    crops = cut_crops(dataset, context=3, min_side=12, size=24, seed=3)
    assert list(crops.labels) == [DRONE, BIRD, BACKGROUND, BACKGROUND, BACKGROUND]
    drone = crops.images[0].astype(float).mean(axis=2)
    # an 8 px square in a 24 px window scaled to 24 px: dark in the middle third, bright outside it
    assert drone[10:14, 10:14].max() < 60 and drone[:6].min() > 150 and drone[-6:].min() > 150
    assert all(c.astype(float).mean() > 195 for c in crops.images[2:])  # flat background, no object
    assert list(crops.object_px) == [8, 6, 0, 0, 0]
    again = cut_crops(dataset, context=3, min_side=12, size=24, seed=3)
    assert np.array_equal(crops.images, again.images)


def test_per_class_box_padding_gives_each_class_its_own_object_extent(tmp_path):
    # a loose set: the drone's 24 px box holds an 8 px drone (3x), the bird's 24 px box a 4 px bird (6x)
    dataset = write_set(tmp_path, {"a_frame_0001": [(0, 10, 10, 24, 24), (1, 50, 30, 24, 24)]}, size=(96, 64))
    padding = parse_box_padding("drone=3,bird=6")
    assert padding == {"drone": 3.0, "bird": 6.0} and parse_box_padding("2.5") == 2.5
    crops = cut_crops(dataset, box_padding=padding, context=3, min_side=4, size=24, seed=0)
    assert list(crops.object_px[:2]) == [8, 4]
    assert object_extent((0, 0, 24, 12), "airplane", padding) == 24  # a class it does not name: tight
    figures = score_detections(dataset, perfect(dataset), box_padding=padding)["figures"]
    assert figures["bird@0.1"]["ap_by_size"]["small"] == pytest.approx(1.0)
    for bad in ("0", "drone=x", "drone=3,bird=-1", "three"):
        with pytest.raises(UserError, match="--real-box-padding: expected a factor > 0"):
            parse_box_padding(bad)


def test_yolo_sets_name_the_file_and_line_of_a_bad_label(tmp_path):
    write_set(tmp_path, {"x_frame_0001": [(0, 1, 1, 4, 4)]})
    (tmp_path / "labels" / "test" / "x_frame_0001.txt").write_text("0 0.5 0.5 0.1\n")
    with pytest.raises(UserError, match=r"x_frame_0001.txt:1: expected 'class cx cy w h'"):
        read_yolo_set(tmp_path)
    (tmp_path / "labels" / "test" / "x_frame_0001.txt").write_text("7 0.5 0.5 0.1 0.1\n")
    with pytest.raises(UserError, match=r"class 7 is not in data.yaml's names"):
        read_yolo_set(tmp_path)


def test_the_crop_proxy_separates_separable_toy_data_perfectly(tmp_path):
    loader("torch")
    from blendgen.sim2real.proxy import TrainingSettings, predict, train

    frames = {}
    rng = np.random.default_rng(0)
    for k in range(24):  # drones: dark squares; birds: mid-grey squares; both on bright sky
        frames[f"s{k % 4}_frame_{k:04d}"] = [(int(rng.integers(0, 2)), float(rng.integers(4, 70)),
                                               float(rng.integers(4, 40)), 10.0, 10.0)]
    dataset = write_set(tmp_path, frames)
    crops = cut_crops(dataset, size=24, seed=0)
    model = train(crops, seed=0, settings=TrainingSettings(epochs=15, augment=False))
    scores = classification_scores(predict(model, crops), crops.labels, crops.object_px)
    assert scores["auc_drone_vs_background"] == 1.0
    assert scores["auc_drone_vs_bird"] == 1.0


def test_detector_tiles_hold_their_objects_at_native_scale(tmp_path):
    from blendgen.sim2real.yolo_detector import write_tiles

    dataset = write_set(tmp_path / "set", {"a_frame_0001": [(0, 40, 20, 8, 8), (1, 80, 50, 10, 10)],
                                           "a_frame_0002": []}, size=(96, 64))
    tiles = read_yolo_set(write_tiles(dataset, tmp_path / "tiles", 32, seed=1).parent, splits=("train",))
    assert len(tiles.images) == 2 + 1 + 1  # a tile per object and a random one per image
    assert {(im.width, im.height) for im in tiles.images} == {(32, 32)}
    found = sorted((name, round(w), round(h)) for im in tiles.images for (_, _, w, h), name in zip(im.boxes, im.classes))
    assert ("drone", 8, 8) in found and ("bird", 10, 10) in found
    for im in tiles.images:
        pixels = cv2.imread(str(im.path))
        for x, y, w, h in im.boxes.round().astype(int):
            assert pixels[y:y + h, x:x + w].max() < 130  # the dark square, at its own size


def test_detector_tiles_of_frames_with_the_same_file_name_are_all_kept(tmp_path):
    # final-pass frames are training/final/<seq>/frame_0001.png in every sequence
    from blendgen.sim2real.yolo_detector import write_tiles

    dataset = write_set(tmp_path / "set", {"a_frame_0001": [(0, 4, 4, 8, 8)], "b_frame_0001": [(1, 8, 8, 6, 6)]},
                        size=(32, 32))
    for image in dataset.images:
        (tmp_path / image.group).mkdir()
        image.path.rename(tmp_path / image.group / "frame_0001.png")
    same_names = dataclasses.replace(dataset, images=tuple(
        dataclasses.replace(im, path=tmp_path / im.group / "frame_0001.png") for im in dataset.images))
    tiles = read_yolo_set(write_tiles(same_names, tmp_path / "tiles", 32, seed=1).parent, splits=("train",))
    assert sorted(name for im in tiles.images for name in im.classes) == ["bird", "drone"]
