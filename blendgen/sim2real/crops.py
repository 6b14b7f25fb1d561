"""Square crops of drones, birds and background from a labelled image set, for the crop classifier.

A crop is centred on its box and spans ``context`` times the object's extent, the object's extent
being the box's longer side divided by the set's ``box_padding`` (yolo_sets.object_extent: 1 for
blendgen's tight boxes; the real development set's drone boxes are about 3.3 times the drone, its bird
boxes 6.5 times the bird, README of ``real_drones_dev``), at least
``min_side`` pixels; it is resized to ``size`` pixels (pixels outside the image repeat the border).
So a drone or a bird fills about the same share of its crop whichever set it comes from. Each image also gives
``max(1, objects)`` background crops: sides drawn from the set's object crop sides, placed at random
where they touch no box of any class, from a generator seeded by ``seed`` and the image's index.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from blendgen.sim2real.yolo_sets import YoloSet, object_extent

LABELS = ("drone", "bird", "background")
DRONE, BIRD, BACKGROUND = range(3)


@dataclass(frozen=True)
class Crops:
    images: np.ndarray  # (N, size, size, 3) uint8 RGB
    labels: np.ndarray  # (N,) int: DRONE, BIRD, BACKGROUND
    groups: np.ndarray  # (N,) str: the clip or sequence each crop comes from
    object_px: np.ndarray  # (N,) float: the object's extent in pixels (0 for background)

    def __len__(self) -> int:
        return len(self.labels)

    def take(self, keep: np.ndarray) -> "Crops":
        return Crops(self.images[keep], self.labels[keep], self.groups[keep], self.object_px[keep])


def _cut(image: np.ndarray, cx: float, cy: float, side: float, size: int) -> np.ndarray:
    """The square of ``side`` pixels (rounded) centred on (cx, cy), resized to size x size."""
    n = max(2, int(round(side)))
    x0, y0 = int(round(cx - n / 2)), int(round(cy - n / 2))
    pad = n
    padded = cv2.copyMakeBorder(image, pad, pad, pad, pad, cv2.BORDER_REPLICATE)
    window = padded[y0 + pad:y0 + pad + n, x0 + pad:x0 + pad + n]
    return cv2.resize(window, (size, size), interpolation=cv2.INTER_AREA if n > size else cv2.INTER_LINEAR)


def _disjoint(x: float, y: float, side: float, boxes: np.ndarray) -> bool:
    """Whether the square (x, y, side) touches none of ``boxes`` (x, y, w, h)."""
    return not np.any((x < boxes[:, 0] + boxes[:, 2]) & (boxes[:, 0] < x + side)
                      & (y < boxes[:, 1] + boxes[:, 3]) & (boxes[:, 1] < y + side))


def cut_crops(dataset: YoloSet, box_padding: float | dict[str, float] = 1.0, context: float = 3.0, min_side: float = 16.0,
              size: int = 48, seed: int = 0) -> Crops:
    """Object crops of every drone and bird box (other classes are neither objects nor background) and
    background crops of every image of ``dataset`` (module docstring)."""
    images, labels, groups, object_px = [], [], [], []
    sides = [max(min_side, object_extent(box, name, box_padding) * context)
             for image in dataset.images for box, name in zip(image.boxes, image.classes) if name in LABELS[:2]]
    sides = np.array(sides or [max(min_side, 32.0)])
    for index, item in enumerate(dataset.images):
        image = cv2.cvtColor(cv2.imread(str(item.path), cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
        count = 0
        for (x, y, w, h), name in zip(item.boxes, item.classes):
            if name not in LABELS[:2]:
                continue
            extent = object_extent((x, y, w, h), name, box_padding)
            images.append(_cut(image, x + w / 2, y + h / 2, max(min_side, extent * context), size))
            labels.append(LABELS.index(name))
            groups.append(item.group)
            object_px.append(extent)
            count += 1
        rng = np.random.default_rng([seed, index])
        for _ in range(max(1, count)):
            for _attempt in range(50):
                side = float(min(rng.choice(sides), item.width, item.height))
                x, y = rng.uniform(0, item.width - side), rng.uniform(0, item.height - side)
                if _disjoint(x, y, side, item.boxes):
                    images.append(_cut(image, x + side / 2, y + side / 2, side, size))
                    labels.append(BACKGROUND)
                    groups.append(item.group)
                    object_px.append(0.0)
                    break
    return Crops(np.stack(images), np.array(labels), np.array(groups), np.array(object_px))
