"""Warnings about a dataset that its numbers alone do not shout: drones too small for COCO's size
classes, values beyond the fixed bins, frames without drones, sequences without variety, ...
Each is {"check": name, "message": one readable sentence}; cheap, from the stats.json entry alone."""

from __future__ import annotations

from blendgen.stats import text
from blendgen.stats.collect import DRONE
from blendgen.stats.histograms import COCO_LIMITS, HISTOGRAMS
from blendgen.stats.layout import IMAGES, YOLO

SMALL_SHARE = 0.9  # warn when at least this share of annotations is COCO "small"
LITTLE_MOTION = 1.0  # px/frame: the 99th-percentile flow speed below which a dataset barely moves
DARK, BRIGHT = 15.0, 85.0  # mean L* of a very dark / very bright sequence
LISTED = 6  # sequences named in a message, then "..."


def _listed(items: list[str]) -> str:
    return ", ".join(items[:LISTED]) + (f" and {len(items) - LISTED} more" if len(items) > LISTED else "")


def _beyond(entry: dict, skip: tuple[str, ...] = ()) -> list[str]:
    """'key: n below edge and m above edge unit (share)' per histogram (but ``skip``) with values outside
    its fixed bins."""
    found = []
    for key, hist in entry["histograms"].items():
        outside = hist.get("below", 0) + hist.get("above", 0)
        if key not in HISTOGRAMS or key in skip or not outside:
            continue
        total = outside + sum(hist["counts"])
        found.append(f"{text.words(key)}: {' and '.join(text.outside(hist, 4))} {hist['unit']} "
                     f"({text.share(outside / total, 2)})")
    return found


def _variety(entry: dict, warn) -> None:
    sequences = entry["sequences"]
    if len(sequences) == 1 and entry["layout"] not in (YOLO, IMAGES):  # folders of images: no sequences as such
        warn("one_sequence", "The dataset has a single sequence: one scene, one lighting and one camera path.")
    for key in ("scene", "lighting"):
        values = {s[key] for s in sequences}
        if len(sequences) > 1 and len(values) == 1 and values != {"unknown"}:
            shown = text.lighting(sequences[0]["lighting_settings"]) if key == "lighting" else values.pop()
            warn(f"one_{key}", f"All {len(sequences)} sequences have the same {key} ({shown}).")
    drones = [d for s in sequences for d in s["drones"] if d["class"] == DRONE]
    models = {d["model"] for d in drones if d["model"] is not None}
    if len(drones) > 1 and len(models) == 1:
        warn("one_model", f"All {len(drones)} drones are the same model ({models.pop()}).")
    colors = {tuple(d["color"]) for d in drones if d["color"] is not None}
    if len(drones) > 1 and len(colors) == 1:
        rgb = ", ".join(text.number(c) for c in colors.pop())
        warn("one_color", f"All {len(drones)} drones have the same colour (linear RGB {rgb}).")


def check(entry: dict) -> list[dict]:
    """The warnings of one dataset entry of stats.json."""
    found: list[dict] = []

    def warn(name: str, message: str) -> None:
        found.append({"check": name, "message": message})

    summary, sequences = entry["summary"], entry["sequences"]
    annotations = summary["annotations"]
    if annotations and summary["coco_small"] >= SMALL_SHARE * annotations:
        largest = max((d["visible_pixels"][1] for s in sequences for d in s["drones"]
                       if d["class"] == DRONE and d["visible_pixels"]),
                      default=None)
        which = f"All {annotations}" if summary["coco_small"] == annotations else \
            f"{text.share(summary['coco_small'] / annotations)} of the {annotations}"
        warn("coco_small", f"{which} visible drone annotations are COCO 'small' (visible area < 32² = "
                           f"{COCO_LIMITS[0]} px; the largest has {text.number(largest)} px): COCO's AP_medium and "
                           "AP_large have (almost) nothing to measure.")
    flow = entry["histograms"].get("flow_speed")
    if flow and flow["above"]:
        total = flow["above"] + flow["below"] + sum(flow["counts"])
        warn("flow_beyond_bins", f"{text.number(flow['above'])} flow pixels ({text.share(flow['above'] / total, 2)}) "
                                 f"move faster than {text.number(flow['edges'][-1])} px/frame, beyond the top bin of "
                                 "the flow histograms: counted as 'above', left out of the plots and comparisons.")
    beyond = _beyond(entry, skip=("flow_speed",))  # flow_beyond_bins has said it
    if beyond:
        warn("values_beyond_bins", "Values outside the fixed bins (counted as 'below'/'above', left out of the "
                                   f"plots and comparisons): {'; '.join(beyond)}.")
    labelled = [s for s in sequences if s["frames_without_drones"] is not None]
    empty = [s for s in labelled if s["frames_without_drones"]]
    if empty:
        count = summary["frames_without_drones"]
        frames = sum(s["frames"] for s in labelled)
        where = _listed([f"{s['name']} (frame{'s' if len(s['frames_without_drones']) > 1 else ''} "
                         f"{text.frames(s['frames_without_drones'])})" for s in empty])
        warn("frames_without_drones", f"{count} of {frames} frames show no drone: {where}.")
    hidden = [f"{d['name'] or d['id']} in {s['name']}" for s in sequences for d in s["drones"]
              if d["class"] == DRONE and not d["frames_visible"]]
    if hidden:
        warn("drones_never_visible", f"Drones never visible (no annotation at all): {_listed(hidden)}.")
    _variety(entry, warn)
    p99 = summary.get("flow_speed_p99")
    if p99 is not None and p99 < LITTLE_MOTION:
        warn("little_motion", f"Almost no motion: 99 % of the flow pixels move less than {text.number(p99, 2)} "
                              "px/frame.")
    for name, test, what in (("dark", lambda v: v < DARK, f"very dark (mean L* below {DARK:g})"),
                             ("bright", lambda v: v > BRIGHT, f"very bright (mean L* above {BRIGHT:g})")):
        hits = [f"{s['name']} ({text.number(s['luminance_mean'], 2)})" for s in sequences
                if s["luminance_mean"] is not None and test(s["luminance_mean"])]
        if hits:
            warn(f"{name}_sequences", f"Sequences {what}: {_listed(hits)}.")
    if len(summary["resolutions"]) > 1:
        sizes = ", ".join(map(text.resolution, summary["resolutions"]))
        warn("mixed_resolutions", f"Sequences differ in resolution ({sizes} px).")
    return found
