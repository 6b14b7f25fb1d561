"""Write the report (stats.json, one PNG per statistic, a self-contained report.html) and format the
terminal summary table."""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

from blendgen.atomic import atomic_write
from blendgen.stats import plots
from blendgen.stats.histograms import COCO_CLASSES
from blendgen.stats.summary import range_keys

# (label, summary key or keys, format): "%" = share as a percentage, "n" = as is, else a float format
SUMMARY_ROWS = (
    ("sequences", ("sequences",), "n"),
    ("frames", ("frames",), "n"),
    ("resolutions", ("resolutions",), "n"),
    ("drones", ("drones",), "n"),
    ("annotations (visible drones)", ("annotations",), "n"),
    ("scenes", ("scenes",), "n"),
    ("lighting", ("lighting",), "n"),
    ("mean flow speed (px/frame)", ("flow_speed_mean",), ".2f"),
    ("pixels faster than 10 px/frame", ("flow_share_faster_than_10",), "%"),
    ("pixels faster than 40 px/frame", ("flow_share_faster_than_40",), "%"),
    ("mean flow speed, drone / background", ("flow_speed_mean_drone", "flow_speed_mean_background"), ".2f"),
    ("mean L* [5th, 95th pct]", ("luminance_mean", *range_keys("luminance")), ".1f"),
    ("mean L* of drone pixels [5th, 95th pct]", ("luminance_drone_mean", *range_keys("luminance_drone")), ".1f"),
    ("median depth (m)", ("depth_median",), ".2f"),
    ("mean drone distance (m)", ("drone_distance_mean",), ".2f"),
    ("mean box area (% of image)", ("drone_box_share_mean_percent",), ".3f"),
    ("mean relative speed (m/s)", ("drone_relative_speed_mean",), ".2f"),
    ("COCO small / medium / large", tuple(f"coco_{c}" for c in COCO_CLASSES), "n"),
)
TERMINAL_ROWS = ("sequences", "frames", "resolutions", "drones", "annotations (visible drones)",
                 "mean flow speed (px/frame)", "pixels faster than 10 px/frame", "pixels faster than 40 px/frame",
                 "mean L* [5th, 95th pct]", "mean L* of drone pixels [5th, 95th pct]", "mean drone distance (m)")
SEQUENCE_ROWS = ("frames", "resolutions", "scene", "lighting", "annotations", "flow_speed_mean",
                 "flow_share_faster_than_10", "flow_share_faster_than_40", "luminance_mean",
                 "luminance_drone_mean", "depth_median", "drone_distance_mean")


def _one(value, fmt: str) -> str:
    if value is None:
        return "-"
    if isinstance(value, list):
        return ", ".join(map(str, value)) or "-"
    if fmt == "%":
        return f"{100 * value:.2f}%"
    return str(value) if fmt == "n" or isinstance(value, (int, str)) else format(value, fmt)


def cell(summary: dict, keys: tuple[str, ...], fmt: str) -> str:
    """One summary-table cell: a value, "a / b", or "mean [low, high]"."""
    values = [_one(summary.get(k), fmt) for k in keys]
    if set(values) == {"-"}:
        return "-"
    if len(keys) == 3 and fmt != "n":
        return f"{values[0]} [{values[1]}, {values[2]}]"
    return " / ".join(values)


def _write(path: Path, data: bytes) -> None:
    with atomic_write(path) as tmp:
        tmp.write_bytes(data)


def _table(header: list[str], rows: list[list[str]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _comparison_rows(comparison: dict) -> list[list[str]]:
    return [[key, _one(s["jsd"], ".4f"), _one(s["emd"], ".4g"), s["emd_unit"] if s["emd"] is not None else ""]
            for key, s in comparison["statistics"].items()]


def render_html(doc: dict, pngs: dict[str, bytes]) -> str:
    datasets = doc["datasets"]
    parts = [f"<h1>blendgen statistics: {html.escape(datasets[0]['name'])}</h1>",
             f"<p>Image pass: {html.escape(doc['pass'])}. "
             + " ".join(html.escape(f"{k}: {v}.") for k, v in doc["conventions"].items()) + "</p>",
             "<h2>Datasets</h2>",
             _table(["name", "role", "layout", "path", "notes"],
                    [[e["name"], e["role"], e["layout"], e["path"], "; ".join(e["notes"]) or "-"] for e in datasets]),
             "<h2>Summary</h2>",
             _table(["", *[e["name"] for e in datasets]],
                    [[label, *[cell(e["summary"], keys, fmt) for e in datasets]] for label, keys, fmt in SUMMARY_ROWS])]
    for comparison in doc["comparisons"]:
        parts += [f"<h2>{html.escape(comparison['dataset'])} vs {html.escape(comparison['reference'])}</h2>",
                  "<p>Jensen-Shannon divergence (base 2, 0 = identical, 1 = disjoint) and earth mover's distance "
                  "(1-D Wasserstein on bin centres) per statistic, on the same fixed bins.</p>",
                  _table(["statistic", "JSD", "EMD", "EMD unit"], _comparison_rows(comparison)),
                  "".join(f"<p>{html.escape(n)}</p>" for n in comparison["notes"])]
    for entry in datasets:
        parts += [f"<h2>Sequences of {html.escape(entry['name'])}</h2>",
                  _table(["sequence", *SEQUENCE_ROWS],
                         [[s["name"], *[_one(s[k], "%" if "share" in k else ".2f") for k in SEQUENCE_ROWS]]
                          for s in entry["sequences"]])]
    parts.append("<h2>Plots</h2>")
    parts += [f'<figure><img alt="{name}" src="data:image/png;base64,{base64.b64encode(png).decode()}">'
              f"<figcaption>{name}.png</figcaption></figure>" for name, png in pngs.items()]
    style = ("body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;margin:1em 0}"
             "td,th{border:1px solid #bbb;padding:2px 6px;font-size:small;text-align:left}img{max-width:100%}")
    return (f'<!DOCTYPE html>\n<html><head><meta charset="utf-8"><title>blendgen statistics</title>'
            f"<style>{style}</style></head><body>{''.join(parts)}</body></html>\n")


def write_report(doc: dict, out_dir: Path) -> None:
    """stats.json, <statistic>.png and report.html in ``out_dir`` (each written atomically)."""
    _write(out_dir / "stats.json", (json.dumps(doc, indent=1, allow_nan=False) + "\n").encode())
    pngs = plots.render(doc)
    for name, png in pngs.items():
        _write(out_dir / f"{name}.png", png)
    _write(out_dir / "report.html", render_html(doc, pngs).encode())


def terminal_summary(doc: dict) -> str:
    """A short plain-text table: the summary per dataset, then JSD / EMD per compared statistic."""
    names = [e["name"] for e in doc["datasets"]]
    width = max(22, *(len(n) + 2 for n in names))
    rows = {label: (keys, fmt) for label, keys, fmt in SUMMARY_ROWS}
    lines = [f"{'':40}" + "".join(f"{n[:width - 2]:>{width}}" for n in names)]
    for label in TERMINAL_ROWS:
        keys, fmt = rows[label]
        lines.append(f"{label:40}" + "".join(f"{cell(e['summary'], keys, fmt)[:width - 2]:>{width}}"
                                             for e in doc["datasets"]))
    for comparison in doc["comparisons"]:
        lines += ["", f"{comparison['dataset']} vs {comparison['reference']}:",
                  f"{'statistic':40}{'JSD':>10}{'EMD':>12}"]
        lines += [f"{key:40}{jsd:>10}{emd:>12} {unit}" for key, jsd, emd, unit in _comparison_rows(comparison)]
        lines += comparison["notes"]
    return "\n".join(lines)
