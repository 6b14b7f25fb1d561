"""One PNG per statistic (matplotlib, Agg), drawn from the stats.json document: the dataset and every
reference overlaid on the same fixed bins, as frequencies (share of the in-range count per bin)."""

from __future__ import annotations

import io

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from blendgen.stats.histograms import COCO_CLASSES, COCO_LIMITS, LUMINANCE_RANGE
from blendgen.stats.summary import COCO_KEY, range_keys

# figure name -> (title, histogram keys drawn in it, log-frequency axis as in the Sintel papers)
FIGURES = {
    "flow_u": ("Horizontal flow u", ("flow_u",), True),
    "flow_v": ("Vertical flow v (image y down)", ("flow_v",), True),
    "flow_speed": ("Flow speed", ("flow_speed",), True),
    "flow_direction": ("Flow direction (0° = right, counter-clockwise on screen)", ("flow_direction",), True),
    "flow_du_dx": ("Flow derivative du/dx", ("flow_du_dx",), True),
    "flow_du_dy": ("Flow derivative du/dy", ("flow_du_dy",), True),
    "flow_dv_dx": ("Flow derivative dv/dx", ("flow_dv_dx",), True),
    "flow_dv_dy": ("Flow derivative dv/dy", ("flow_dv_dy",), True),
    "flow_speed_drone_vs_background": ("Flow speed: drone vs background pixels",
                                       ("flow_speed_drone", "flow_speed_background"), True),
    "luminance": ("Luminance (CIE L*)", ("luminance", "luminance_drone"), False),
    "image_gradient": ("Image gradient magnitude (L*)", ("image_gradient",), True),
    "depth": ("Depth", ("depth", "depth_drone"), False),
    "drone_distance": ("Drone distance", ("drone_distance",), False),
    "drone_box_area": ("Visible box area", ("drone_box_area",), False),
    "drone_box_share": ("Visible box area, share of the image", ("drone_box_share",), False),
    "drone_occlusion": ("Drone occlusion", ("drone_occlusion",), False),
    "drone_truncation": ("Drone truncation", ("drone_truncation",), False),
    "drone_relative_speed": ("Drone speed relative to the camera", ("drone_relative_speed",), False),
    "drones_visible_per_frame": ("Visible drones per frame", ("drones_visible_per_frame",), False),
    "drone_visible_share": ("Share of frames in which each drone is visible", ("drone_visible_share",), False),
}
CURVE_LABELS = {"luminance": "all pixels", "luminance_drone": "drone pixels", "depth": "all pixels",
                "depth_drone": "drone pixels", "flow_speed_drone": "drone pixels",
                "flow_speed_background": "background pixels"}


def _figure(width: float = 6.4, height: float = 3.6, layout: str | None = None) -> Figure:
    fig = Figure(figsize=(width, height), dpi=100, layout=layout)
    FigureCanvasAgg(fig)
    if layout is None:  # fixed margins: much faster than a layout engine
        fig.subplots_adjust(left=0.12, right=0.97, bottom=0.14, top=0.9)
    return fig


def _png(fig: Figure) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    return buffer.getvalue()


def _histogram_figure(doc: dict, title: str, keys: tuple[str, ...], log_y: bool) -> bytes | None:
    curves = [(i, entry, key, entry["histograms"][key]) for i, entry in enumerate(doc["datasets"])
              for key in keys if key in entry["histograms"]]
    curves = [c for c in curves if sum(c[3]["counts"])]
    if not curves:
        return None
    fig = _figure()
    ax = fig.subplots()
    log_x = curves[0][3]["scale"] == "log10"  # every curve of a figure has the same fixed bins
    for i, entry, key, hist in curves:
        edges, counts = np.asarray(hist["edges"]), np.asarray(hist["counts"], dtype=float)
        x = np.sqrt(edges[:-1] * edges[1:]) if log_x else (edges[:-1] + edges[1:]) / 2
        y = counts / counts.sum()
        if log_y:
            y[y == 0] = np.nan  # empty bins leave gaps on a log axis
        label = entry["name"] + (f": {CURVE_LABELS[key]}" if len(keys) > 1 else "")
        ax.plot(x, y, drawstyle="steps-mid", color=f"C{i}", linestyle="-" if key == keys[0] else "--", label=label)
    ax.set_xscale("log" if log_x else "linear")
    ax.set_xlabel(curves[0][3]["unit"])
    ax.set_yscale("log" if log_y else "linear")
    ax.set_ylabel("frequency")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    return _png(fig)


def _luminance_bars(doc: dict) -> bytes | None:
    panels = [(prefix, label) for prefix, label in (("luminance", "all pixels"), ("luminance_drone", "drone pixels"))
              if any(s[f"{prefix}_mean"] is not None for e in doc["datasets"] for s in e["sequences"])]
    if not panels:
        return None
    count = sum(len(e["sequences"]) for e in doc["datasets"])
    fig = _figure(max(6.4, 0.3 * count + 2), 3.2 * len(panels), layout="constrained")
    for ax, (prefix, label) in zip(fig.subplots(len(panels), 1, squeeze=False)[:, 0], panels):
        low, high = range_keys(prefix)
        # (mean, low, high, sequence, dataset index), sorted by mean
        bars = sorted((s[f"{prefix}_mean"], s[low], s[high], s["name"], i)
                      for i, e in enumerate(doc["datasets"]) for s in e["sequences"]
                      if s[f"{prefix}_mean"] is not None)
        ax.bar(range(len(bars)), [b[0] for b in bars], color=[f"C{b[4]}" for b in bars])
        ax.vlines(range(len(bars)), [b[1] for b in bars], [b[2] for b in bars], color="black", linewidth=1)
        ax.set_xticks(range(len(bars)), [b[3] for b in bars], rotation=60, ha="right", fontsize="small")
        ax.set_ylim(0, 100)
        ax.set_ylabel("L*")
        ax.set_title(f"Mean L* per sequence, {label} "
                     f"(lines: {LUMINANCE_RANGE[0]:g}th-{LUMINANCE_RANGE[1]:g}th percentile)", fontsize="medium")
        ax.legend(handles=[Patch(color=f"C{i}", label=e["name"]) for i, e in enumerate(doc["datasets"])],
                  fontsize="small", loc="upper left")
    return _png(fig)


def _coco_bars(doc: dict) -> bytes | None:
    entries = [(i, e) for i, e in enumerate(doc["datasets"]) if COCO_KEY in e["histograms"]]
    if not entries:
        return None
    fig = _figure()
    ax = fig.subplots()
    width = 0.8 / len(entries)
    for k, (i, entry) in enumerate(entries):
        hist = entry["histograms"][COCO_KEY]
        counts = np.asarray(hist["counts"], dtype=float)
        ax.bar(np.arange(len(counts)) + k * width, counts / counts.sum(), width, color=f"C{i}", label=entry["name"])
    labels = [f"{c} (< {limit} px)" for c, limit in zip(COCO_CLASSES, COCO_LIMITS)] + [COCO_CLASSES[-1]]
    ax.set_xticks(np.arange(len(labels)) + 0.4 - width / 2, labels)
    ax.set_ylabel("share of annotations")
    ax.set_title("COCO size classes (by visible pixel area)")
    ax.legend(fontsize="small")
    return _png(fig)


def render(doc: dict) -> dict[str, bytes]:
    """PNG bytes per figure name, for every statistic with data in at least one dataset."""
    pngs = {name: _histogram_figure(doc, *spec) for name, spec in FIGURES.items()}
    pngs["luminance_per_sequence"] = _luminance_bars(doc)
    pngs[COCO_KEY] = _coco_bars(doc)
    return {name: png for name, png in pngs.items() if png is not None}
