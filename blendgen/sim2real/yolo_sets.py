"""Labelled image sets in ultralytics' YOLO layout: ``images/<split>/NAME.jpg|png`` beside
``labels/<split>/NAME.txt`` (``class cx cy w h``, normalised), class names from ``data.yaml``.

A blendgen dataset's ``yolo/`` folder is one, and so is the real development set
(``shared/real_drones_dev``). Each image belongs to a *group*, the clip or sequence it was cut from:
models are split and scored by group, never by frame, since frames of one clip share a background.
The group is the ``video`` column of a ``manifest.csv`` beside ``data.yaml`` when there is one (the
real set's, whose ``subset`` column also names the negatives: ``negative_airplane``, ...), else the
file name without its frame suffix (``<seq>_frame_0001`` -> ``<seq>``).
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from blendgen.errors import UserError

IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png")
_FRAME_SUFFIX = re.compile(r"_(frame_\d+|f\d+)$")


@dataclass(frozen=True)
class LabelledImage:
    path: Path
    group: str
    subset: str  # the manifest's ``subset`` column (e.g. ``negative_airplane``), else ""
    width: int
    height: int
    boxes: np.ndarray  # (N, 4) float64 pixel boxes x, y, w, h (top-left origin)
    classes: tuple[str, ...]  # class name of each box


@dataclass(frozen=True)
class YoloSet:
    root: Path
    names: dict[int, str]
    images: tuple[LabelledImage, ...]

    def groups(self) -> list[str]:
        return sorted({image.group for image in self.images})


def clip_folds(groups, folds: int = 2) -> list[int]:
    """The fold of each of ``groups`` (one per image or crop): the distinct groups in name order dealt
    round-robin into ``folds`` folds, so a clip never spans two folds."""
    fold_of = {g: i % folds for i, g in enumerate(sorted(set(groups)))}
    return [fold_of[g] for g in groups]


def padding_of(name: str, box_padding: float | dict[str, float]) -> float:
    """How many times the object its set's boxes of class ``name`` are: ``box_padding`` is one factor
    for every class, or one per class name ({"drone": 3.3, "bird": 6.5}; a class it does not name: 1,
    a tight box)."""
    return box_padding.get(name, 1.0) if isinstance(box_padding, dict) else box_padding


def object_extent(box, name: str, box_padding: float | dict[str, float]) -> float:
    """The object's extent in pixels: the longer side of its ``box`` (x, y, w, h) over ``padding_of``."""
    return max(box[2], box[3]) / padding_of(name, box_padding)


def parse_box_padding(text: str) -> float | dict[str, float]:
    """``3`` or ``drone=3.3,bird=6.5`` (the ``--real-box-padding`` option) as ``object_extent`` takes it."""
    try:
        if "=" in text:
            padding = {name.strip(): float(v) for name, v in (item.split("=") for item in text.split(","))}
            factors = list(padding.values())
        else:
            padding = float(text)
            factors = [padding]
        if not all(factor > 0 for factor in factors):
            raise ValueError
    except ValueError:
        raise UserError(f"--real-box-padding: expected a factor > 0 or CLASS=FACTOR,... (e.g. drone=3.3,bird=6.5), "
                        f"got {text!r}") from None
    return padding


def _names(root: Path) -> dict[int, str]:
    data = root / "data.yaml"
    if not data.is_file():
        raise UserError(f"{root}: expected a YOLO set with a data.yaml (names of the classes)")
    names = (yaml.safe_load(data.read_text()) or {}).get("names")
    if isinstance(names, list):
        names = dict(enumerate(names))
    if not isinstance(names, dict) or not names:
        raise UserError(f"{data}: names: expected the class names, got {names!r}")
    return {int(k): str(v) for k, v in names.items()}


def _manifest(root: Path) -> dict[str, dict]:
    manifest = root / "manifest.csv"
    if not manifest.is_file():
        return {}
    with manifest.open(newline="") as f:
        return {row["file"]: row for row in csv.DictReader(f) if row.get("file")}


def _image_size(path: Path) -> tuple[int, int]:
    import cv2

    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise UserError(f"{path}: expected an image that OpenCV can read")
    return image.shape[1], image.shape[0]


def _labels(path: Path, names: dict[int, str], width: int, height: int):
    boxes, classes = [], []
    if path.is_file():
        for number, line in enumerate(path.read_text().splitlines(), start=1):
            if not line.strip():
                continue
            fields = line.split()
            try:
                k, cx, cy, w, h = int(fields[0]), *map(float, fields[1:5])
            except (ValueError, IndexError):
                raise UserError(f"{path}:{number}: expected 'class cx cy w h', got {line!r}") from None
            if k not in names:
                raise UserError(f"{path}:{number}: class {k} is not in data.yaml's names {sorted(names)}")
            boxes.append(((cx - w / 2) * width, (cy - h / 2) * height, w * width, h * height))
            classes.append(names[k])
    return np.array(boxes, dtype=np.float64).reshape(-1, 4), tuple(classes)


def read_yolo_set(root, splits: tuple[str, ...] | None = None) -> YoloSet:
    """Every labelled image of the set at ``root`` (a folder with ``data.yaml``, ``images/``, ``labels/``),
    in name order; ``splits`` limits it to those ``images/<split>/`` folders. An image without a label
    file has no objects (a negative)."""
    root = Path(root)
    names = _names(root)
    manifest = _manifest(root)
    images = []
    for path in sorted((root / "images").rglob("*")):
        if path.suffix.lower() not in IMAGE_SUFFIXES:
            continue
        relative = path.relative_to(root / "images")
        if splits is not None and relative.parts[0] not in splits:
            continue
        width, height = _image_size(path)
        boxes, classes = _labels((root / "labels" / relative).with_suffix(".txt"), names, width, height)
        row = manifest.get(path.name, {})
        group = row.get("video") or _FRAME_SUFFIX.sub("", path.stem)
        images.append(LabelledImage(path, group, row.get("subset", ""), width, height, boxes, classes))
    if not images:
        raise UserError(f"{root}: expected images under {root / 'images'}, found none")
    return YoloSet(root, names, tuple(images))
