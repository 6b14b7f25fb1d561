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

SECTIONS = {"flow": "Optical flow", "image": "Images", "depth": "Depth", "drones": "Drones",
            "natural": "Natural-image statistics"}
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


LABELLED_BARS = 40  # bar plots name at most this many bars (every k-th beyond)


def _luminance_bars(doc: dict) -> list[Rendered]:
    """Mean L* per sequence, sorted, one plot for all pixels and one for drone pixels, each the size and
    font of every other plot (sequence names, rotated, below it)."""
    rendered = []
    for prefix, label, name in (("luminance", "all pixels", "luminance_per_sequence"),
                                ("luminance_drone", "drone pixels", "luminance_drone_per_sequence")):
        low, high = range_keys(prefix)
        # (mean, low, high, sequence, dataset index), sorted by mean
        bars = sorted((s[f"{prefix}_mean"], s[low], s[high], s["name"], i)
                      for i, e in enumerate(doc["datasets"]) for s in e["sequences"]
                      if s[f"{prefix}_mean"] is not None)
        if not bars:
            continue
        rotated = len(bars) > 6
        fig = _figure()
        if rotated:  # room for the names below the axes, which keep their size
            longest = min(max(len(b[3]) for b in bars), 24)
            extra = 0.07 * longest  # inches at the plots' tick font size
            fig.set_size_inches(5.8, 3.2 + extra)
            fig.subplots_adjust(bottom=(0.16 * 3.2 + extra) / (3.2 + extra), top=1 - 0.1 * 3.2 / (3.2 + extra))
        ax = fig.subplots()
        ax.bar(range(len(bars)), [b[0] for b in bars], color=[f"C{b[4]}" for b in bars])
        ax.vlines(range(len(bars)), [b[1] for b in bars], [b[2] for b in bars], color="black", linewidth=1)
        step = -(-len(bars) // LABELLED_BARS)
        ticks = range(0, len(bars), step)
        ax.set_xticks(ticks, [bars[k][3][:24] for k in ticks], rotation=90 if rotated else 0)
        ax.set_ylim(0, 100)
        ax.set_ylabel("L*")
        ax.set_title(f"Mean L* per sequence, {label}")
        ax.legend(handles=[Patch(color=f"C{i}", label=e["name"]) for i, e in enumerate(doc["datasets"])],
                  loc="upper left")
        caption = (f"Mean L* of {label} per sequence, sorted; lines: {LUMINANCE_RANGE[0]:g}th–"
                   f"{LUMINANCE_RANGE[1]:g}th percentile." + (f" One sequence in {step} named." if step > 1 else ""))
        rendered.append(Rendered(name, "image", f"Luminance per sequence, {label}", caption, _png(fig)))
    return rendered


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


# natural-image histograms (stats.json: datasets[].natural.histograms): PNG stem, title, key, about
NATURAL_PLOTS = (
    ("natural_color_red", "Red channel", "color_red", "sRGB-encoded 8-bit value of the red channel."),
    ("natural_color_green", "Green channel", "color_green", "sRGB-encoded 8-bit value of the green channel."),
    ("natural_color_blue", "Blue channel", "color_blue", "sRGB-encoded 8-bit value of the blue channel."),
    ("natural_saturation", "Saturation", "saturation", "HSV saturation (max − min) / max of the encoded values."),
    ("natural_noise_sigma", "Noise level", "noise_sigma",
     "Immerkaer's noise sigma of each measured frame's luma (texture adds to it)."),
    ("natural_edge_width", "Edge width", "edge_width",
     "10–90 % rise width of the strongest near-vertical and near-horizontal edges of each measured frame."),
    ("natural_spectrum_slope", "Power-spectrum slope per frame", "spectrum_slope",
     "Log-log slope of each measured frame's radially averaged power spectrum over the fitted band."),
)
CONTRAST_PLOTS = (
    ("weber_peak", "Object contrast against its ring (peak)",
     "Weber contrast of the box's 1st or 99th luminance percentile (whichever lies farther) against the mean of a "
     "ring around the box: -1 = black on any background, 0 = none."),
    ("weber", "Object contrast against its ring (mean)",
     "Weber contrast (Y_box − Y_ring) / Y_ring of the mean linear luminance of the box and of a ring around it; "
     "loose boxes dilute it."),
    ("lstar_difference", "Object L* against its ring", "Mean L* of the box minus mean L* of the ring around it."),
)
CLASS_STYLES = ("-", "--", ":", "-.")


def _stairs(name: str, title: str, about: str, curves: list[tuple[int, str, dict, str]]) -> Rendered | None:
    """A histogram plot of ``curves`` (dataset index, label, stats.json histogram, line style) as frequencies."""
    curves = [c for c in curves if sum(c[2]["counts"])]
    if not curves:
        return None
    fig = _figure()
    ax = fig.subplots()
    for i, label, hist, style in curves:
        counts = np.asarray(hist["counts"], dtype=float)
        ax.stairs(counts / counts.sum(), hist["edges"], color=f"C{i}", linestyle=style, label=label, linewidth=1.3)
    ax.set_xlim(*_data_limits([(hist,) for _, _, hist, _ in curves], False))
    ax.set_xlabel(curves[0][2]["unit"])
    ax.set_ylabel("frequency (share of values)")
    ax.set_title(title)
    ax.legend()
    return Rendered(name, "natural", title, about, _png(fig))


def _spectrum(doc: dict) -> Rendered | None:
    entries = [(i, e["natural"]) for i, e in enumerate(doc["datasets"]) if e["natural"]]
    if not entries:
        return None
    fig = _figure()
    ax = fig.subplots()
    band = entries[0][1]["spectrum"]["band"]
    ax.axvspan(*band, color="0.9", zorder=0)
    for i, natural in entries:
        power = np.array([np.nan if v is None else v for v in natural["spectrum"]["log10_power"]])
        known = np.isfinite(power)
        slope = natural["spectrum_slope"]
        label = doc["datasets"][i]["name"] + (f" (slope {text.number(slope, 3)})" if slope is not None else "")
        ax.plot(np.asarray(natural["spectrum"]["frequency"])[known], 10 ** power[known], color=f"C{i}",
                marker=".", linewidth=1.3, label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    _log_ticks(ax, *ax.get_xlim())
    ax.set_xlabel("spatial frequency (cycles/px)")
    ax.set_ylabel("power (8-bit levels²)")
    ax.set_title("Radially averaged power spectrum")
    ax.legend()
    return Rendered("natural_spectrum", "natural", "Radially averaged power spectrum",
                    "Of the luma (Rec. 709 weights on the encoded values) in the centred square crop of at most "
                    "256 px, mean removed, Hann-windowed; geometric mean over the measured frames. Shaded: the band "
                    f"{text.number(band[0], 3)}–{text.number(band[1], 3)} cycles/px the slope is fitted over.",
                    _png(fig))


def _natural(doc: dict) -> list[Rendered | None]:
    """The natural-image plots: the spectrum, the histograms, the contrast per class (line style)."""
    entries = [(i, e) for i, e in enumerate(doc["datasets"]) if e["natural"]]
    plots = [_spectrum(doc)]
    for name, title, key, about in NATURAL_PLOTS:
        plots.append(_stairs(name, title, about, [(i, e["name"], e["natural"]["histograms"][key], "-")
                                                   for i, e in entries]))
    classes = sorted({c for _, e in entries for c in e["natural"]["contrast"]})
    for key, title, about in CONTRAST_PLOTS:
        curves = [(i, f"{e['name']}: {c}", e["natural"]["contrast"][c]["histograms"][key],
                   CLASS_STYLES[classes.index(c) % len(CLASS_STYLES)])
                  for i, e in entries for c in e["natural"]["contrast"]]
        plots.append(_stairs(f"natural_contrast_{key}", title, about + " Line style: object class.", curves))
    return plots


def render(doc: dict) -> list[Rendered]:
    """Every plot with data in at least one dataset, in page order."""
    import matplotlib

    after = {"luminance": _luminance_bars, "drone_box_area": lambda d: [_coco_bars(d)]}  # bar charts after these
    plots = []
    with matplotlib.rc_context(STYLE):
        for plot in PLOTS:
            plots += [_histogram(doc, plot), *(after[plot.name](doc) if plot.name in after else [])]
        plots += _natural(doc)
    return [p for p in plots if p is not None]
