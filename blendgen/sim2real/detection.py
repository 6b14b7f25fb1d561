"""Scoring a detector's boxes on a labelled image set with pycocotools (COCOeval), as the real sets are
scored: AP at IoU 0.1, 0.25 and 0.5 (the real set's boxes are loose: README of ``real_drones_dev``),
AP per object size, recall at the F1-optimal score threshold, and the confusions that matter for drone
detection: drones taken for birds, birds for drones, and drones "found" on images of aircraft alone.

An object's size is its extent in pixels: the longer side of its box divided by the set's
``box_padding`` (as ``crops``), so the size bins mean the same on tight and loose boxes: small < 16 px,
medium 16..32 px, large >= 32 px. COCOeval reads sizes from ``area``: every box, ground truth and
detection, gets the area of its extent squared. A detector that learnt tight boxes (blendgen's) is scored
on a set of loose ones in that set's convention: ``loosened`` scales its boxes about their centres by
the set's padding of their class first (a tight box inside a loose one has IoU ~0.1 with it).
"""

from __future__ import annotations

import contextlib
import io
from dataclasses import dataclass

import numpy as np
from pycocotools.coco import COCO
from pycocotools.cocoeval import COCOeval

from blendgen.sim2real.metrics import SIZE_BINS
from blendgen.sim2real.yolo_sets import YoloSet, object_extent, padding_of

IOU_THRESHOLDS = (0.1, 0.25, 0.5)
CATEGORIES = ("drone", "bird")  # scored classes; COCO ids 1, 2


@dataclass(frozen=True)
class Detection:
    image: int  # index into the set's images
    box: tuple[float, float, float, float]  # x, y, w, h pixels
    score: float
    category: str  # a name of CATEGORIES


def loosened(detections: list[Detection], box_padding: float | dict[str, float]) -> list[Detection]:
    """``detections`` with their boxes scaled about their centres by ``box_padding`` of their class."""
    out = []
    for d in detections:
        k, (x, y, w, h) = padding_of(d.category, box_padding), d.box
        out.append(Detection(d.image, (x + w * (1 - k) / 2, y + h * (1 - k) / 2, w * k, h * k), d.score, d.category))
    return out


def _category_id(name: str) -> int:
    return CATEGORIES.index(name) + 1


def _iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """IoU of every box of ``a`` (N, 4) with every box of ``b`` (M, 4), x y w h."""
    x0 = np.maximum(a[:, None, 0], b[None, :, 0])
    y0 = np.maximum(a[:, None, 1], b[None, :, 1])
    x1 = np.minimum(a[:, None, 0] + a[:, None, 2], b[None, :, 0] + b[None, :, 2])
    y1 = np.minimum(a[:, None, 1] + a[:, None, 3], b[None, :, 1] + b[None, :, 3])
    inter = np.clip(x1 - x0, 0, None) * np.clip(y1 - y0, 0, None)
    union = (a[:, 2] * a[:, 3])[:, None] + (b[:, 2] * b[:, 3])[None, :] - inter
    return inter / np.maximum(union, 1e-12)


def _coco(dataset: YoloSet, detections: list[Detection], box_padding: float | dict[str, float]):
    images = [{"id": i + 1, "width": im.width, "height": im.height, "file_name": im.path.name}
              for i, im in enumerate(dataset.images)]
    annotations = []
    for i, im in enumerate(dataset.images):
        for box, name in zip(im.boxes, im.classes):
            if name in CATEGORIES:
                extent = object_extent(box, name, box_padding)
                annotations.append({"id": len(annotations) + 1, "image_id": i + 1, "category_id": _category_id(name),
                                    "bbox": [float(v) for v in box], "area": extent ** 2, "iscrowd": 0})
    gt = COCO()
    gt.dataset = {"images": images, "annotations": annotations,
                  "categories": [{"id": _category_id(n), "name": n} for n in CATEGORIES]}
    with contextlib.redirect_stdout(io.StringIO()):
        gt.createIndex()
    results = [{"image_id": d.image + 1, "category_id": _category_id(d.category), "bbox": list(map(float, d.box)),
                "score": float(d.score), "area": object_extent(d.box, d.category, box_padding) ** 2}
               for d in detections]
    dt = COCO()
    dt.dataset = {"images": images, "categories": gt.dataset["categories"],
                  "annotations": [dict(r, id=k + 1, iscrowd=0) for k, r in enumerate(results)]}
    with contextlib.redirect_stdout(io.StringIO()):
        dt.createIndex()
    return gt, dt


def _evaluate(gt: COCO, dt: COCO, category: str, iou: float) -> COCOeval:
    evaluation = COCOeval(gt, dt, "bbox")
    evaluation.params.catIds = [_category_id(category)]
    evaluation.params.iouThrs = np.array([iou])
    evaluation.params.maxDets = [100]
    evaluation.params.areaRng = [[0, 1e10]] + [[lo ** 2, min(hi, 1e5) ** 2] for lo, hi in SIZE_BINS.values()]
    evaluation.params.areaRngLbl = ["all", *SIZE_BINS]
    with contextlib.redirect_stdout(io.StringIO()):
        evaluation.evaluate()
        evaluation.accumulate()
    return evaluation


def _ap(evaluation: COCOeval, area: int) -> float | None:
    precision = evaluation.eval["precision"][0, :, 0, area, 0]  # 101 recall points
    return float(precision.mean()) if np.all(precision > -1) else None


def _curve(evaluation: COCOeval) -> dict:
    """Precision and recall down the ranked detections (area 'all'), and the F1-optimal point."""
    scores, matched, positives = [], [], 0
    for record in evaluation.evalImgs:
        if record is None or record["aRng"] != evaluation.params.areaRng[0]:
            continue
        keep = ~np.asarray(record["dtIgnore"][0], dtype=bool)
        scores.extend(np.asarray(record["dtScores"])[keep])
        matched.extend(np.asarray(record["dtMatches"][0])[keep] > 0)
        positives += int((~np.asarray(record["gtIgnore"], dtype=bool)).sum())
    order = np.argsort(-np.asarray(scores), kind="mergesort")
    tp = np.cumsum(np.asarray(matched, dtype=float)[order])
    fp = np.cumsum(1 - np.asarray(matched, dtype=float)[order])
    recall = tp / max(positives, 1)
    precision = tp / np.maximum(tp + fp, 1e-12)
    f1 = 2 * precision * recall / np.maximum(precision + recall, 1e-12)
    best = int(np.argmax(f1)) if len(f1) else None
    return {"positives": positives, "recall": recall, "precision": precision,
            "best": None if best is None else {"f1": float(f1[best]), "recall": float(recall[best]),
                                               "precision": float(precision[best]),
                                               "threshold": float(np.asarray(scores)[order][best])}}


def _confusions(dataset: YoloSet, detections: list[Detection], thresholds: dict[str, float], iou: float) -> dict:
    """At each class's F1-optimal threshold: the share of drones found only as birds, of birds found as
    drones, and the drone detections per image of each negative subset (aircraft with no drone)."""
    kept = [d for d in detections if d.score >= thresholds.get(d.category, np.inf)]
    counts = {"drone": [0, 0], "bird": [0, 0]}  # [objects, taken for the other class only]
    negatives: dict[str, list[int]] = {}
    for i, im in enumerate(dataset.images):
        boxes = {c: np.array([d.box for d in kept if d.image == i and d.category == c]).reshape(-1, 4)
                 for c in CATEGORIES}
        for box, name in zip(im.boxes, im.classes):
            if name not in counts:
                continue
            other = CATEGORIES[1 - CATEGORIES.index(name)]
            hits = {c: bool((_iou(box[None], boxes[c]) >= iou).any()) for c in CATEGORIES}
            counts[name][0] += 1
            counts[name][1] += hits[other] and not hits[name]
        if len(im.boxes) == 0:
            negatives.setdefault(im.subset or "negative", []).append(len(boxes["drone"]))
    share = lambda n, k: k / n if n else None  # noqa: E731
    return {"drones_taken_for_birds": share(*counts["drone"]), "birds_taken_for_drones": share(*counts["bird"]),
            "drone_detections_per_negative_image": {s: float(np.mean(v)) for s, v in sorted(negatives.items())}}


def score_detections(dataset: YoloSet, detections: list[Detection], box_padding: float | dict[str, float] = 1.0,
                     iou_thresholds: tuple[float, ...] = IOU_THRESHOLDS) -> dict:
    """Every figure of the module docstring, per category and IoU threshold; ``curves`` holds the
    precision-recall curves (arrays, for plots) and is left out of the JSON by the caller."""
    gt, dt = _coco(dataset, detections, box_padding)
    figures, curves, thresholds = {}, {}, {}
    for category in CATEGORIES:
        for iou in iou_thresholds:
            evaluation = _evaluate(gt, dt, category, iou)
            curve = _curve(evaluation)
            key = f"{category}@{iou:g}"
            figures[key] = {"ap": _ap(evaluation, 0),
                            "ap_by_size": {name: _ap(evaluation, k + 1) for k, name in enumerate(SIZE_BINS)},
                            "objects": curve["positives"], "f1_optimal": curve["best"]}
            curves[key] = (curve["recall"], curve["precision"])
            if iou == min(iou_thresholds) and curve["best"] is not None:
                thresholds[category] = curve["best"]["threshold"]
    figures["confusions"] = _confusions(dataset, detections, thresholds, min(iou_thresholds))
    return {"figures": figures, "curves": curves}
