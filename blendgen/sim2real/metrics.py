"""Figures of the crop proxy: accuracy, per-class recall, ROC AUC, confusion matrix, and how far chance
moves them.

ROC AUC is the Mann-Whitney statistic of the drone probability: the chance that a drone crop scores
higher than a crop of the other class (ties count a half), computed from average ranks (SciPy).

Intervals come from a clip bootstrap: the real set's clips are drawn with replacement, each with all its
crops (crops of one clip share a background and an airframe, so they are not independent draws), and
the headline figures are computed on every resample; the interval is the central 95 % of them. Two
models scored on the same crops are compared on the same resamples (a paired bootstrap): the interval
of their difference says whether one beats the other beyond what the choice of clips explains.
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


INTERVAL_FIGURES = ("accuracy", "drone_recall", "auc_drone_vs_background", "auc_drone_vs_bird")


def _share(numerator, denominator):
    return float(numerator / denominator) if denominator else None


def _headline(probabilities: np.ndarray, labels: np.ndarray) -> dict:
    """The INTERVAL_FIGURES of a set of crops."""
    predicted, drone_score, drones = probabilities.argmax(axis=1), probabilities[:, DRONE], labels == DRONE
    return {"accuracy": _share((predicted == labels).sum(), len(labels)),
            "drone_recall": _share((predicted[drones] == DRONE).sum(), drones.sum()),
            "auc_drone_vs_background": roc_auc(drone_score[drones], drone_score[labels == BACKGROUND]),
            "auc_drone_vs_bird": roc_auc(drone_score[drones], drone_score[labels == BIRD])}


def classification_scores(probabilities: np.ndarray, labels: np.ndarray, object_px: np.ndarray) -> dict:
    """Figures for class ``probabilities`` (N, 3) of crops with true ``labels`` and object extents."""
    predicted = probabilities.argmax(axis=1)
    headline = _headline(probabilities, labels)
    confusion = np.zeros((len(LABELS), len(LABELS)), dtype=int)
    np.add.at(confusion, (labels, predicted), 1)
    drones = labels == DRONE
    by_size = {}
    for name, (lo, hi) in SIZE_BINS.items():
        inside = drones & (object_px >= lo) & (object_px < hi)
        by_size[name] = {"crops": int(inside.sum()), "recall": _share((predicted[inside] == DRONE).sum(), inside.sum())}
    return {
        "crops": {name: int((labels == k).sum()) for k, name in enumerate(LABELS)},
        "accuracy": headline["accuracy"],
        "recall": {name: _share(confusion[k, k], confusion[k].sum()) for k, name in enumerate(LABELS)},
        "auc_drone_vs_background": headline["auc_drone_vs_background"],
        "auc_drone_vs_bird": headline["auc_drone_vs_bird"],
        "drones_called_birds": _share(confusion[DRONE, BIRD], confusion[DRONE].sum()),
        "drone_recall_by_size": by_size,
        "confusion": {"rows": "true", "columns": "predicted", "labels": list(LABELS), "counts": confusion.tolist()},
    }


def _clip_resamples(groups: np.ndarray, rounds: int, seed: int):
    """Crop indices of ``rounds`` resamples, each of as many clips as the set has, drawn with replacement."""
    clips = sorted(set(groups.tolist()))
    members = [np.flatnonzero(groups == clip) for clip in clips]
    rng = np.random.default_rng(seed)
    for _ in range(rounds):
        yield np.concatenate([members[k] for k in rng.integers(len(clips), size=len(clips))])


def _central(values: list, level: float) -> list[float] | None:
    values = [v for v in values if v is not None]
    if not values:
        return None
    tail = (1 - level) / 2 * 100
    return [float(v) for v in np.percentile(values, [tail, 100 - tail])]


def bootstrap_intervals(probabilities: np.ndarray, labels: np.ndarray, groups: np.ndarray,
                        versus: np.ndarray | None = None, rounds: int = 1000, level: float = 0.95,
                        seed: int = 0) -> dict:
    """``{figure: [low, high]}`` of INTERVAL_FIGURES over clip-bootstrap resamples (module docstring);
    with ``versus`` (another model's probabilities of the same crops) also ``"difference"``: per figure
    this model's minus that one's, ``{"value", "interval"}`` on the same resamples. A figure a resample
    cannot have (no drone drawn) is left out of that resample."""
    samples = {figure: [] for figure in INTERVAL_FIGURES}
    differences = {figure: [] for figure in INTERVAL_FIGURES}
    for keep in _clip_resamples(groups, rounds, seed):
        mine = _headline(probabilities[keep], labels[keep])
        theirs = _headline(versus[keep], labels[keep]) if versus is not None else {}
        for figure in INTERVAL_FIGURES:
            samples[figure].append(mine[figure])
            if versus is not None and None not in (mine[figure], theirs[figure]):
                differences[figure].append(mine[figure] - theirs[figure])
    out = {figure: _central(samples[figure], level) for figure in INTERVAL_FIGURES}
    if versus is not None:
        mine, theirs = _headline(probabilities, labels), _headline(versus, labels)
        out["difference"] = {figure: {"value": None if None in (mine[figure], theirs[figure]) else
                                      mine[figure] - theirs[figure],
                                      "interval": _central(differences[figure], level)}
                             for figure in INTERVAL_FIGURES}
    return out
