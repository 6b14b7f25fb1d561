"""Read one frame file, a sequence's labels or its render metadata; failures become StatsError."""

from __future__ import annotations

import json
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from blendgen.conventions import frame_name
from blendgen.formats import dpt, flo, masks
from blendgen.stats.layout import StatsError
from blendgen.stats.natural import Box

OBJECT_KEYS = ("frame", "id", "visible_pixels", "box", "distance", "occlusion", "truncation", "relative_speed")
LIGHTING_WORDS = ("sun", "sky", "light", "time")


def _read(reader, path: Path, expected: str):
    try:
        return reader(path)
    except (OSError, ValueError) as exc:
        message = str(exc) if str(path) in str(exc) else f"{path}: {exc}"
        raise StatsError(f"{message} (expected {expected})") from None


def read_flow(path: Path) -> np.ndarray:
    """(H,W,2) float32 flow, NaN = unknown."""
    return _read(flo.read_flo, path, "a Middlebury .flo file")


def read_image(path: Path) -> np.ndarray:
    """(H,W,3) uint8 RGB of a PNG or JPEG (grey images as three equal channels)."""
    return _read(masks.read_png_rgb, path, "an 8-bit PNG or JPEG image")


def read_yolo_boxes(path: Path, width: int, height: int, names: tuple[str, ...]) -> list[Box]:
    """A YOLO label file's boxes ("class cx cy w h" per line, normalised to the image) in pixels, each named
    by its class (the index itself where ``names`` has none)."""
    boxes = []
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise StatsError(f"{path}: unreadable YOLO labels ({exc})") from None
    for number, line in enumerate(lines, start=1):
        fields = line.split()
        if not fields:
            continue
        try:
            if len(fields) != 5:
                raise ValueError(f"{len(fields)} fields")
            index = int(fields[0])
            cx, cy, w, h = (float(v) for v in fields[1:])
        except ValueError as exc:
            raise StatsError(f"{path}:{number}: malformed YOLO label ({exc}; expected 'class cx cy w h', "
                             "normalised)") from None
        name = names[index] if 0 <= index < len(names) else str(index)
        boxes.append(Box((cx - w / 2) * width, (cy - h / 2) * height, w * width, h * height, name))
    return boxes


def read_depth(path: Path) -> np.ndarray:
    """(H,W) float32 depth in metres."""
    return _read(dpt.read_dpt, path, "a Sintel .dpt file")


def read_instance_ids(folder: Path | None, frame: int, shape: tuple[int, int]) -> np.ndarray | None:
    """(H,W) drone id per pixel (0 = none) from training/instance_masks/<seq>/; None without masks."""
    if folder is None:
        return None
    path = folder / f"{frame_name(frame)}.png"
    if not path.is_file():
        raise StatsError(f"{path}: missing instance mask (expected one per frame in {folder})")
    ids = _read(masks.read_mask16, path, "a 16-bit instance-id PNG")
    if ids.shape != shape:
        raise StatsError(f"{path}: mask is {ids.shape[1]}x{ids.shape[0]}, expected {shape[1]}x{shape[0]}")
    return ids


def read_drone_mask(folder: Path | None, frame: int, shape: tuple[int, int], others=()) -> np.ndarray | None:
    """(H,W) bool, True on drone pixels (the ids ``others`` left out: birds), from
    training/instance_masks/<seq>/; None without masks."""
    ids = read_instance_ids(folder, frame, shape)
    if ids is None:
        return None
    return (ids != 0) & ~np.isin(ids, others) if len(others) else ids != 0


@dataclass(frozen=True)
class Objects:
    """A sequence's drone labels (training/objects/<seq>.json), records grouped by frame."""

    frame_count: int
    width: int
    height: int
    by_frame: dict[int, list[dict]]


def read_objects(path: Path) -> Objects:
    expected = f"JSON with frame_count, width, height and objects[] records with {', '.join(OBJECT_KEYS)}"
    try:
        doc = json.loads(path.read_text())
        by_frame = defaultdict(list)
        for record in doc["objects"]:
            missing = [key for key in OBJECT_KEYS if key not in record]
            if missing:
                raise KeyError(missing[0])
            by_frame[int(record["frame"])].append(record)
        objects = Objects(int(doc["frame_count"]), int(doc["width"]), int(doc["height"]), dict(by_frame))
        if objects.frame_count < 1 or objects.width < 1 or objects.height < 1:
            raise ValueError("frame_count, width and height must be positive")
        return objects
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise StatsError(f"{path}: malformed drone labels ({type(exc).__name__}: {exc}; expected {expected})") from None


def _label(value) -> str:
    return str(value) if value not in (None, "", {}) else "unknown"


@dataclass(frozen=True)
class RenderInfo:
    """What renders/<seq>/metadata.json says about a sequence's variety."""

    scene: str
    lighting: str  # "key=value, ..." of the recipe's sun/sky settings, or "unknown"
    lighting_settings: dict  # the same settings, by key
    drones: dict  # drone id -> {"model": ..., "color": [r, g, b] or None}


UNKNOWN_RENDER = RenderInfo("unknown", "unknown", {}, {})


def read_render_info(path: Path | None) -> RenderInfo:
    """Scene (its "scene", else recipe.scene.kind), lighting (the recipe's sun/sky settings) and drone
    models and colours; "unknown" where absent."""
    if path is None:
        return UNKNOWN_RENDER
    try:
        metadata = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise StatsError(f"{path}: unreadable render metadata ({exc}; expected JSON)") from None
    recipe = metadata.get("recipe") or {}
    colors = {d.get("name"): d.get("color") for d in recipe.get("drones") or [] if isinstance(d, dict)}
    drones = {d["id"]: {"model": d.get("model"), "color": colors.get(d.get("name"))}
              for d in metadata.get("drones") or [] if isinstance(d, dict) and "id" in d}
    recipe_scene = recipe.get("scene")
    if not isinstance(recipe_scene, dict):
        return RenderInfo(_label(metadata.get("scene") or recipe_scene), "unknown", {}, drones)
    settings = {key: value for key, value in sorted(recipe_scene.items()) if any(w in key for w in LIGHTING_WORDS)}
    lighting = ", ".join(f"{key}={value}" for key, value in settings.items())
    return RenderInfo(_label(metadata.get("scene") or recipe_scene.get("kind")), _label(lighting), settings, drones)
