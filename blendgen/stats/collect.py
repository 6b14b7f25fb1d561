"""Streaming accumulation: every frame's arrays go into fixed-size histograms and running sums, and are
dropped before the next frame is read, so memory does not grow with the number of frames."""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from blendgen.formats.flow_viz import FlowScale
from blendgen.stats import NATURAL_EVERY
from blendgen.stats.histograms import (
    COCO_CLASSES, DIRECTION_MIN_SPEED, FAST_FLOW, FITTED, HISTOGRAMS, coco_class,
)
from blendgen.stats.layout import Dataset, Sequence, StatsError
from blendgen.stats.natural import Box, NaturalStatistics, gradient_magnitude, lstar
from blendgen.stats.readers import (
    Objects, read_depth, read_drone_mask, read_flow, read_image, read_objects, read_render_info, read_yolo_boxes,
)


@dataclass
class Accumulator:
    """Histogram counts (HISTOGRAMS keys), float sums, integer counters, the values of the FITTED
    statistics (few: one per annotation or drone) and the flow colour scale.

    Counts are integers, so merging is exact; sums and values are merged in a fixed (sequence) order, so
    a result does not depend on how sequences were spread over processes."""

    hist: dict[str, np.ndarray] = field(default_factory=dict)
    sums: dict[str, float] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)
    values: dict[str, list[float]] = field(default_factory=dict)
    flow_scale: FlowScale = field(default_factory=FlowScale)
    natural: NaturalStatistics = field(default_factory=NaturalStatistics)

    def add(self, key: str, values, total: bool = False) -> None:
        """Histogram ``values`` under ``key``; with ``total`` also add their (finite) sum."""
        counts = HISTOGRAMS[key].count(values)
        self.hist[key] = self.hist[key] + counts if key in self.hist else counts
        if key in FITTED:
            self.values.setdefault(key, []).extend(float(v) for v in np.ravel(values) if np.isfinite(v))
        if total:
            values = np.asarray(values, dtype=np.float64)
            self.sums[key] = self.sums.get(key, 0.0) + float(np.sum(values, where=np.isfinite(values)))

    def tally(self, key: str, n: int) -> None:
        self.counts[key] = self.counts.get(key, 0) + int(n)

    def merge(self, other: Accumulator) -> None:
        for key, counts in other.hist.items():
            self.hist[key] = self.hist[key] + counts if key in self.hist else counts.copy()
        for key, value in other.sums.items():
            self.sums[key] = self.sums.get(key, 0.0) + value
        for key, value in other.counts.items():
            self.tally(key, value)
        for key, values in other.values.items():
            self.values.setdefault(key, []).extend(values)
        self.flow_scale.merge(other.flow_scale)
        self.natural.merge(other.natural)


def add_flow(acc: Accumulator, flow: np.ndarray, drone: np.ndarray | None) -> None:
    """One forward-flow frame (H,W,2), NaN = unknown; ``drone`` (H,W) bool or None."""
    u = flow[..., 0].astype(np.float64)
    v = flow[..., 1].astype(np.float64)
    speed = np.hypot(u, v)
    acc.add("flow_u", u)
    acc.add("flow_v", v)
    acc.add("flow_speed", speed, total=True)
    acc.flow_scale.add(flow)  # as the exporter counts it (float32 speeds), so both give the same scale
    moving = speed >= DIRECTION_MIN_SPEED
    acc.add("flow_direction", np.degrees(np.arctan2(-v[moving], u[moving])) % 360.0)
    acc.add("flow_du_dx", np.diff(u, axis=1))
    acc.add("flow_du_dy", np.diff(u, axis=0))
    acc.add("flow_dv_dx", np.diff(v, axis=1))
    acc.add("flow_dv_dy", np.diff(v, axis=0))
    for limit in FAST_FLOW:
        acc.tally(f"flow_faster_than_{limit:g}", np.count_nonzero(speed > limit))
    if drone is not None:
        acc.add("flow_speed_drone", speed[drone], total=True)
        acc.add("flow_speed_background", speed[~drone], total=True)


def add_image(acc: Accumulator, rgb: np.ndarray, drone: np.ndarray | None) -> None:
    """One 8-bit RGB frame (H,W,3)."""
    lum = lstar(rgb)
    acc.add("luminance", lum, total=True)
    acc.add("image_gradient", gradient_magnitude(lum))
    if drone is not None:
        acc.add("luminance_drone", lum[drone], total=True)


def add_depth(acc: Accumulator, depth: np.ndarray, drone: np.ndarray | None) -> None:
    """One planar depth frame (H,W), metres; non-finite (background) pixels are not counted."""
    acc.add("depth", depth)
    if drone is not None:
        acc.add("depth_drone", depth[drone])


DRONE = "drone"
# what add_class sums per object class, and summary.classes averages
CLASS_SUMS = ("distance", "box_area", "box_share", "occlusion", "truncation", "relative_speed")


def object_class(record: dict) -> str:
    """A label record's object class (labels written before birds existed hold drones only)."""
    return record.get("class", DRONE)


def add_class(acc: Accumulator, record: dict, image_area: int) -> None:
    """One visible record into its class's counters and sums (``class_<name>_<number>``)."""
    name = f"class_{object_class(record)}"
    area = record["box"][2] * record["box"][3]
    values = {"distance": record["distance"], "box_area": area, "box_share": 100.0 * area / image_area,
              "occlusion": record["occlusion"], "truncation": record["truncation"],
              "relative_speed": record["relative_speed"]}
    acc.tally(f"{name}_annotations", 1)
    acc.tally(f"{name}_coco_{COCO_CLASSES[coco_class(record['visible_pixels'])]}", 1)
    for key, value in values.items():
        acc.sums[f"{name}_{key}"] = acc.sums.get(f"{name}_{key}", 0.0) + float(value)


def add_objects_frame(acc: Accumulator, records: list[dict], image_area: int) -> list:
    """One frame's drone and bird records; returns the ids visible in it. Statistics over annotations use
    only visible drones (visible_pixels > 0); each class's counts and sums cover its own (add_class)."""
    seen = [r for r in records if r["visible_pixels"] > 0]
    for r in seen:
        add_class(acc, r, image_area)
    visible = [r for r in seen if object_class(r) == DRONE]
    acc.add("drones_visible_per_frame", [len(visible)])
    acc.tally("annotations", len(visible))
    for name in ("distance", "occlusion", "truncation", "relative_speed"):
        acc.add(f"drone_{name}", [r[name] for r in visible if r[name] is not None], total=True)
    areas = [r["box"][2] * r["box"][3] for r in visible if r["box"]]
    acc.add("drone_box_area", areas)
    acc.add("drone_box_share", [100.0 * a / image_area for a in areas], total=True)
    for r in visible:
        acc.tally(f"coco_{COCO_CLASSES[coco_class(r['visible_pixels'])]}", 1)
    return [r["id"] for r in seen]


@dataclass
class SequenceResult:
    name: str
    acc: Accumulator
    info: dict  # frames, resolutions, scene, lighting, drones (one dict per drone or bird), frames without drones


def _range(values: list) -> list | None:
    return [min(values), max(values)] if values else None


def drone_summary(drone_id: int, name, render: dict, records: list[dict], frame_count: int) -> dict:
    """One drone of a sequence over its visible records: how often, how big, how far, how fast."""
    visible = [r for r in records if r["visible_pixels"] > 0]
    boxes = sorted((r["box"][2] * r["box"][3], r["box"][2:4]) for r in visible if r["box"])
    known = {key: [r[key] for r in visible if r[key] is not None]
             for key in ("distance", "relative_speed", "occlusion", "truncation")}
    coco = [0] * len(COCO_CLASSES)
    for r in visible:
        coco[coco_class(r["visible_pixels"])] += 1
    return {"id": drone_id, "name": name, "model": render.get("model"), "color": render.get("color"),
            "visible_share": len(visible) / frame_count, "frames_visible": len(visible),
            "visible_pixels": _range([r["visible_pixels"] for r in visible]),
            "box_smallest": boxes[0][1] if boxes else None, "box_largest": boxes[-1][1] if boxes else None,
            "distance": _range(known["distance"]), "relative_speed": _range(known["relative_speed"]),
            "occlusion_mean": float(np.mean(known["occlusion"])) if known["occlusion"] else None,
            "occlusion_max": max(known["occlusion"], default=None),
            "truncation_max": max(known["truncation"], default=None),
            "coco": dict(zip(COCO_CLASSES, coco))}


def _objects(seq: Sequence, acc: Accumulator, info: dict, drones_rendered: dict) -> Objects:
    objects = read_objects(seq.objects)
    names, classes, by_object, empty = {}, {}, {}, []
    for frame in range(1, objects.frame_count + 1):
        records = objects.by_frame.get(frame, [])
        for r in records:
            names.setdefault(r["id"], r.get("name"))
            classes.setdefault(r["id"], object_class(r))
            by_object.setdefault(r["id"], []).append(r)
        visible = add_objects_frame(acc, records, objects.width * objects.height)
        if not any(classes[i] == DRONE for i in visible):
            empty.append(frame)
    info["drones"] = [{**drone_summary(i, names[i], drones_rendered.get(i, {}), by_object[i], objects.frame_count),
                       "class": classes[i]} for i in sorted(by_object)]
    acc.add("drone_visible_share", [d["visible_share"] for d in info["drones"] if d["class"] == DRONE])
    info["frames_without_drones"] = empty
    info["frames"] = max(info["frames"], objects.frame_count)
    info["resolutions"].add((objects.width, objects.height))
    return objects


def _boxes(seq: Sequence, objects: Objects | None, frame: int, shape: tuple[int, int]) -> list[Box]:
    """A frame's object boxes: visible records of blendgen labels, or a YOLO set's label file."""
    if objects is not None:
        return [Box(*r["box"], object_class(r)) for r in objects.by_frame.get(frame, [])
                if r["visible_pixels"] > 0 and r["box"]]
    labels = dict(seq.yolo_labels)
    if frame in labels:
        return read_yolo_boxes(labels[frame], shape[1], shape[0], seq.class_names)
    return []


def collect_sequence(seq: Sequence, on_file: Callable[[int], None] | None = None,
                     natural_every: int = NATURAL_EVERY) -> SequenceResult:
    """Accumulate one sequence, frame by frame; ``on_file(n)`` reports files read; the natural-image
    statistics of every ``natural_every``-th image."""
    report = on_file or (lambda n: None)
    acc = Accumulator()
    render = read_render_info(seq.metadata)
    info = {"frames": max(len(seq.flow), len(seq.images), len(seq.depth)), "resolutions": set(),
            "scene": render.scene, "lighting": render.lighting, "lighting_settings": render.lighting_settings,
            "drones": [], "frames_without_drones": None}
    objects = None
    if seq.objects is not None:
        objects = _objects(seq, acc, info, render.drones)
        report(1)
    sampled = {frame for i, (frame, _) in enumerate(seq.images) if i % natural_every == 0}
    others = [d["id"] for d in info["drones"] if d["class"] != DRONE]  # birds: not drone pixels
    files = {"flow": dict(seq.flow), "image": dict(seq.images), "depth": dict(seq.depth)}
    steps = (("flow", read_flow, add_flow), ("image", read_image, add_image), ("depth", read_depth, add_depth))
    for frame in sorted(set().union(*files.values())):
        drone, shape = None, None
        for kind, read, add in steps:
            if frame not in files[kind]:
                continue
            data = read(files[kind][frame])
            if shape is None:
                shape = data.shape[:2]
                drone = read_drone_mask(seq.masks, frame, shape, others)
                info["resolutions"].add((shape[1], shape[0]))
            elif data.shape[:2] != shape:
                raise StatsError(f"{files[kind][frame]}: {data.shape[1]}x{data.shape[0]} px, expected "
                                 f"{shape[1]}x{shape[0]} like the frame's other files")
            add(acc, data, drone)
            if kind == "image" and frame in sampled:
                acc.natural.add(data, _boxes(seq, objects, frame, shape))
            report(1)
    info["resolutions"] = sorted(info["resolutions"])
    return SequenceResult(seq.name, acc, info)


def _collect_task(task: tuple[int, Sequence, int]) -> tuple[int, SequenceResult]:
    index, seq, natural_every = task
    return index, collect_sequence(seq, natural_every=natural_every)


def collect(datasets: list[Dataset], jobs: int, progress: Callable[[int], None],
            natural_every: int = NATURAL_EVERY) -> list[list[SequenceResult]]:
    """Every sequence of every dataset, over ``jobs`` processes; results in sequence order."""
    tasks = [seq for dataset in datasets for seq in dataset.sequences]
    results: list[SequenceResult | None] = [None] * len(tasks)
    if jobs <= 1 or len(tasks) <= 1:
        for i, seq in enumerate(tasks):
            results[i] = collect_sequence(seq, progress, natural_every)
    else:
        with multiprocessing.get_context("spawn").Pool(min(jobs, len(tasks))) as pool:
            work = [(i, seq, natural_every) for i, seq in enumerate(tasks)]
            for i, result in pool.imap_unordered(_collect_task, work):
                results[i] = result
                progress(tasks[i].file_count())
    grouped, start = [], 0
    for dataset in datasets:
        grouped.append(results[start:start + len(dataset.sequences)])
        start += len(dataset.sequences)
    return grouped
