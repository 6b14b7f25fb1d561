"""What the report's tables say, as rows of readable strings: the summary per dataset, the sequences,
the drones and the comparisons (units in the headers, "–" where there is no value)."""

from __future__ import annotations

from blendgen.stats import text
from blendgen.stats.collect import DRONE
from blendgen.stats.histograms import COCO_CLASSES
from blendgen.stats.summary import range_keys

# (label, summary key or keys, format): "%" = a share as a percentage, "n" = a count or a list, "size" = a list
# of resolutions, a number = significant digits
SUMMARY_ROWS = (
    ("Sequences", ("sequences",), "n"),
    ("Frames", ("frames",), "n"),
    ("Resolutions (px)", ("resolutions",), "size"),
    ("Drones (summed over sequences)", ("drones",), "n"),
    ("Drone models", ("drone_models",), "n"),
    ("Visible drone annotations", ("annotations",), "n"),
    ("Frames without a visible drone", ("frames_without_drones",), "n"),
    ("Scenes", ("scenes",), "n"),
    ("Mean flow speed (px/frame)", ("flow_speed_mean",), 3),
    ("99th-percentile flow speed (px/frame)", ("flow_speed_p99",), 3),
    ("Pixels faster than 10 px/frame", ("flow_share_faster_than_10",), "%"),
    ("Pixels faster than 40 px/frame", ("flow_share_faster_than_40",), "%"),
    ("Mean flow speed, drone / background (px/frame)", ("flow_speed_mean_drone", "flow_speed_mean_background"), 3),
    ("Mean L* [5th, 95th percentile]", ("luminance_mean", *range_keys("luminance")), 3),
    ("Mean L* of drone pixels [5th, 95th percentile]", ("luminance_drone_mean", *range_keys("luminance_drone")), 3),
    ("Median depth (m)", ("depth_median",), 3),
    ("Mean drone distance (m)", ("drone_distance_mean",), 3),
    ("Mean box area (% of image)", ("drone_box_share_mean_percent",), 3),
    ("Mean drone speed relative to the camera (m/s)", ("drone_relative_speed_mean",), 3),
    ("COCO small / medium / large (annotations)", tuple(f"coco_{c}" for c in COCO_CLASSES), "n"),
)
SEQUENCE_HEADER = ("Sequence", "Frames", "Resolution (px)", "Scene", "Lighting", "Drones", "Visible annotations",
                   "Frames without drones", "Flow speed, mean / p99 (px/frame)", "Pixels > 10 px/frame",
                   "Mean L*, image / drones", "Median depth (m)", "Mean drone distance (m)",
                   "Flow colour scale (px/frame)")
DRONE_HEADER = ("Sequence", "Drone (id)", "Model", "Colour", "Frames visible (of all)", "Visible pixels (px)",
                "Box w×h, smallest – largest (px)", "COCO small / medium / large", "Distance (m)",
                "Speed rel. camera (m/s)", "Occlusion, mean / max", "Truncation, max")


def _one(value, fmt) -> str:
    if isinstance(value, list):
        return ", ".join(text.resolution(v) if fmt == "size" else str(v) for v in value) or text.NONE
    if fmt == "%":
        return text.share(value)
    return text.number(value) if fmt in ("n", "size") or isinstance(value, int) else text.number(value, fmt)


def cell(summary: dict, keys: tuple[str, ...], fmt) -> str:
    """One summary-table cell: a value, "a / b", or "mean [low, high]"."""
    values = [_one(summary.get(k), fmt) for k in keys]
    if set(values) == {text.NONE}:
        return text.NONE
    if len(keys) == 3 and fmt != "n":
        return f"{values[0]} [{values[1]}, {values[2]}]"
    return " / ".join(values)


def summary_rows(datasets: list[dict]) -> list[tuple[str, ...]]:
    """SUMMARY_ROWS for each dataset, with the sequences' lighting set-ups after the scenes."""
    rows = []
    for label, keys, fmt in SUMMARY_ROWS:
        rows.append((label, *[cell(e["summary"], keys, fmt) for e in datasets]))
        if keys == ("scenes",):
            rows.append(("Lighting", *["; ".join(sorted({lighting(s) for s in e["sequences"]})) for e in datasets]))
    return rows


CLASS_HEADER = ("Dataset", "Class", "Objects", "Visible annotations", "COCO small / medium / large",
                "Mean distance (m)", "Mean box area (px)", "Mean occlusion", "Mean speed rel. camera (m/s)")


def class_rows(datasets: list[dict]) -> list[tuple[str, ...]]:
    """One row per dataset and object class (drone, bird) of its summary's ``classes``."""
    return [(e["name"], name, text.number(c["objects"]), text.number(c["annotations"]),
             " / ".join(text.number(c[f"coco_{k}"]) for k in COCO_CLASSES), text.number(c["distance_mean"]),
             text.number(c["box_area_mean"]), text.share(c["occlusion_mean"]), text.number(c["relative_speed_mean"]))
            for e in datasets for name, c in (e["summary"].get("classes") or {}).items()]


def comparison_rows(comparison: dict) -> list[tuple[str, str, str, str]]:
    return [(text.words(key), text.number(s["jsd"], 3), text.number(s["emd"], 4),
             s["emd_unit"] if s["emd"] is not None else "") for key, s in comparison["statistics"].items()]


def lighting(sequence: dict) -> str:
    return text.lighting(sequence["lighting_settings"]) if sequence["lighting_settings"] else sequence["lighting"]


def sequence_row(s: dict) -> tuple[str, ...]:
    empty = s["frames_without_drones"]  # None: no labels
    drones = sum(d["class"] == DRONE for d in s["drones"])
    labelled = (text.number(drones), text.number(s["annotations"]), text.number(len(empty))) \
        if empty is not None else (text.NONE,) * 3
    return (s["name"], text.number(s["frames"]), ", ".join(map(text.resolution, s["resolutions"])) or text.NONE,
            s["scene"], lighting(s), *labelled,
            f"{text.number(s['flow_speed_mean'])} / {text.number(s['flow_speed_p99'])}"
            if s["flow_speed_mean"] is not None else text.NONE,
            text.share(s["flow_share_faster_than_10"]),
            f"{text.number(s['luminance_mean'])} / {text.number(s['luminance_drone_mean'])}"
            if s["luminance_mean"] is not None else text.NONE,
            text.number(s["depth_median"]), text.number(s["drone_distance_mean"]), text.number(s["flow_viz_scale_px"]))


def drone_row(sequence: dict, d: dict) -> tuple[str, ...]:
    """DRONE_HEADER's cells; the colour cell is the recipe colour as CSS hex (or "–")."""
    coco = " / ".join(text.number(d["coco"][c]) for c in COCO_CLASSES)
    occlusion = text.NONE if d["occlusion_mean"] is None else \
        f"{text.share(d['occlusion_mean'], 2)} / {text.share(d['occlusion_max'], 2)}"
    name = f"{d['name']} ({d['id']})" if d["name"] else str(d["id"])
    model = d["model"] or text.NONE
    model = model if d["class"] == DRONE else f"{model} ({d['class']})"  # a bird: its model and class
    return (sequence["name"], name, model, text.color(d["color"]) or text.NONE,
            f"{d['frames_visible']} / {sequence['frames']} ({text.share(d['visible_share'], 2)})",
            text.span(d["visible_pixels"]), f"{text.box(d['box_smallest'])} – {text.box(d['box_largest'])}"
            if d["box_smallest"] else text.NONE, coco, text.span(d["distance"], digits=3),
            text.span(d["relative_speed"]), occlusion, text.share(d["truncation_max"], 2))


NATURAL_HEADER = ("Dataset", "Frames measured", "Spectrum slope (mean spectrum)", "Noise σ, median (8-bit levels)",
                  "Edges measured", "Edge width 10–90 %, median (px)", "Mean saturation")
CONTRAST_HEADER = ("Dataset", "Class", "Boxes", "Weber contrast, median", "Peak Weber contrast, median",
                   "L* difference, median")


def _mean_of(hist: dict) -> float | None:
    counts = hist["counts"]
    total = sum(counts)
    if not total:
        return None
    edges = hist["edges"]
    return sum(c * (a + b) / 2 for c, a, b in zip(counts, edges, edges[1:])) / total


def natural_rows(datasets: list[dict]) -> list[tuple[str, ...]]:
    """One row per dataset with natural-image statistics (its ``natural`` summary)."""
    return [(e["name"], text.number(n["frames"]), text.number(n["spectrum_slope"], 3),
             text.number(n["noise_sigma_median"], 3), text.number(n["edges"]), text.number(n["edge_width_median"], 3),
             text.number(_mean_of(n["histograms"]["saturation"]), 2))
            for e in datasets if (n := e["natural"])]


def contrast_rows(datasets: list[dict]) -> list[tuple[str, ...]]:
    """One row per dataset and object class: the contrast of its boxes against their rings."""
    return [(e["name"], name, text.number(c["boxes"]), text.number(c["weber_median"], 3),
             text.number(c["weber_peak_median"], 3), text.number(c["lstar_difference_median"], 3))
            for e in datasets if e["natural"] for name, c in e["natural"]["contrast"].items()]


NATURAL_DISTANCE_HEADER = ("Statistic", "JSD", "EMD", "Difference (dataset − reference)", "Unit")


def natural_distance_rows(comparison: dict) -> list[tuple[str, str, str, str, str]]:
    """The natural-image distances of a comparison: JSD, EMD, the difference of medians (or slopes, or the
    RMS log-power difference) and the unit."""
    return [(text.words(key), text.number(d["jsd"], 3), text.number(d["emd"], 4), text.number(d["difference"], 3),
             d["unit"]) for key, d in (comparison["natural"] or {}).items()]
