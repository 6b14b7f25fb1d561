"""Write the report (stats.json, one PNG per plot, the gallery's PNGs, report.html linking them) and
format the terminal summary table."""

from __future__ import annotations

import json
from pathlib import Path

from blendgen.atomic import atomic_write
from blendgen.stats import gallery, page, plots
from blendgen.stats.tables import SUMMARY_ROWS, cell, comparison_rows, natural_distance_rows

TERMINAL_ROWS = ("Sequences", "Frames", "Resolutions (px)", "Drones (summed over sequences)",
                 "Visible drone annotations", "Mean flow speed (px/frame)", "Pixels faster than 10 px/frame",
                 "Pixels faster than 40 px/frame", "Mean L* [5th, 95th percentile]",
                 "Mean L* of drone pixels [5th, 95th percentile]", "Mean drone distance (m)")


def _write(path: Path, data: bytes) -> None:
    with atomic_write(path) as tmp:
        tmp.write_bytes(data)


def write_report(doc: dict, out_dir: Path) -> None:
    """stats.json, <plot>.png, gallery/ and report.html in ``out_dir`` (each file written atomically)."""
    _write(out_dir / "stats.json", (json.dumps(doc, indent=1, allow_nan=False) + "\n").encode())
    rendered = plots.render(doc)
    for plot in rendered:
        _write(out_dir / f"{plot.name}.png", plot.png)
    sequences, total = gallery.write_gallery(doc, out_dir)
    _write(out_dir / "report.html", page.render(doc, rendered, sequences, total).encode())


def terminal_summary(doc: dict) -> str:
    """A short plain-text table: the summary per dataset, then JSD / EMD per compared statistic."""
    names = [e["name"] for e in doc["datasets"]]
    width = max(22, *(len(n) + 2 for n in names))
    rows = {label: (keys, fmt) for label, keys, fmt in SUMMARY_ROWS}
    lines = [f"{'':48}" + "".join(f"{n[:width - 2]:>{width}}" for n in names)]
    for label in TERMINAL_ROWS:
        keys, fmt = rows[label]
        lines.append(f"{label:48}" + "".join(f"{cell(e['summary'], keys, fmt)[:width - 2]:>{width}}"
                                             for e in doc["datasets"]))
    for comparison in doc["comparisons"]:
        lines += ["", f"{comparison['dataset']} vs {comparison['reference']}:",
                  f"{'statistic':48}{'JSD':>10}{'EMD':>12}"]
        lines += [f"{key:48}{jsd:>10}{emd:>12} {unit}" for key, jsd, emd, unit in comparison_rows(comparison)]
        lines += comparison["notes"]
        if comparison["natural"]:
            lines += ["", f"{'natural-image statistic':48}{'JSD':>10}{'EMD':>12}{'difference':>12}"]
            lines += [f"{key:48}{jsd:>10}{emd:>12}{diff:>12} {unit}"
                      for key, jsd, emd, diff, unit in natural_distance_rows(comparison)]
    return "\n".join(lines)
