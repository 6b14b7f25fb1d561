"""Natural-image statistics of RGB frames, to set rendered images beside real footage: the radially
averaged power spectrum of the luma and its log-log slope, histograms of the colour channels, the
saturation and the L* gradient, a noise level (Immerkaer's estimator), a sharpness measure (the 10-90 %
rise width of strong edges) and, for labelled frames, the contrast of each object's box against a ring
around it, per class. Pure NumPy/OpenCV, no files:

    summary = natural.summarize(frames, boxes)          # frames: HxWx3 uint8 (0..255) or float (0..1)
    rows = natural.distance(summary, reference_summary)  # statistic -> {"jsd", "emd", "difference", "unit"}

``NaturalStatistics`` is the streaming form (``add`` a frame at a time, ``merge``, ``summary``), as
`blendgen stats` uses it. Every histogram is on the fixed bins of blendgen/stats/histograms.py.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import cv2
import numpy as np

from blendgen.conventions import srgb_to_linear
from blendgen.stats.histograms import (
    COLOR_CHANNEL, EDGE_WIDTH, IMAGE_GRADIENT, LSTAR_DIFFERENCE, NOISE_SIGMA, SATURATION, SPECTRUM_BAND,
    SPECTRUM_FREQUENCY, SPECTRUM_SLOPE, WEBER_CONTRAST, Bins, as_dict, jensen_shannon, percentile, wasserstein,
)

REC709 = np.array([0.2126, 0.7152, 0.0722])
CHANNELS = ("red", "green", "blue")
SPECTRUM_CROP = 256  # px: the spectrum of the centred square crop of at most this side
EDGE_REACH = 16  # px each side of an edge pixel searched for the ends of its rise (widths up to 32 px)
EDGES_PER_FRAME = 256  # the strongest edge pixels measured per frame and direction
EDGE_MIN_RISE = 16.0  # 8-bit levels: edges of less contrast are not measured
EDGE_FLAT = 0.02  # a rise ends where the slope falls to this share of its peak
EDGE_STRAIGHT = 0.3  # |cross gradient| / |gradient| at most: edges within 17° of the row (or column) direction
RING_SHARE = 0.5  # the ring around a box is this share of the box's geometric-mean side wide, at least 2 px
PEAK_PERCENTILES = (1.0, 99.0)  # the box luminance of the peak contrast: the one farther from the ring's mean
HISTOGRAM_BINS: dict[str, Bins] = {
    **{f"color_{c}": COLOR_CHANNEL for c in CHANNELS}, "saturation": SATURATION, "gradient": IMAGE_GRADIENT,
    "noise_sigma": NOISE_SIGMA, "edge_width": EDGE_WIDTH, "spectrum_slope": SPECTRUM_SLOPE,
}
CONTRAST_BINS: dict[str, Bins] = {"weber": WEBER_CONTRAST, "weber_peak": WEBER_CONTRAST,
                                  "lstar_difference": LSTAR_DIFFERENCE}
HISTOGRAMS_ORDER = tuple(HISTOGRAM_BINS.items())
# what each histogram's median is called in a summary
MEDIANS = {"noise_sigma": "noise_sigma_median", "edge_width": "edge_width_median"}


@dataclass(frozen=True)
class Box:
    """An object's box in pixels (x, y = top-left corner, edges on pixel edges) and its class name."""

    x: float
    y: float
    w: float
    h: float
    name: str


def _as_uint8_or_levels(rgb: np.ndarray) -> np.ndarray:
    """uint8 frames as they are; float frames (0..1) as float32 8-bit levels (0..255)."""
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"expected an HxWx3 RGB image, got shape {rgb.shape}")
    if rgb.dtype == np.uint8:
        return rgb
    return np.clip(rgb.astype(np.float32) * np.float32(255.0), 0.0, 255.0)


def _channel_sum(rgb: np.ndarray, weights, curve=None) -> np.ndarray:
    """(H,W) float64 sum over channels of weight * curve(level / 255); through a table for uint8."""
    if rgb.dtype == np.uint8:
        levels = np.arange(256) / 255.0
        tables = np.outer(weights, curve(levels) if curve else levels * 255.0)
        out = tables[0][rgb[..., 0]]
        out += tables[1][rgb[..., 1]]
        out += tables[2][rgb[..., 2]]
        return out
    values = curve(rgb / 255.0) if curve else rgb.astype(np.float64)
    return values[..., 0] * weights[0] + values[..., 1] * weights[1] + values[..., 2] * weights[2]


def linear_luminance(rgb: np.ndarray) -> np.ndarray:
    """Relative luminance Y (0..1, Rec. 709) of sRGB pixels."""
    return _channel_sum(_as_uint8_or_levels(rgb), REC709, srgb_to_linear)


def lstar_of_y(y: np.ndarray) -> np.ndarray:
    """CIE L* (0..100) of relative luminance Y."""
    f = np.cbrt(y)
    dark = y <= (6.0 / 29.0) ** 3
    f[dark] = y[dark] * (841.0 / 108.0) + 4.0 / 29.0  # the linear part: y / (3 (6/29)^2) + 4/29
    f *= 116.0
    f -= 16.0
    return f


def lstar(rgb: np.ndarray) -> np.ndarray:
    """CIE L* (0..100) of sRGB pixels (..., 3): sRGB -> linear -> relative luminance Y (Rec. 709) -> L*."""
    return lstar_of_y(linear_luminance(rgb))


def _from_levels(per_level: np.ndarray, bins: Bins, scale: float = 1.0) -> np.ndarray:
    """Bins counts (n + 2,) of values level * scale, given the count of each integer level."""
    return np.bincount(_bin_index(np.arange(len(per_level)) * scale, bins) + 1, per_level,
                       bins.n + 2).astype(np.int64)


def _level_counts(channel: np.ndarray) -> np.ndarray:
    return cv2.calcHist([np.ascontiguousarray(channel)], [0], None, [256], [0, 256]).ravel()


def color_counts(rgb: np.ndarray) -> list[np.ndarray]:
    """COLOR_CHANNEL counts of each channel."""
    if rgb.dtype != np.uint8:
        return [COLOR_CHANNEL.count(rgb[..., c]) for c in range(3)]
    return [_from_levels(_level_counts(rgb[..., c]), COLOR_CHANNEL) for c in range(3)]


def saturation_counts(rgb: np.ndarray) -> np.ndarray:
    """SATURATION counts of the HSV saturation (max - min) / max of the encoded values (0 for black);
    for uint8 OpenCV's, in steps of 1/255."""
    if rgb.dtype == np.uint8:
        return _from_levels(_level_counts(cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)[..., 1]), SATURATION, 1 / 255)
    high, low = rgb.max(axis=2), rgb.min(axis=2)
    return SATURATION.count(np.divide(high - low, high, out=np.zeros_like(high), where=high > 0))


def gradient_magnitude(lum: np.ndarray) -> np.ndarray:
    """Length of the forward-difference gradient of a (H,W) image, (H-1, W-1)."""
    return np.hypot(np.diff(lum, axis=1)[:-1, :], np.diff(lum, axis=0)[:, :-1])


def noise_sigma(luma: np.ndarray) -> float | None:
    """Immerkaer's fast noise estimate (1996): the mean absolute response to the mask
    [1 -2 1; -2 4 -2; 1 -2 1], which cancels any image that is (piecewise) linear along rows or columns,
    times sqrt(pi/2) / 6, is the sigma of additive Gaussian noise. Texture and edges add to it."""
    h, w = luma.shape
    if h < 3 or w < 3:
        return None
    second = np.array([1.0, -2.0, 1.0], np.float32)
    response = cv2.sepFilter2D(luma.astype(np.float32), cv2.CV_32F, second, second,
                               borderType=cv2.BORDER_ISOLATED)[1:-1, 1:-1]
    return float(math.sqrt(math.pi / 2.0) / 6.0 * np.mean(np.abs(response), dtype=np.float64))


def _hann(n: int) -> np.ndarray:
    return np.hanning(n + 2)[1:-1]  # no zero ends: every pixel of the crop counts


def radial_power(luma: np.ndarray) -> np.ndarray:
    """Mean power per SPECTRUM_FREQUENCY bin (NaN where the crop has no frequency) of the centred square
    crop (at most SPECTRUM_CROP px), mean removed and Hann-windowed; power in levels² (white noise of
    variance s² has power s² at every frequency)."""
    h, w = luma.shape
    n = min(h, w, SPECTRUM_CROP)
    top, left = (h - n) // 2, (w - n) // 2
    crop = luma[top:top + n, left:left + n].astype(np.float64)
    window = np.outer(_hann(n), _hann(n))
    crop = (crop - crop.mean()) * window
    power = np.abs(np.fft.rfft2(crop)) ** 2 / np.sum(window**2)
    fy, fx = np.fft.fftfreq(n), np.fft.rfftfreq(n)
    radius = np.hypot(fy[:, None], fx[None, :])
    weight = np.full(power.shape, 2.0)  # rfft2 holds one of each pair of conjugate frequencies ...
    weight[:, 0] = 1.0  # ... except on the columns that are their own conjugate
    if n % 2 == 0:
        weight[:, -1] = 1.0
    radius[0, 0] = 0.0  # DC: below the first bin, not counted
    index = _bin_index(radius, SPECTRUM_FREQUENCY)
    inside = (index >= 0) & (index < SPECTRUM_FREQUENCY.n)
    total = np.bincount(index[inside], (power * weight)[inside], SPECTRUM_FREQUENCY.n)
    count = np.bincount(index[inside], weight[inside], SPECTRUM_FREQUENCY.n)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / count, np.nan)


def _bin_index(values: np.ndarray, bins: Bins) -> np.ndarray:
    """Bin of each value, as Bins.count places it ([a, b), the last bin closed); -1 for none."""
    lo, hi = (math.log10(bins.lo), math.log10(bins.hi)) if bins.log else (bins.lo, bins.hi)
    with np.errstate(divide="ignore"):
        x = np.log10(values) if bins.log else values
    index = np.floor((x - lo) * (bins.n / (hi - lo)))
    index[x == hi] = bins.n - 1
    index[~np.isfinite(index)] = -1
    return index.astype(np.intp)


def spectrum_slope(log10_power: np.ndarray) -> float | None:
    """Least-squares slope of log10 power against log10 frequency over the bins centred in SPECTRUM_BAND;
    None with fewer than 3 such bins holding power."""
    centres = SPECTRUM_FREQUENCY.centres()
    use = (centres >= SPECTRUM_BAND[0]) & (centres <= SPECTRUM_BAND[1]) & np.isfinite(log10_power)
    if np.count_nonzero(use) < 3:
        return None
    return float(np.polyfit(np.log10(centres[use]), log10_power[use], 1)[0])


def _row_edge_widths(luma: np.ndarray) -> np.ndarray:
    """10-90 % rise widths (px) along rows of the strongest edges crossing them: pixels where the
    horizontal gradient peaks along the row and the vertical one is small. Each rise is followed both
    ways from its peak while the slope stays above EDGE_FLAT of the peak slope; its lowest and highest
    values set the 10 % and 90 % levels, found by linear interpolation between pixels."""
    h, w = luma.shape
    r = EDGE_REACH
    if w < 2 * r + 3 or h < 3:
        return np.empty(0)
    luma = luma.astype(np.float32)
    gx = np.zeros_like(luma)
    gy = np.zeros_like(luma)
    gx[:, 1:-1] = 0.5 * (luma[:, 2:] - luma[:, :-2])
    gy[1:-1, :] = 0.5 * (luma[2:, :] - luma[:-2, :])
    ax = np.abs(gx)
    here, left, right = ax[1:-1, r:w - r], ax[1:-1, r - 1:w - r - 1], ax[1:-1, r + 1:w - r + 1]
    peak = np.zeros_like(ax, dtype=bool)  # a peak along the row, steep enough, the cross gradient small
    peak[1:-1, r:w - r] = ((here >= left) & (here > right) & (np.abs(gy[1:-1, r:w - r]) <= EDGE_STRAIGHT * here)
                           & (here >= EDGE_MIN_RISE / (2 * r)))
    rows, cols = np.nonzero(peak)
    if rows.size == 0:
        return np.empty(0)
    strongest = np.argsort(-ax[rows, cols], kind="stable")[:EDGES_PER_FRAME]
    rows, cols = rows[strongest], cols[strongest]
    offsets = np.arange(-r, r + 1)
    profiles = luma[rows[:, None], cols[:, None] + offsets[None, :]].astype(np.float64)
    falling = gx[rows, cols] < 0
    profiles[falling] = profiles[falling, ::-1]  # every profile rises
    slope = np.diff(profiles, axis=1)  # slope[:, i] between samples i and i + 1; the peak is sample r
    rising = slope > EDGE_FLAT * np.abs(gx[rows, cols])[:, None]
    right = np.cumprod(rising[:, r:], axis=1).sum(axis=1)  # steps rising from the peak onwards
    left = np.cumprod(rising[:, :r][:, ::-1], axis=1).sum(axis=1)  # and back from it
    start, end = r - left, r + right
    lo, hi = profiles[np.arange(len(rows)), start], profiles[np.arange(len(rows)), end]
    keep = (hi - lo >= EDGE_MIN_RISE) & (left < r) & (right < r)  # whole rises of enough contrast only
    inside = (np.arange(2 * r + 1)[None, :] >= start[:, None]) & (np.arange(2 * r + 1)[None, :] <= end[:, None])

    def crossing(share: float) -> np.ndarray:
        level = lo + share * (hi - lo)
        below = np.count_nonzero(inside & (profiles < level[:, None]), axis=1)
        i = np.clip(start + below - 1, 0, 2 * r - 1)
        a, b = profiles[np.arange(len(rows)), i], profiles[np.arange(len(rows)), i + 1]
        return i + (level - a) / np.where(b > a, b - a, 1.0)

    return (crossing(0.9) - crossing(0.1))[keep]


def edge_widths(luma: np.ndarray) -> np.ndarray:
    """The 10-90 % rise widths (px) of a frame's strongest near-vertical and near-horizontal edges."""
    return np.concatenate([_row_edge_widths(luma), _row_edge_widths(np.ascontiguousarray(luma.T))])


def box_contrast(y: np.ndarray, lstar: np.ndarray, box: Box) -> dict | None:
    """Contrast of a box's pixels against a ring around it (RING_SHARE of its mean side wide, at least
    2 px, clipped to the frame): Weber contrast of the mean linear luminance, (Y_box - Y_ring) / Y_ring;
    its peak, with the box's 1st or 99th luminance percentile (whichever lies farther from the ring) for
    its mean, little diluted by a loose box (an object of 2 % of its pixels still sets it); and the
    difference of mean L*. None for an empty box or ring, or a black ring."""
    h, w = y.shape
    x0, y0 = max(int(math.floor(box.x)), 0), max(int(math.floor(box.y)), 0)
    x1, y1 = min(int(math.ceil(box.x + box.w)), w), min(int(math.ceil(box.y + box.h)), h)
    if x1 <= x0 or y1 <= y0:
        return None
    ring = max(2, round(RING_SHARE * math.sqrt((x1 - x0) * (y1 - y0))))
    X0, Y0, X1, Y1 = max(x0 - ring, 0), max(y0 - ring, 0), min(x1 + ring, w), min(y1 + ring, h)
    outer = np.ones((Y1 - Y0, X1 - X0), bool)
    outer[y0 - Y0:y1 - Y0, x0 - X0:x1 - X0] = False
    if not outer.any():
        return None
    inner_y, ring_y = y[y0:y1, x0:x1], y[Y0:Y1, X0:X1][outer]
    background = float(ring_y.mean())
    if background <= 1e-6:
        return None
    low, high = np.percentile(inner_y, PEAK_PERCENTILES)
    extreme = low if abs(low - background) >= abs(high - background) else high
    return {"weber": float(inner_y.mean()) / background - 1.0, "weber_peak": float(extreme) / background - 1.0,
            "lstar_difference": float(lstar[y0:y1, x0:x1].mean() - lstar[Y0:Y1, X0:X1][outer].mean())}


def _median(bins: Bins, counts: np.ndarray) -> float | None:
    return percentile(counts, bins, 50.0)


@dataclass
class NaturalStatistics:
    """Streaming accumulation over frames; merging is exact for counts and in call order for sums."""

    frames: int = 0
    hist: dict[str, np.ndarray] = field(default_factory=dict)
    log_power_sum: np.ndarray = field(default_factory=lambda: np.zeros(SPECTRUM_FREQUENCY.n))
    log_power_frames: np.ndarray = field(default_factory=lambda: np.zeros(SPECTRUM_FREQUENCY.n, np.int64))
    contrast: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)  # class -> key -> counts
    boxes: dict[str, int] = field(default_factory=dict)  # class -> boxes measured

    def _count(self, key: str, values, bins: Bins, into: dict) -> None:
        counts = bins.count(values)
        into[key] = into[key] + counts if key in into else counts

    def add(self, rgb: np.ndarray, boxes: Iterable[Box] = ()) -> None:
        """One frame (HxWx3, uint8 0..255 or float 0..1) and its objects' boxes."""
        rgb = _as_uint8_or_levels(rgb)
        luma8 = _channel_sum(rgb, REC709)  # luma: the signal a camera's processing and compression work on
        y = _channel_sum(rgb, REC709, srgb_to_linear)
        lum = lstar_of_y(y)
        self.frames += 1
        keys = [*(f"color_{name}" for name in CHANNELS), "saturation"]
        for key, counts in zip(keys, [*color_counts(rgb), saturation_counts(rgb)]):
            self.hist[key] = self.hist[key] + counts if key in self.hist else counts
        self._count("gradient", gradient_magnitude(lum), IMAGE_GRADIENT, self.hist)
        sigma = noise_sigma(luma8)
        self._count("noise_sigma", [] if sigma is None else [sigma], NOISE_SIGMA, self.hist)
        self._count("edge_width", edge_widths(luma8), EDGE_WIDTH, self.hist)
        with np.errstate(divide="ignore"):
            log_power = np.log10(radial_power(luma8))
        known = np.isfinite(log_power)
        self.log_power_sum[known] += log_power[known]
        self.log_power_frames += known
        slope = spectrum_slope(log_power)
        self._count("spectrum_slope", [] if slope is None else [slope], SPECTRUM_SLOPE, self.hist)
        for box in boxes:
            measured = box_contrast(y, lum, box)
            if measured is None:
                continue
            self.boxes[box.name] = self.boxes.get(box.name, 0) + 1
            into = self.contrast.setdefault(box.name, {})
            for key, bins in CONTRAST_BINS.items():
                self._count(key, [measured[key]], bins, into)

    def merge(self, other: NaturalStatistics) -> None:
        self.frames += other.frames
        for key, counts in other.hist.items():
            self.hist[key] = self.hist[key] + counts if key in self.hist else counts.copy()
        self.log_power_sum += other.log_power_sum
        self.log_power_frames += other.log_power_frames
        for name, hists in other.contrast.items():
            into = self.contrast.setdefault(name, {})
            for key, counts in hists.items():
                into[key] = into[key] + counts if key in into else counts.copy()
        for name, n in other.boxes.items():
            self.boxes[name] = self.boxes.get(name, 0) + n

    def summary(self) -> dict:
        """The JSON-ready summary (see docs/statistics.md, "Natural-image statistics")."""
        with np.errstate(invalid="ignore", divide="ignore"):
            mean_log = np.where(self.log_power_frames > 0, self.log_power_sum / self.log_power_frames, np.nan)
        hist = {key: self.hist.get(key, np.zeros(bins.n + 2, np.int64)) for key, bins in HISTOGRAMS_ORDER}
        contrast = {}
        for name in sorted(self.contrast):
            hists = self.contrast[name]
            contrast[name] = {"boxes": self.boxes[name],
                              **{f"{key}_median": _median(bins, hists[key]) for key, bins in CONTRAST_BINS.items()},
                              "histograms": {key: as_dict(bins, hists[key]) for key, bins in CONTRAST_BINS.items()}}
        return {
            "frames": self.frames,
            "spectrum": {"frequency": [float(f"{f:.6g}") for f in SPECTRUM_FREQUENCY.centres()],
                         "log10_power": [None if not np.isfinite(v) else float(f"{v:.6g}") for v in mean_log],
                         "unit": "cycles/px; log10 of levels²", "band": list(SPECTRUM_BAND)},
            "spectrum_slope": spectrum_slope(mean_log),
            "noise_sigma_median": _median(NOISE_SIGMA, hist["noise_sigma"]),
            "edges": int(hist["edge_width"][1:-1].sum()),
            "edge_width_median": _median(EDGE_WIDTH, hist["edge_width"]),
            "histograms": {key: as_dict(bins, hist[key]) for key, bins in HISTOGRAMS_ORDER},
            "contrast": contrast,
        }


def summarize(frames: Iterable[np.ndarray], boxes: Iterable[Iterable[Box]] | None = None) -> dict:
    """The summary of ``frames`` (HxWx3, uint8 or float 0..1), with each frame's boxes when given."""
    stats = NaturalStatistics()
    for frame, frame_boxes in zip(frames, boxes if boxes is not None else itertools.repeat(())):
        stats.add(frame, frame_boxes)
    return stats.summary()


def _compared(p: dict, q: dict, bins: Bins) -> dict:
    return {"jsd": jensen_shannon(p["counts"], q["counts"]), "emd": wasserstein(p["counts"], q["counts"], bins)}


def _difference(a, b) -> float | None:
    return None if a is None or b is None else a - b


def distance(a: dict, b: dict) -> dict:
    """Per statistic, how far summary ``a`` lies from summary ``b``: JSD (base 2) and EMD (in the unit) of
    each histogram, the difference a - b of the medians and slopes, and for the spectrum the RMS of the
    log10 power difference over SPECTRUM_BAND (decades). Statistics either lacks are left out."""
    out = {}
    for key, bins in HISTOGRAMS_ORDER:
        row = {**_compared(a["histograms"][key], b["histograms"][key], bins), "difference": None, "unit": bins.unit}
        if key in MEDIANS:
            row["difference"] = _difference(a[MEDIANS[key]], b[MEDIANS[key]])
        if row["jsd"] is not None:
            out[key] = row
    slope = _difference(a["spectrum_slope"], b["spectrum_slope"])
    if slope is not None:
        out["spectrum_slope_of_mean"] = {"jsd": None, "emd": None, "difference": slope, "unit": "slope"}
    centres = np.asarray(a["spectrum"]["frequency"])
    band = (centres >= SPECTRUM_BAND[0]) & (centres <= SPECTRUM_BAND[1])
    pairs = [(p, q) for p, q, use in zip(a["spectrum"]["log10_power"], b["spectrum"]["log10_power"], band)
             if use and p is not None and q is not None]
    if pairs:
        rms = math.sqrt(sum((p - q) ** 2 for p, q in pairs) / len(pairs))
        out["spectrum_log10_power"] = {"jsd": None, "emd": None, "difference": rms, "unit": "decades (RMS)"}
    for name in sorted(set(a["contrast"]) & set(b["contrast"])):
        for key, bins in CONTRAST_BINS.items():
            p, q = a["contrast"][name], b["contrast"][name]
            out[f"contrast_{name}_{key}"] = {**_compared(p["histograms"][key], q["histograms"][key], bins),
                                             "difference": _difference(p[f"{key}_median"], q[f"{key}_median"]),
                                             "unit": bins.unit}
    return out
