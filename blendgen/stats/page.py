"""report.html: one page in sections (contents, warnings, summary, gallery, sequences, drones, plots,
natural-image statistics, comparisons, datasets), laid out for a 1280-px-wide window and up; no scripts,
images beside it."""

from __future__ import annotations

import html
import re

from blendgen.formats.flow_viz import SCALE_RULE
from blendgen.stats import text
from blendgen.stats.gallery import FOLDER, GallerySequence, MAX_SEQUENCES
from blendgen.stats.histograms import DEPTH_RANGE
from blendgen.stats.plots import SECTIONS, Rendered
from blendgen.stats.tables import (
    CLASS_HEADER, CONTRAST_HEADER, DRONE_HEADER, NATURAL_DISTANCE_HEADER, NATURAL_HEADER, SEQUENCE_HEADER, class_rows,
    comparison_rows, contrast_rows, drone_row, natural_distance_rows, natural_rows, sequence_row, summary_rows,
)

TILE_NAMES = {"image": "Image", "flow": "Flow to the next frame", "depth": "Depth", "masks": "Instance masks and boxes"}

STYLE = """
:root{--fg:#1f2328;--muted:#59636e;--line:#d1d9e0;--soft:#f6f8fa;--accent:#0969da}
*{box-sizing:border-box}
body{margin:0;color:var(--fg);background:#fff;font:14px/1.5 system-ui,-apple-system,"Segoe UI",Roboto,
"Helvetica Neue",Arial,sans-serif}
main{max-width:1240px;margin:0 auto;padding:24px 20px 64px}
a{color:var(--accent);text-decoration:none}a:hover{text-decoration:underline}
h1{font-size:26px;margin:0 0 2px}h2{font-size:20px;margin:40px 0 12px;padding-bottom:6px;
border-bottom:1px solid var(--line)}h3{font-size:16px;margin:28px 0 8px}h4{font-size:14px;margin:16px 0 6px}
.muted,figcaption,.legend{color:var(--muted)}
nav.contents{background:var(--soft);border:1px solid var(--line);border-radius:6px;padding:8px 20px;margin:16px 0}
nav.contents ol{margin:4px 0;padding-left:20px;columns:2}nav.contents ol ol{columns:1}
table{border-collapse:collapse;width:100%;margin:8px 0;font-size:13px;font-variant-numeric:tabular-nums}
.scroll{overflow-x:auto}
th,td{padding:4px 6px;border-bottom:1px solid var(--line);text-align:left;vertical-align:top;
overflow-wrap:break-word}td.path{overflow-wrap:anywhere}td.wide{min-width:10em}td.color{white-space:nowrap;font-size:12px}
th{background:var(--soft);font-weight:600}td.n{text-align:right}tbody tr:hover{background:#f0f6ff}
table.summary{width:auto;min-width:60%}table.summary th+th{text-align:right}
table.summary td:first-child{padding-right:32px}
ul.warnings,ul.notes{list-style:none;padding:0;margin:8px 0}
ul.warnings li{background:#fff8c5;border-left:4px solid #d4a72c;padding:6px 12px;margin:6px 0;border-radius:3px}
ul.notes li{background:var(--soft);border-left:4px solid var(--line);padding:6px 12px;margin:6px 0}
p.ok{background:#dafbe1;border-left:4px solid #2da44e;padding:6px 12px}
.legend{display:flex;flex-wrap:wrap;gap:8px 28px;align-items:center;font-size:12px;margin:4px 0 10px}
.legend img{vertical-align:middle;margin-right:6px}
.tiles{display:grid;grid-template-columns:64px repeat(4,minmax(0,1fr));gap:6px;align-items:start;font-size:12px}
.tiles .head{font-weight:600}.tiles .frame{color:var(--muted);padding-top:4px}
.tiles img{display:block;width:100%;height:auto;border:1px solid var(--line)}
.tiles.enlarged img{image-rendering:pixelated}
.tiles .missing{border:1px dashed var(--line);color:var(--muted);display:flex;align-items:center;
justify-content:center;text-align:center;padding:8px}
.swatch{display:inline-block;width:12px;height:12px;border-radius:2px;border:1px solid rgba(0,0,0,.35);
vertical-align:-2px;margin-right:4px}
.plots{display:grid;grid-template-columns:repeat(2,minmax(0,1fr));gap:20px 24px}
figure{margin:0}figure img{display:block;max-width:100%;height:auto}figcaption{font-size:12px;margin-top:2px}
dl.conventions{display:grid;grid-template-columns:160px minmax(0,1fr);gap:4px 16px;font-size:13px}
dl.conventions dt{font-weight:600}dl.conventions dd{margin:0;overflow-wrap:anywhere}
"""


def _e(value) -> str:
    return html.escape(str(value))


def _slug(*parts: str) -> str:
    return "-".join(re.sub(r"[^A-Za-z0-9_-]+", "-", p).strip("-") or "x" for p in parts)


def _numeric(value: str) -> bool:
    return bool(re.fullmatch(r"[-–\d.,%/ \[\]×]+", value)) and any(c.isdigit() for c in value)


def table(header, rows, css: str = "", swatch: int | None = None, path: int | None = None,
          wide: int | None = None) -> str:
    """An HTML table; numeric cells right-aligned; column ``swatch`` holds CSS colours shown as swatches,
    column ``path`` file paths (broken anywhere), column ``wide`` longer text (kept from narrowing)."""
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = []
    for row in rows:
        cells = []
        for i, value in enumerate(row):
            if i == swatch and value.startswith("#"):
                cells.append(f'<td class="color"><span class="swatch" style="background:{_e(value)}"></span>'
                             f"{_e(value)}</td>")
            elif i in (path, wide):
                cells.append(f'<td class="{"path" if i == path else "wide"}">{_e(value)}</td>')
            else:
                cells.append(f'<td class="n">{_e(value)}</td>' if _numeric(value) else f"<td>{_e(value)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (f'<div class="scroll"><table class="{css}"><thead><tr>{head}</tr></thead>'
            f'<tbody>{"".join(body)}</tbody></table></div>')


class Page:
    """Sections in order, each with an id and a contents entry (optionally with sub-entries)."""

    def __init__(self):
        self.parts: list[str] = []
        self.contents: list[tuple[str, str, list[tuple[str, str]]]] = []

    def section(self, anchor: str, title: str, body: str, sub: list[tuple[str, str]] | None = None) -> None:
        self.contents.append((anchor, title, sub or []))
        self.parts.append(f'<section id="{anchor}"><h2>{_e(title)}</h2>{body}</section>')

    def nav(self) -> str:
        items = []
        for anchor, title, sub in self.contents:
            inner = "".join(f'<li><a href="#{a}">{_e(t)}</a></li>' for a, t in sub)
            items.append(f'<li><a href="#{anchor}">{_e(title)}</a>' + (f"<ol>{inner}</ol>" if inner else "") + "</li>")
        return f'<nav class="contents" aria-label="Contents"><strong>Contents</strong><ol>{"".join(items)}</ol></nav>'


def _warnings(doc: dict) -> str:
    parts = []
    for entry in doc["datasets"]:
        title = f"<h4>{_e(entry['name'])} ({_e(entry['role'])})</h4>" if len(doc["datasets"]) > 1 else ""
        items = "".join(f'<li data-check="{_e(w["check"])}">{_e(w["message"])}</li>' for w in entry["warnings"])
        notes = "".join(f"<li>{_e(n[:1].upper() + n[1:])}.</li>" for n in entry["notes"])
        parts.append(title + (f'<ul class="warnings">{items}</ul>' if items else '<p class="ok">No warnings.</p>')
                     + (f'<ul class="notes">{notes}</ul>' if notes else ""))
    return "".join(parts)


def _summary(doc: dict) -> str:
    """The summary table, then one row per object class (drones, birds) of each dataset."""
    summary = table(["", *[e["name"] for e in doc["datasets"]]], summary_rows(doc["datasets"]), "summary")
    classes = class_rows(doc["datasets"])
    return summary + (f"<h3>Object classes</h3>{table(CLASS_HEADER, classes, 'classes')}" if classes else "")


def _tile(frame, kind: str, size: tuple[int, int]) -> str:
    path = frame.tiles.get(kind)
    if path is None:
        return (f'<div class="missing" style="aspect-ratio:{size[0]}/{size[1]}">'
                f'{_e(frame.notes.get(kind, "–"))}</div>')
    return f'<img src="{_e(path)}" alt="{_e(TILE_NAMES[kind])}, frame {frame.frame}">'


def _gallery_sequence(g: GallerySequence, anchor: str) -> str:
    legend = []
    if g.flow_scale is not None:
        legend.append(f'<span><img src="{FOLDER}/flow_wheel.png" width="48" height="48" alt="flow colour wheel">'
                      f"Flow: hue = direction, saturation = speed; full colour at <strong>"
                      f"{text.number(g.flow_scale)} px/frame</strong> (grey circle), darker beyond, black = unknown"
                      "</span>")
    if g.depth_range:
        near, far = g.depth_range
        legend.append(f'<span><img src="{FOLDER}/depth_colors.png" width="120" height="10" alt="depth colours">'
                      f"Depth: <strong>{text.number(near)} m</strong> (yellow) to <strong>{text.number(far)} m"
                      "</strong> (blue), log scale; white = no surface</span>")
    if g.drones:
        swatches = " ".join(f'<span class="swatch" style="background:{c}"></span>{_e(n)} ({_e(i)})'
                            for i, n, c in g.drones)
        legend.append(f"<span>Masks: {swatches}; boxes from the labels</span>")
    head = '<div></div>' + "".join(f'<div class="head">{_e(TILE_NAMES[k])}</div>' for k in TILE_NAMES)
    rows = "".join(f'<div class="frame">frame {f.frame}</div>' + "".join(_tile(f, k, g.size) for k in TILE_NAMES)
                   for f in g.frames)
    w, h = g.size
    video = f' · <a href="{_e(g.preview)}">preview video</a>' if g.preview else ""
    return (f'<h3 id="{anchor}">{_e(g.name)} <span class="muted">· {w}×{h} px{video}</span></h3>'
            f'<div class="legend">{"".join(legend)}</div>'
            f'<div class="tiles{" enlarged" if g.zoom > 1 else ""}">{head}{rows}</div>')


def _gallery(sequences: list[GallerySequence], total: int) -> tuple[str, list[tuple[str, str]]]:
    intro = ("<p>First, middle and last frame of each sequence, from the dataset's own files (training/clean or "
             "final, flow, depth, instance_masks, objects). Flow colours use one scale per sequence, the one of "
             f"training/flow_viz ({_e(SCALE_RULE)}); depth colours span the sequence's depth percentiles "
             f"{DEPTH_RANGE[0]:g} to {DEPTH_RANGE[1]:g}.</p>")
    if total > len(sequences):
        intro += (f'<p class="muted">{len(sequences)} of {total} sequences shown (at most {MAX_SEQUENCES}, '
                  "evenly spread).</p>")
    anchors = [(_slug("gallery", str(i), g.name), g.name) for i, g in enumerate(sequences)]
    body = "".join(_gallery_sequence(g, a) for g, (a, _) in zip(sequences, anchors))
    return intro + (body or "<p>No frames to show.</p>"), anchors


def _natural(doc: dict) -> str:
    """The natural-image section's text and tables (its plots follow)."""
    every = doc["natural_every"]
    intro = ("<p>Natural-image statistics of every "
             + (f"{every}th image of each sequence (its first included)" if every > 1 else "image")
             + ", for setting rendered frames beside real footage: the power spectrum and its slope, colour, "
             "saturation, noise level (Immerkaer's estimator), sharpness (10–90 % rise width of strong edges) and "
             "the contrast of labelled objects against a ring around their boxes (docs/statistics.md). Distances to "
             "each reference are in its comparison section.</p>")
    contrast = contrast_rows(doc["datasets"])
    return (intro + table(NATURAL_HEADER, natural_rows(doc["datasets"]), "natural")
            + (f"<h3>Object contrast</h3>{table(CONTRAST_HEADER, contrast, 'contrast')}" if contrast else ""))


def _plots(doc: dict, rendered: list[Rendered]) -> list[tuple[str, str, str]]:
    sections = []
    for key, title in SECTIONS.items():
        figures = [f'<figure id="plot-{p.name}">'
                   f'<img src="{p.name}.png" alt="{_e(p.title)}"><figcaption><strong>{_e(p.title)}.</strong> '
                   f"{_e(p.caption)}</figcaption></figure>" for p in rendered if p.section == key]
        if not figures:
            continue
        plots = f'<div class="plots">{"".join(figures)}</div>'
        if key == "natural":
            sections.append(("natural", title, _natural(doc) + plots))
        else:
            sections.append((f"plots-{key}", f"Plots: {title.lower()}", plots))
    return sections


def _comparison(comparison: dict) -> str:
    natural = natural_distance_rows(comparison)
    return ("<p>Jensen–Shannon divergence (base 2: 0 = identical, 1 = disjoint) and earth mover's distance "
            "(1-D Wasserstein on bin centres) per statistic, on the same fixed bins.</p>"
            + table(["Statistic", "JSD", "EMD", "EMD unit"], comparison_rows(comparison))
            + "".join(f'<p class="muted">{_e(n)}</p>' for n in comparison["notes"])
            + ("<h3>Natural-image statistics</h3><p>JSD and EMD of each histogram; the difference of the medians "
               "(noise, edge width, contrast), of the slopes of the mean spectra, and the RMS difference of the "
               "mean log10 power spectra over the fitted band.</p>"
               + table(NATURAL_DISTANCE_HEADER, natural_distance_rows(comparison)) if natural else ""))


def _datasets(doc: dict) -> str:
    rows = [(e["name"], e["role"], e["layout"], e["path"], "; ".join(e["notes"]) or text.NONE) for e in doc["datasets"]]
    conventions = "".join(f"<dt>{_e(text.words(k))}</dt><dd>{_e(v)}</dd>" for k, v in doc["conventions"].items())
    return (table(["Name", "Role", "Layout", "Path", "Notes"], rows, path=3)
            + f"<h3>Conventions</h3><dl class=\"conventions\">{conventions}</dl>"
            + "<p class=\"muted\">All numbers and histograms are in stats.json beside this page; its fixed bins "
              "make reports of different datasets comparable.</p>")


def render(doc: dict, rendered: list[Rendered], sequences: list[GallerySequence], total: int) -> str:
    datasets = doc["datasets"]
    main = datasets[0]
    page = Page()
    page.section("warnings", "Warnings", _warnings(doc))
    page.section("summary", "Summary", _summary(doc))
    body, anchors = _gallery(sequences, total)
    page.section("gallery", "Data gallery", body, anchors)
    for i, entry in enumerate(datasets):
        suffix = f" of {entry['name']}" if len(datasets) > 1 else ""
        page.section(_slug("sequences", str(i), entry["name"]), "Sequences" + suffix,
                     table(SEQUENCE_HEADER, [sequence_row(s) for s in entry["sequences"]], "sequences", wide=4))
    drones = [drone_row(s, d) for s in main["sequences"] for d in s["drones"]]
    if drones:
        page.section("drones", "Drones", "<p>One row per drone (and bird) and sequence, over the frames in "
                     "which it is visible (at least one mask pixel).</p>" + table(DRONE_HEADER, drones, "drones",
                                                                                swatch=3))
    for anchor, title, body in _plots(doc, rendered):
        page.section(anchor, title, body)
    for i, comparison in enumerate(doc["comparisons"], start=1):
        page.section(_slug("comparison", str(i), comparison["reference"]), f"Compared with {comparison['reference']}",
                     _comparison(comparison))
    page.section("datasets", "Datasets and conventions", _datasets(doc))
    header = (f"<h1>Dataset statistics: {_e(main['name'])}</h1>"
              f'<p class="muted">blendgen {_e(doc["blendgen_version"])} · image pass {_e(doc["pass"])} · '
              f'{_e(main["path"])}</p>')
    return ('<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>blendgen statistics: {_e(main['name'])}</title><style>{STYLE}</style></head>"
            f"<body><main>{header}{page.nav()}{''.join(page.parts)}</main></body></html>\n")
