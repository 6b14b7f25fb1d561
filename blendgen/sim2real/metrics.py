"""Figures of the crop proxy: accuracy, per-class recall, ROC AUC, confusion matrix.

ROC AUC is the Mann-Whitney statistic of the drone probability: the chance that a drone crop scores
higher than a crop of the other class (ties count a half), computed from average ranks (SciPy).
"""

from __future__ import annotations

import numpy as np
from scipy.stats import rankdata

from blendgen.sim2real.crops import BACKGROUND, BIRD, DRONE, LABELS

# object extents (px) of the size bins drone recall is split into, as the detector's AP per size
SIZE_BINS = {"small": (0, 16), "medium": (16, 32), "large": (32, float("inf"))}


def roc_auc(positive: np.ndarray, negative: np.ndarray) -> float | None:
    """P(score of a positive > score of a negative), ties a half; None without both."""
    if len(positive) == 0 or len(negative) == 0:
        return None
    ranks = rankdata(np.concatenate([positive, negative]))
    n1, n0 = len(positive), len(negative)
    return float((ranks[:n1].sum() - n1 * (n1 + 1) / 2) / (n1 * n0))


def _share(numerator, denominator):
    return float(numerator / denominator) if denominator else None


def classification_scores(probabilities: np.ndarray, labels: np.ndarray, object_px: np.ndarray) -> dict:
    """Figures for class ``probabilities`` (N, 3) of crops with true ``labels`` and object extents."""
    predicted = probabilities.argmax(axis=1)
    drone_score = probabilities[:, DRONE]
    confusion = np.zeros((len(LABELS), len(LABELS)), dtype=int)
    np.add.at(confusion, (labels, predicted), 1)
    drones = labels == DRONE
    by_size = {}
    for name, (lo, hi) in SIZE_BINS.items():
        inside = drones & (object_px >= lo) & (object_px < hi)
        by_size[name] = {"crops": int(inside.sum()), "recall": _share((predicted[inside] == DRONE).sum(), inside.sum())}
    return {
        "crops": {name: int((labels == k).sum()) for k, name in enumerate(LABELS)},
        "accuracy": _share((predicted == labels).sum(), len(labels)),
        "recall": {name: _share(confusion[k, k], confusion[k].sum()) for k, name in enumerate(LABELS)},
        "auc_drone_vs_background": roc_auc(drone_score[drones], drone_score[labels == BACKGROUND]),
        "auc_drone_vs_bird": roc_auc(drone_score[drones], drone_score[labels == BIRD]),
        "drones_called_birds": _share(confusion[DRONE, BIRD], confusion[DRONE].sum()),
        "drone_recall_by_size": by_size,
        "confusion": {"rows": "true", "columns": "predicted", "labels": list(LABELS), "counts": confusion.tolist()},
    }
