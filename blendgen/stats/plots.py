"""The report's plots (matplotlib, Agg), drawn from the stats.json document: the dataset and every
reference overlaid as frequencies (share of the in-range count per bin). Axes follow the data: pixel
statistics on their fixed bins, shown over the bins that hold data; drone statistics on the bins fitted
to this report's data (``fitted_histograms``)."""

from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.ticker import FuncFormatter, LogLocator, MaxNLocator, NullFormatter

from blendgen.stats import text
from blendgen.stats.histograms import COCO_CLASSES, COCO_LIMITS, HISTOGRAMS, LUMINANCE_RANGE
from blendgen.stats.summary import COCO_KEY, range_keys

SECTIONS = {"flow": "Optical flow", "image": "Images", "depth": "Depth", "drones": "Drones"}
DPI = 150  # the page shows the plots at 2/3 of their pixel size: sharp on high-density screens
STYLE = {"font.size": 9, "axes.titlesize": 10, "axes.spines.top": False, "axes.spines.right": False,
         "axes.grid": True, "grid.alpha": 0.3, "legend.fontsize": 8, "legend.frameon": False}


@dataclass(frozen=True)
class Plot:
    name: str  # the PNG's stem
    section: str  # SECTIONS key
    title: str
    keys: tuple[str, ...]  # histograms drawn in it
    log_y: bool  # log-frequency axis, as in the Sintel papers
    about: str  # what it shows, for the caption


PLOTS = (
    Plot("flow_speed", "flow", "Flow speed", ("flow_speed",), True, "Length of the forward flow vector per pixel."),
    Plot("flow_direction", "flow", "Flow direction", ("flow_direction",), True,
         "Direction of motion on screen: 0° = right, 90° = up, counter-clockwise; pixels slower than 0.1 px/frame "
         "left out."),
    Plot("flow_u", "flow", "Horizontal flow u", ("flow_u",), True, "Signed horizontal component (+ = right)."),
    Plot("flow_v", "flow", "Vertical flow v", ("flow_v",), True, "Signed vertical component (+ = down, image y)."),
    Plot("flow_speed_drone_vs_background", "flow", "Flow speed on drone and background pixels",
         ("flow_speed_drone", "flow_speed_background"), True, "Drone pixels from the instance masks."),
    Plot("flow_du_dx", "flow", "Flow derivative du/dx", ("flow_du_dx",), True,
         "Forward difference of u between horizontal neighbours."),
    Plot("flow_du_dy", "flow", "Flow derivative du/dy", ("flow_du_dy",), True,
         "Forward difference of u between vertical neighbours."),
    Plot("flow_dv_dx", "flow", "Flow derivative dv/dx", ("flow_dv_dx",), True,
         "Forward difference of v between horizontal neighbours."),
    Plot("flow_dv_dy", "flow", "Flow derivative dv/dy", ("flow_dv_dy",), True,
         "Forward difference of v between vertical neighbours."),
    Plot("luminance", "image", "Luminance (CIE L*)", ("luminance", "luminance_drone"), False,
         "L* of every pixel and of drone pixels (sRGB → linear → Y, Rec. 709)."),
    Plot("image_gradient", "image", "Image gradient magnitude", ("image_gradient",), True,
         "Length of the L* gradient (forward differences)."),
    Plot("depth", "depth", "Depth", ("depth", "depth_drone"), False,
         "Planar depth of every pixel with a surface and of drone pixels (log axis)."),
    Plot("drone_box_area", "drones", "Visible box area", ("drone_box_area",), False,
         "Area of each visible box, w × h (log axis); dotted: COCO's small / medium / large limits (on mask "
         "pixels)."),
    Plot("drone_box_share", "drones", "Visible box area, share of the image", ("drone_box_share",), False,
         "Box area as a percentage of the image (log axis)."),
    Plot("drone_distance", "drones", "Drone distance", ("drone_distance",), False,
         "Distance from the camera to each visible drone."),
    Plot("drone_relative_speed", "drones", "Drone speed relative to the camera", ("drone_relative_speed",), False,
         "Speed of each visible drone in the camera frame."),
    Plot("drone_occlusion", "drones", "Drone occlusion", ("drone_occlusion",), False,
         "Hidden share of each visible drone's in-frame silhouette."),
    Plot("drone_truncation", "drones", "Drone truncation", ("drone_truncation",), False,
         "Share of each visible drone's silhouette outside the frame."),
    Plot("drones_visible_per_frame", "drones", "Visible drones per frame", ("drones_visible_per_frame",), False,
         "Number of drones with at least one visible pixel, per frame."),
    Plot("drone_visible_share", "drones", "Share of frames in which each drone is visible",
         ("drone_visible_share",), False, "One value per drone and sequence."),
)
CURVE_LABELS = {"luminance": "all pixels", "luminance_drone": "drone pixels", "depth": "all pixels",
                "depth_drone": "drone pixels", "flow_speed_drone": "drone pixels",
                "flow_speed_background": "background pixels"}


@dataclass(frozen=True)
class Rendered:
    name: str
    section: str
    title: str
    caption: str
    png: bytes


def _figure(width: float = 5.8, height: float = 3.2) -> Figure:
    fig = Figure(figsize=(width, height), dpi=DPI)
    FigureCanvasAgg(fig)
    fig.subplots_adjust(left=0.13, right=0.97, bottom=0.16, top=0.9)  # fixed: much faster than a layout engine
    return fig


def _png(fig: Figure) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    return buffer.getvalue()


def _curves(doc: dict, keys: tuple[str, ...]) -> list[tuple[int, dict, str, dict]]:
    """(dataset index, entry, key, histogram) to draw; fitted bins where the report has them."""
    curves = []
    for i, entry in enumerate(doc["datasets"]):
        for key in keys:
            hist = entry.get("fitted_histograms", {}).get(key) or entry["histograms"].get(key)
            if hist and sum(hist["counts"]):
                curves.append((i, entry, key, hist))
    return curves


def _data_limits(curves, log_x: bool, least: int = 6) -> tuple[float, float]:
    """The x range of the bins holding data in any curve (at least ``least`` bins), with a small margin."""
    lo, hi = np.inf, -np.inf
    for *_, hist in curves:
        edges, filled = hist["edges"], np.nonzero(hist["counts"])[0]
        first, last = filled[0], filled[-1] + 1
        grow = max(least - (last - first), 0)
        first = max(first - (grow + 1) // 2, 0)
        last = min(first + max(least, last - first), len(edges) - 1)
        lo, hi = min(lo, edges[first]), max(hi, edges[last])
    if log_x:
        margin = (hi / lo) ** 0.03
        return lo / margin, hi * margin
    margin = 0.03 * (hi - lo)
    return lo - margin, hi + margin


def _log_ticks(ax, lo: float, hi: float) -> None:
    """Plain numbers on a log axis (1, 2, 5 steps when it spans little)."""
    subs = (1.0, 2.0, 5.0) if hi / lo > 30 else (1.0, 1.5, 2.0, 3.0, 5.0, 7.0)
    ax.xaxis.set_major_locator(LogLocator(subs=subs if hi / lo < 1e3 else (1.0,)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: text.number(v)))
    ax.xaxis.set_minor_formatter(NullFormatter())


def _outside(doc: dict, keys: tuple[str, ...]) -> str:
    """Caption text for values outside the fixed bins (not drawn)."""
    parts = []
    for entry in doc["datasets"]:
        for key in keys:
            hist = entry["histograms"].get(key)
            if hist and key not in entry.get("fitted_histograms", {}) and hist["below"] + hist["above"]:
                parts.append(f"{entry['name']}, {text.words(key)}: {' and '.join(text.outside(hist))} {hist['unit']}")
    return f" Not drawn, outside the fixed bins: {'; '.join(parts)}." if parts else ""


def _histogram(doc: dict, plot: Plot) -> Rendered | None:
    curves = _curves(doc, plot.keys)
    if not curves:
        return None
    fig = _figure()
    ax = fig.subplots()
    log_x = curves[0][3]["scale"] == "log10"  # every curve of a plot has the same bins
    integer = HISTOGRAMS[plot.keys[0]].integer
    for k, (i, entry, key, hist) in enumerate(curves):
        edges, counts = np.asarray(hist["edges"]), np.asarray(hist["counts"], dtype=float)
        y = counts / counts.sum()
        if plot.log_y:
            y[y == 0] = np.nan  # empty bins leave gaps on a log axis
        label = entry["name"] + (f": {CURVE_LABELS[key]}" if len(plot.keys) > 1 else "")
        if integer:  # one bar per value
            width = 0.8 / len(curves)
            ax.bar(edges[:-1] + 0.1 + (k + 0.5) * width, y, width, color=f"C{i}", label=label)
            continue
        ax.stairs(y, edges, color=f"C{i}", linestyle="-" if key == plot.keys[0] else "--", label=label,
                  linewidth=1.3, fill=not plot.log_y and len(curves) == 1, alpha=1.0 if plot.log_y else 0.8)
    ax.set_xscale("log" if log_x else "linear")
    if plot.name != "flow_direction":
        ax.set_xlim(*_data_limits(curves, log_x))
    if log_x:
        _log_ticks(ax, *ax.get_xlim())
    if integer:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    if plot.name == "drone_box_area":
        for limit in COCO_LIMITS:
            ax.axvline(limit, color="0.4", linestyle=":", linewidth=1)
    ax.set_xlabel(curves[0][3]["unit"])
    ax.set_yscale("log" if plot.log_y else "linear")
    ax.set_ylabel("frequency (share of values)")
    ax.set_title(plot.title)
    ax.legend()
    fitted = any(key in entry.get("fitted_histograms", {}) for _, entry, key, _ in curves)
    bins = " Bins fitted to this report's data." if fitted else ""
    return Rendered(plot.name, plot.section, plot.title, plot.about + bins + _outside(doc, plot.keys), _png(fig))


def _luminance_bars(doc: dict) -> Rendered | None:
    panels = [(prefix, label) for prefix, label in (("luminance", "all pixels"), ("luminance_drone", "drone pixels"))
              if any(s[f"{prefix}_mean"] is not None for e in doc["datasets"] for s in e["sequences"])]
    if not panels:
        return None
    count = sum(len(e["sequences"]) for e in doc["datasets"])
    fig = Figure(figsize=(min(max(5.8, 0.3 * count + 2), 12), 2.8 * len(panels)), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    for ax, (prefix, label) in zip(fig.subplots(len(panels), 1, squeeze=False)[:, 0], panels):
        low, high = range_keys(prefix)
        # (mean, low, high, sequence, dataset index), sorted by mean
        bars = sorted((s[f"{prefix}_mean"], s[low], s[high], s["name"], i)
                      for i, e in enumerate(doc["datasets"]) for s in e["sequences"]
                      if s[f"{prefix}_mean"] is not None)
        ax.bar(range(len(bars)), [b[0] for b in bars], color=[f"C{b[4]}" for b in bars])
        ax.vlines(range(len(bars)), [b[1] for b in bars], [b[2] for b in bars], color="black", linewidth=1)
        ax.set_xticks(range(len(bars)), [b[3] for b in bars], rotation=60 if len(bars) > 6 else 0,
                      ha="right" if len(bars) > 6 else "center", fontsize="small")
        ax.set_ylim(0, 100)
        ax.set_ylabel("L*")
        ax.set_title(f"Mean L* per sequence, {label}", fontsize="medium")
        ax.legend(handles=[Patch(color=f"C{i}", label=e["name"]) for i, e in enumerate(doc["datasets"])],
                  loc="upper left")
    return Rendered("luminance_per_sequence", "image", "Luminance per sequence",
                    f"Mean L* per sequence, sorted; lines: {LUMINANCE_RANGE[0]:g}th–{LUMINANCE_RANGE[1]:g}th "
                    "percentile.", _png(fig))


def _coco_bars(doc: dict) -> Rendered | None:
    entries = [(i, e) for i, e in enumerate(doc["datasets"]) if COCO_KEY in e["histograms"]]
    if not entries:
        return None
    fig = _figure()
    ax = fig.subplots()
    width = 0.8 / len(entries)
    for k, (i, entry) in enumerate(entries):
        counts = np.asarray(entry["histograms"][COCO_KEY]["counts"], dtype=float)
        bars = ax.bar(np.arange(len(counts)) + k * width, counts / counts.sum(), width, color=f"C{i}",
                      label=entry["name"])
        ax.bar_label(bars, [text.number(c) for c in counts], fontsize="small")
    labels = [f"small\n< {COCO_LIMITS[0]} px", f"medium\n< {COCO_LIMITS[1]} px", f"large\n≥ {COCO_LIMITS[1]} px"]
    ax.set_xticks(np.arange(len(COCO_CLASSES)) + 0.4 - width / 2, labels)
    ax.set_ylim(0, 1.12)
    ax.set_ylabel("share of annotations")
    ax.set_title("COCO size classes")
    ax.legend()
    return Rendered(COCO_KEY, "drones", "COCO size classes",
                    "Visible annotations by COCO size class of their visible (mask) area; numbers: annotations.",
                    _png(fig))


def render(doc: dict) -> list[Rendered]:
    """Every plot with data in at least one dataset, in page order."""
    import matplotlib

    after = {"luminance": _luminance_bars, "drone_box_area": _coco_bars}  # bar charts, drawn after these
    plots = []
    with matplotlib.rc_context(STYLE):
        for plot in PLOTS:
            plots += [_histogram(doc, plot), after[plot.name](doc) if plot.name in after else None]
    return [p for p in plots if p is not None]
