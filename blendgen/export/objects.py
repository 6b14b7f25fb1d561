"""Canonical per-frame, per-object labels (``training/objects/<seq>.json``): every drone and bird, each
record with its ``class`` (blendgen/export/classes.py); every annotation format is derived from them.

Boxes are [x, y, w, h] in pixel-edge coordinates: pixel column c spans [c, c+1].
"""

from __future__ import annotations

import json
import math

import numpy as np

from blendgen.export.silhouettes import Mesh, camera_triangles, silhouette
from blendgen.lens import Lens


def visible_boxes(index: np.ndarray, ids) -> dict[int, tuple[int, list[int] | None]]:
    """{id: (visible pixel count, tight box of its mask pixels or None)} from the Object Index pass."""
    ys, xs = np.nonzero(index)
    values = index[ys, xs]
    result = {}
    for drone in ids:
        hit = values == drone
        if not hit.any():
            result[drone] = (0, None)
            continue
        x, y = xs[hit], ys[hit]
        left, top = int(x.min()), int(y.min())
        result[drone] = (int(hit.sum()), [left, top, int(x.max()) - left + 1, int(y.max()) - top + 1])
    return result


def occlusion(visible_pixels: int, area_in_frame: int) -> float:
    """Hidden fraction of the in-frame amodal silhouette, 0..1."""
    if area_in_frame == 0:  # nothing of the silhouette covers a pixel centre in the frame
        return 0.0 if visible_pixels else 1.0
    return float(min(max(1.0 - visible_pixels / area_in_frame, 0.0), 1.0))


def bearing(position) -> tuple[float, float, float]:
    """(distance m, azimuth deg + right, elevation deg + up) of a left-camera-frame position."""
    x, y, z = (float(v) for v in position)
    return (
        math.sqrt(x * x + y * y + z * z),
        math.degrees(math.atan2(x, z)),
        math.degrees(math.atan2(0.0 - y, math.hypot(x, z))),  # 0.0 - y: no "-0.0" for y = 0
    )


def frame_records(frame: dict, drones: dict[int, dict], index: np.ndarray, meshes: dict[int, dict[str, Mesh]],
                  lens: Lens, width: int, height: int) -> list[dict]:
    """One record per drone (or bird: ``drones`` are the metadata's entries by id) of a metadata frame,
    visible or not."""
    world_from_camera = np.asarray(frame["cameras"]["left"]["world_from_camera"], dtype=float)
    visible = visible_boxes(index, [d["id"] for d in frame["drones"]])
    records = []
    for drone in frame["drones"]:
        tris = camera_triangles(meshes[drone["id"]], drone["parts"], world_from_camera)
        sil = silhouette(tris, lens, width, height)
        pixels, box = visible[drone["id"]]
        distance, azimuth, elevation = bearing(drone["position"])
        records.append({
            "frame": frame["frame"],
            "time": frame["time"],
            "id": drone["id"],
            "name": drones[drone["id"]]["name"],
            "class": drones[drone["id"]]["class"],
            "visible_pixels": pixels,
            "box": box,
            "amodal_box": sil.amodal_box,
            "truncation": sil.truncation,
            "occlusion": occlusion(pixels, sil.area_in_frame),
            "position": [float(v) for v in drone["position"]],
            "distance": distance,
            "azimuth": azimuth,
            "elevation": elevation,
            "velocity": [float(v) for v in drone["velocity"]],
            "relative_speed": float(np.linalg.norm(drone["velocity"])),
        })
    return records


def labels_document(sequence: str, width: int, height: int, fps: float, frame_count: int,
                    records: list[dict]) -> dict:
    return {"sequence": sequence, "width": width, "height": height, "fps": fps,
            "frame_count": frame_count, "objects": records}


def objects_by_frame(labels: dict) -> dict[int, list[dict]]:
    """The labels' records grouped by frame number, in file order."""
    grouped: dict[int, list[dict]] = {}
    for o in labels["objects"]:
        grouped.setdefault(o["frame"], []).append(o)
    return grouped


def labels_json(labels: dict) -> str:
    """The labels document as JSON text with one object record per line."""
    head = json.dumps({k: v for k, v in labels.items() if k != "objects"}, allow_nan=False)
    records = ",\n".join(" " + json.dumps(o, allow_nan=False) for o in labels["objects"])
    return f'{head[:-1]}, "objects": [\n{records}\n]}}\n'
