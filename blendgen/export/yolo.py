"""YOLO detection layout: ``yolo/data.yaml``, ``yolo/images/<split>/``, ``yolo/labels/<split>/``.

Splits are deterministic by sequence: in name order, counting back from the last sequence, every
fifth one goes to ``val`` except the first sequence (about 20% val). A single sequence is all
``train`` and ``data.yaml``'s val then points at the training images; 2-6 sequences give one val.
``data.yaml`` has no ``path:``: ultralytics then resolves train and val against the file's own folder,
so the dataset root can be moved or copied (and the file is the same bytes wherever it is written).
"""

from __future__ import annotations

from pathlib import Path

import yaml

from blendgen.conventions import frame_name
from blendgen.export.classes import BY_NAME, CLASSES
from blendgen.export.objects import objects_by_frame
from blendgen.export.files import link_or_copy, write_text

SPLITS = ("train", "val")


def split_sequences(names: list[str]) -> dict[str, list[str]]:
    ordered = sorted(names)
    val = set(ordered[len(ordered) - 1:0:-5])
    return {"train": [n for n in ordered if n not in val], "val": [n for n in ordered if n in val]}


def label_text(objects: list[dict], width: int, height: int) -> str:
    """``class cx cy w h`` (normalised) per visible drone, bird or aircraft of one frame."""
    lines = []
    for o in objects:
        if o["box"] is not None:
            x, y, w, h = o["box"]
            cx, cy = (x + w / 2) / width, (y + h / 2) / height
            lines.append(f"{BY_NAME[o['class']].yolo} {cx:.6f} {cy:.6f} {w / width:.6f} {h / height:.6f}\n")
    return "".join(lines)


def data_yaml(has_val: bool) -> str:
    return yaml.safe_dump({
        "train": "images/train",
        "val": "images/val" if has_val else "images/train",
        "names": {c.yolo: c.name for c in CLASSES},
    }, sort_keys=False)


def write_yolo(directory: Path, sequences: list[dict], images: dict[str, list[Path]]) -> dict[str, list[str]]:
    """Write the layout for the sequences' labels; ``images[seq]`` are its clean frames. Files of
    sequences no longer exported (or now in the other split) are removed. Returns the splits."""
    splits = split_sequences([labels["sequence"] for labels in sequences])
    split_of = {name: split for split, names in splits.items() for name in names}
    written = set()
    for labels in sequences:
        seq, split = labels["sequence"], split_of[labels["sequence"]]
        by_frame = objects_by_frame(labels)
        for frame, image in enumerate(images[seq], start=1):
            stem = f"{seq}_{frame_name(frame)}"
            label = directory / "labels" / split / f"{stem}.txt"
            target = directory / "images" / split / f"{stem}.png"
            write_text(label, label_text(by_frame.get(frame, []), labels["width"], labels["height"]))
            link_or_copy(image, target)
            written |= {label, target}
    for kind in ("images", "labels"):
        for split in SPLITS:
            for stale in sorted((directory / kind / split).glob("*")):
                if stale not in written:
                    stale.unlink()
    write_text(directory / "data.yaml", data_yaml(bool(splits["val"])))
    return splits
