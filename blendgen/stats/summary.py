"""Turn accumulated counts into the stats.json document: histograms with their bin edges, summary numbers
per sequence and per dataset, and the comparison of the dataset with each reference."""

from __future__ import annotations

import numpy as np

from blendgen import __version__
from blendgen.formats.flow_viz import SCALE_RULE
from blendgen.stats import NATURAL_EVERY, natural
from blendgen.stats.checks import check
from blendgen.stats.collect import CLASS_SUMS, DRONE, Accumulator, SequenceResult
from blendgen.stats.histograms import (
    COCO_CLASSES, COCO_LIMITS, DEPTH_RANGE, DIRECTION_MIN_SPEED, FAST_FLOW, FITTED, HISTOGRAMS, LUMINANCE_RANGE,
    as_dict, fitted_bins, jensen_shannon, percentile, wasserstein,
)
from blendgen.stats.layout import Dataset

COCO_KEY = "drone_coco_size"


def _total(acc: Accumulator, key: str) -> int:
    return int(acc.hist[key].sum()) if key in acc.hist else 0


def _mean(acc: Accumulator, key: str) -> float | None:
    n = _total(acc, key)
    return acc.sums[key] / n if n else None


def range_keys(key: str, qs: tuple[float, ...] = LUMINANCE_RANGE) -> tuple[str, ...]:
    """Names of the summary numbers holding the ``qs`` percentiles of ``key``."""
    return tuple(f"{key}_p{q:02.0f}" for q in qs)


def _percentiles(acc: Accumulator, key: str, qs: tuple[float, ...] = LUMINANCE_RANGE) -> dict:
    counts = acc.hist.get(key)
    return {name: percentile(counts, HISTOGRAMS[key], q) if counts is not None else None
            for name, q in zip(range_keys(key, qs), qs)}


def numbers(acc: Accumulator) -> dict:
    """Summary numbers of one sequence or one whole dataset (None where there is no data)."""
    flow_pixels = _total(acc, "flow_speed")
    annotations = acc.counts.get("annotations", 0)
    depth = acc.hist.get("depth")
    out = {
        "flow_pixels": flow_pixels,
        "flow_speed_mean": _mean(acc, "flow_speed"),
        **{f"flow_share_faster_than_{limit:g}": acc.counts[f"flow_faster_than_{limit:g}"] / flow_pixels
           if flow_pixels else None for limit in FAST_FLOW},
        "flow_speed_mean_drone": _mean(acc, "flow_speed_drone"),
        "flow_speed_mean_background": _mean(acc, "flow_speed_background"),
        **_percentiles(acc, "flow_speed", (99.0,)),
        "flow_viz_scale_px": acc.flow_scale.value() if flow_pixels else None,
        "luminance_mean": _mean(acc, "luminance"),
        **_percentiles(acc, "luminance"),
        "luminance_drone_mean": _mean(acc, "luminance_drone"),
        **_percentiles(acc, "luminance_drone"),
        "depth_median": percentile(depth, HISTOGRAMS["depth"], 50.0) if depth is not None else None,
        **_percentiles(acc, "depth", DEPTH_RANGE),
        "annotations": annotations,
        "drone_distance_mean": _mean(acc, "drone_distance"),
        "drone_box_share_mean_percent": _mean(acc, "drone_box_share"),
        "drone_relative_speed_mean": _mean(acc, "drone_relative_speed"),
    }
    out.update({f"coco_{c}": acc.counts.get(f"coco_{c}", 0) for c in COCO_CLASSES})
    return out


def classes(acc: Accumulator, objects: list[dict]) -> dict:
    """Per object class of ``objects`` (the sequences' drones entries, birds included): its objects, its
    annotations (visible records), their COCO size classes and the means of CLASS_SUMS."""
    out = {}
    for name in sorted({o["class"] for o in objects}):
        key = f"class_{name}"
        n = acc.counts.get(f"{key}_annotations", 0)
        out[name] = {"objects": sum(o["class"] == name for o in objects), "annotations": n,
                     **{f"{s}_mean": acc.sums[f"{key}_{s}"] / n if n else None for s in CLASS_SUMS},
                     **{f"coco_{c}": acc.counts.get(f"{key}_coco_{c}", 0) for c in COCO_CLASSES}}
    return out


def histograms(acc: Accumulator) -> dict:
    """Every non-empty histogram: bin edges, in-range counts and the counts below and above."""
    out = {}
    for key, bins in HISTOGRAMS.items():
        if _total(acc, key) == 0:
            continue
        out[key] = as_dict(bins, acc.hist[key])
    coco = [acc.counts.get(f"coco_{c}", 0) for c in COCO_CLASSES]
    if sum(coco):
        out[COCO_KEY] = {"unit": "annotations", "classes": list(COCO_CLASSES),
                         "area_limits_px": list(COCO_LIMITS), "counts": coco}
    return out


def fitted_histograms(results: list[list[SequenceResult]]) -> list[dict]:
    """Per dataset, the FITTED statistics on bins fitted to the values of all the datasets, for the plots."""
    out: list[dict] = [{} for _ in results]
    for key in sorted(FITTED):
        values = [[v for r in dataset for v in r.acc.values.get(key, [])] for dataset in results]
        bins = fitted_bins([v for vs in values for v in vs], HISTOGRAMS[key])
        for entry, vs in zip(out, values):
            if vs:
                entry[key] = as_dict(bins, bins.count(vs))
    return out


def _sequence(result: SequenceResult) -> dict:
    info = result.info
    return {"name": result.name, "frames": info["frames"], "resolutions": [f"{w}x{h}" for w, h in info["resolutions"]],
            "scene": info["scene"], "lighting": info["lighting"], "lighting_settings": info["lighting_settings"],
            "drones": info["drones"], "frames_without_drones": info["frames_without_drones"], **numbers(result.acc),
            "classes": classes(result.acc, info["drones"])}


def dataset_entry(name: str, role: str, dataset: Dataset, results: list[SequenceResult]) -> dict:
    merged = Accumulator()
    for result in results:  # always in sequence order: float sums come out the same for any --jobs
        merged.merge(result.acc)
    sequences = [_sequence(r) for r in results]
    labelled = [s for s in sequences if s["frames_without_drones"] is not None]
    summary = {
        "sequences": len(results),
        "frames": sum(s["frames"] for s in sequences),
        "resolutions": sorted({res for s in sequences for res in s["resolutions"]}),
        "drones": sum(d["class"] == DRONE for s in sequences for d in s["drones"]),
        "scenes": sorted({s["scene"] for s in sequences}),
        "lighting": sorted({s["lighting"] for s in sequences}),
        "drone_models": sorted({d["model"] for s in sequences for d in s["drones"]
                                if d["class"] == DRONE and d["model"] is not None}),
        "frames_without_drones": sum(len(s["frames_without_drones"]) for s in labelled) if labelled else None,
        **numbers(merged),
        "classes": classes(merged, [d for s in sequences for d in s["drones"]]),
    }
    entry = {"name": name, "role": role, "path": str(dataset.root), "layout": dataset.layout,
             "notes": list(dataset.notes), "summary": summary, "sequences": sequences,
             "histograms": histograms(merged), "natural": merged.natural.summary() if merged.natural.frames else None}
    entry["warnings"] = check(entry)
    return entry


def compare(dataset: dict, reference: dict) -> dict:
    """JSD (base 2) and EMD of every histogram the two have in common, on the shared fixed bins."""
    statistics, missing = {}, {dataset["name"]: [], reference["name"]: []}
    for key in [*HISTOGRAMS, COCO_KEY]:
        sides = [entry["histograms"].get(key) for entry in (dataset, reference)]
        if None in sides:
            if sides != [None, None]:
                missing[dataset["name"] if sides[0] is None else reference["name"]].append(key)
            continue
        p, q = (side["counts"] for side in sides)
        emd = wasserstein(p, q, HISTOGRAMS[key]) if key in HISTOGRAMS else None
        statistics[key] = {"jsd": jensen_shannon(p, q), "emd": emd, "emd_unit": sides[0]["unit"]}
    notes = [f"not compared, no data in {name}: {', '.join(keys)}" for name, keys in missing.items() if keys]
    both = dataset["natural"] and reference["natural"]
    return {"dataset": dataset["name"], "reference": reference["name"], "statistics": statistics, "notes": notes,
            "natural": natural.distance(dataset["natural"], reference["natural"]) if both else None}


def _names(datasets: list[Dataset]) -> list[str]:
    names = []
    for dataset in datasets:
        base = dataset.root.resolve().name or str(dataset.root)
        name, k = base, 2
        while name in names:
            name, k = f"{base} ({k})", k + 1
        names.append(name)
    return names


def build(datasets: list[Dataset], results: list[list[SequenceResult]], pass_name: str,
          natural_every: int = NATURAL_EVERY) -> dict:
    """The stats.json document; ``datasets[0]`` is the dataset, the others references."""
    entries = [
        dataset_entry(name, "dataset" if i == 0 else "reference", dataset, seq_results)
        for i, (name, dataset, seq_results) in enumerate(zip(_names(datasets), datasets, results))
    ]
    for entry, fitted in zip(entries, fitted_histograms(results)):
        entry["fitted_histograms"] = fitted
    return {
        "tool": "blendgen stats",
        "blendgen_version": __version__,
        "pass": pass_name,
        "natural_every": natural_every,
        "conventions": {
            "flow_direction": "degrees, atan2(-v, u): 0 = +x (right), counter-clockwise as seen on screen; "
                              f"pixels slower than {DIRECTION_MIN_SPEED:g} px/frame left out",
            "bins": "fixed (blendgen/stats/histograms.py); [a, b) except the last bin, which includes b; "
                    "'below'/'above' count finite values outside the edges; JSD and EMD use the in-range counts",
            "luminance": "CIE L* of sRGB pixels (Rec. 709 Y); ranges are the "
                         f"{LUMINANCE_RANGE[0]:g}th-{LUMINANCE_RANGE[1]:g}th percentiles, interpolated in 1-L* bins",
            "drones": "annotation statistics and drone pixels use visible drones (visible_pixels > 0), not birds; "
                      "COCO size by visible_pixels; 'classes' gives each object class's (drone, bird) own",
            "fitted_histograms": "the drone statistics on bins fitted to the data of this report's datasets, "
                                 "for its plots; compare reports on 'histograms'",
            "flow_viz_scale_px": f"per sequence, the speed at which its flow colour images saturate: {SCALE_RULE}",
            "natural": f"natural-image statistics of every {natural_every}th image of each sequence (its first "
                       "included): luma = Rec. 709 weights on the sRGB-encoded values (8-bit levels) for the power "
                       "spectrum (centred square crop of at most 256 px, Hann window), noise (Immerkaer) and edge "
                       "widths (10-90 % rise); L* for the gradient; contrast against a ring around each box, "
                       "Weber on linear luminance; see docs/statistics.md",
        },
        "datasets": entries,
        "comparisons": [compare(entries[0], reference) for reference in entries[1:]],
    }
