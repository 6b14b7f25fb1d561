"""Ground truth scored against itself with the evaluators users run (pycocotools, motmetrics)."""

import contextlib
import io

import motmetrics as mm
import numpy as np
from pycocotools.coco import COCO
from pycocotools.cocoeval import COCOeval

if not hasattr(np, "asfarray"):  # NumPy 2 removed it; motmetrics 1.4.0, the latest release, still calls it
    np.asfarray = lambda a, dtype=np.float64: np.asarray(a, dtype=dtype)  # the fix motmetrics made upstream


def coco_self_ap(path, iou_type):
    """(COCO, AP@[.5:.95]) of the COCO file's annotations taken as detections with score 1."""
    with contextlib.redirect_stdout(io.StringIO()):
        gt = COCO(str(path))
        detections = gt.loadRes([{**a, "score": 1.0} for a in gt.loadAnns(gt.getAnnIds())])
        evaluation = COCOeval(gt, detections, iou_type)
        evaluation.evaluate()
        evaluation.accumulate()
        evaluation.summarize()
    return gt, evaluation.stats[0]


def mot_self_scores(gt_path):
    """MOTA, IDF1 and frame count of a MOTChallenge gt.txt tracked perfectly by itself."""
    gt = mm.io.loadtxt(str(gt_path), fmt="mot15-2D")
    tracks = mm.io.loadtxt(str(gt_path), fmt="mot15-2D")
    accumulator = mm.utils.compare_to_groundtruth(gt, tracks, "iou", distth=0.5)
    summary = mm.metrics.create().compute(accumulator, metrics=["mota", "idf1", "num_frames"], name="s")
    return summary["mota"].iloc[0], summary["idf1"].iloc[0], summary["num_frames"].iloc[0]
