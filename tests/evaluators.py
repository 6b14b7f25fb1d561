"""The evaluators users run (pycocotools, py-motmetrics, TrackEval), called the way their users call them."""

import contextlib
import io

import motmetrics as mm
import numpy as np
import trackeval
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


def motmetrics_scores(gt_path, tracker_path=None):
    """MOTA, IDF1 and frame count of a MOTChallenge gt.txt and a tracker's rows (default: the gt itself),
    matched at IoU >= 0.5."""
    gt = mm.io.loadtxt(str(gt_path), fmt="mot15-2D")
    tracks = mm.io.loadtxt(str(tracker_path or gt_path), fmt="mot15-2D")
    accumulator = mm.utils.compare_to_groundtruth(gt, tracks, "iou", distth=0.5)
    summary = mm.metrics.create().compute(accumulator, metrics=["mota", "idf1", "num_frames"], name="s")
    return summary["mota"].iloc[0], summary["idf1"].iloc[0], summary["num_frames"].iloc[0]


def trackeval_scores(config):
    """TrackEval's MotChallenge2DBox with ``config`` (GT_FOLDER, BENCHMARK, SPLIT_TO_EVAL, TRACKERS_FOLDER):
    {tracker: {sequence or "COMBINED_SEQ": {"HOTA", "MOTA", "IDF1", "GT_Dets", "GT_IDs", "Dets"}}}
    for the class MOT scores (1, "pedestrian")."""
    quiet = {"PRINT_RESULTS": False, "PRINT_CONFIG": False, "TIME_PROGRESS": False, "OUTPUT_SUMMARY": False,
             "OUTPUT_DETAILED": False, "PLOT_CURVES": False, "LOG_ON_ERROR": None}
    with contextlib.redirect_stdout(io.StringIO()):
        dataset = trackeval.datasets.MotChallenge2DBox({**config, "PRINT_CONFIG": False})
        metrics = [trackeval.metrics.HOTA(), trackeval.metrics.CLEAR(), trackeval.metrics.Identity()]
        results, messages = trackeval.Evaluator(quiet).evaluate([dataset], metrics)
    scores = {}
    for tracker, by_sequence in results["MotChallenge2DBox"].items():
        assert messages["MotChallenge2DBox"][tracker] == "Success", messages["MotChallenge2DBox"][tracker]
        scores[tracker] = {seq: {"HOTA": float(r["HOTA"]["HOTA"].mean()), "MOTA": float(r["CLEAR"]["MOTA"]),
                                 "IDF1": float(r["Identity"]["IDF1"]), "GT_Dets": r["Count"]["GT_Dets"],
                                 "GT_IDs": r["Count"]["GT_IDs"], "Dets": r["Count"]["Dets"]}
                           for seq, by_class in by_sequence.items() for r in [by_class["pedestrian"]]}
    return scores
