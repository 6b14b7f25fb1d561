"""COCO instances (``annotations/coco_instances.json``) over all sequences: visible drones, birds and
aircraft only (their categories: ``classes``),
boxes [x, y, w, h] in pixel-edge coordinates, RLE masks from the 16-bit instance masks. Each image's
``file_name`` is relative to the dataset root (pycocotools' image root)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from pycocotools import mask as mask_utils

from blendgen import __version__
from blendgen.conventions import frame_name
from blendgen.export.classes import BY_NAME, CLASSES
from blendgen.export.objects import objects_by_frame


def rle(mask: np.ndarray) -> dict:
    """Binary mask (H,W) -> COCO RLE with ``counts`` as str (JSON-serialisable)."""
    encoded = mask_utils.encode(np.asfortranarray(mask, dtype=np.uint8))
    return {"size": [int(v) for v in encoded["size"]], "counts": encoded["counts"].decode("ascii")}


def clean_image_name(sequence: str, frame: int) -> str:
    """The frame's left image relative to the dataset root."""
    return f"training/clean/{sequence}/{frame_name(frame)}.png"


def coco_document(sequences: list[dict], read_mask: Callable[[str, int], np.ndarray]) -> dict:
    """COCO dictionary from the sequences' labels (in the given order); ``read_mask(seq, frame)``
    gives the frame's instance-id mask."""
    images, annotations = [], []
    for labels in sequences:
        seq = labels["sequence"]
        by_frame = objects_by_frame(labels)
        for frame in range(1, labels["frame_count"] + 1):
            image_id = len(images) + 1
            images.append({"id": image_id, "width": labels["width"], "height": labels["height"],
                           "file_name": clean_image_name(seq, frame), "sequence": seq, "frame": frame})
            visible = [o for o in by_frame.get(frame, []) if o["box"] is not None]
            ids = read_mask(seq, frame) if visible else None
            for o in visible:
                annotations.append({
                    "id": len(annotations) + 1, "image_id": image_id, "category_id": BY_NAME[o["class"]].coco,
                    "bbox": o["box"], "area": o["visible_pixels"], "iscrowd": 0,
                    "segmentation": rle(ids == o["id"]), "track_id": o["id"],
                    "distance": o["distance"], "truncation": o["truncation"], "occlusion": o["occlusion"],
                })
    return {
        "info": {"description": "blendgen synthetic drone dataset", "version": __version__},
        "licenses": [],
        "images": images,
        "annotations": annotations,
        "categories": [{"id": c.coco, "name": c.name, "supercategory": c.name} for c in CLASSES],
    }
