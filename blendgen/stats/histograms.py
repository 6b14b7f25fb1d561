"""Fixed histogram bins (so any two datasets are comparable) and the divergences between histograms.

Every histogram stores ``n + 2`` integer counts: index 0 counts values below the first edge, index
``n + 1`` values above the last edge, and 1..n the bins. Bins are half-open ``[a, b)`` except the
last, which includes its upper edge. Non-finite values are never counted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Bins:
    """``n`` equal bins from ``lo`` to ``hi``, equal on a log10 axis when ``log``."""

    lo: float
    hi: float
    n: int
    unit: str
    log: bool = False
    circular: bool = False
    integer: bool = False  # one bin per integer value

    def _axis(self) -> tuple[float, float]:
        return (math.log10(self.lo), math.log10(self.hi)) if self.log else (self.lo, self.hi)

    def edges(self) -> np.ndarray:
        lo, hi = self._axis()
        edges = np.linspace(lo, hi, self.n + 1)
        return 10.0**edges if self.log else edges

    def centres(self) -> np.ndarray:
        """Bin centres in the statistic's unit (geometric centres for log bins)."""
        lo, hi = self._axis()
        centres = lo + (np.arange(self.n) + 0.5) * ((hi - lo) / self.n)
        return 10.0**centres if self.log else centres

    def count(self, values) -> np.ndarray:
        """Counts (n + 2,) of the finite ``values``; for log bins values <= 0 count as below."""
        x = np.asarray(values).ravel()
        below = 0
        if self.log:
            below = int(np.count_nonzero(x <= 0))
            with np.errstate(divide="ignore", invalid="ignore"):
                x = np.log10(x)  # -inf / NaN for values <= 0: left out below, counted in ``below``
        lo, hi = self._axis()
        # position + 1, so that truncation to an integer is the floor and index 0 collects values below
        pos = np.subtract(x, lo, dtype=np.float64)
        pos *= self.n / (hi - lo)
        pos += 1.0
        unknown = ~np.isfinite(pos)
        np.clip(pos, 0, self.n + 1, out=pos)
        pos[unknown] = self.n + 2  # a discard bin
        counts = np.bincount(pos.astype(np.intp), minlength=self.n + 3)[: self.n + 2]
        top = int(np.count_nonzero(x == hi))  # the last bin includes its upper edge
        counts[self.n + 1] -= top
        counts[self.n] += top
        counts[0] += below
        return counts.astype(np.int64)


# Signed flow components u, v (px/frame): 1-px bins centred on the integers -200..200.
FLOW_COMPONENT = Bins(-200.5, 200.5, 401, "px/frame")
# Flow speed |(u, v)| (px/frame): 0.5-px bins from 0 to 200.
FLOW_SPEED = Bins(0.0, 200.0, 400, "px/frame")
# Flow direction atan2(-v, u) in degrees: 0 = right (+x), counter-clockwise on screen; 5-degree bins.
FLOW_DIRECTION = Bins(0.0, 360.0, 72, "degrees", circular=True)
# Pixels slower than this (px/frame) have no meaningful direction and are left out of FLOW_DIRECTION.
DIRECTION_MIN_SPEED = 0.1
# Spatial flow derivatives du/dx, du/dy, dv/dx, dv/dy (forward differences, px/frame per px):
# 0.1 bins centred on the multiples of 0.1 from -10 to 10.
FLOW_DERIVATIVE = Bins(-10.05, 10.05, 201, "px/frame per px")
# Speeds above which a pixel counts as fast (shares reported in the summary), px/frame.
FAST_FLOW = (10.0, 40.0)
# CIE L* luminance (sRGB -> linear -> Y (Rec. 709) -> L*): 1-unit bins from 0 to 100.
LUMINANCE = Bins(0.0, 100.0, 100, "L*")
# Luminance percentiles reported as the per-sequence range (interpolated in the LUMINANCE bins).
LUMINANCE_RANGE = (5.0, 95.0)
# Depth percentiles reported per sequence: the range of the report gallery's depth colours.
DEPTH_RANGE = (1.0, 99.0)
# Image gradient magnitude of L* (forward differences, L* per px): 0.5 bins from 0 to 150.
IMAGE_GRADIENT = Bins(0.0, 150.0, 300, "L* per px")
# Planar depth (m): 20 log bins per decade from 1 cm to 10 km.
DEPTH = Bins(0.01, 1e4, 120, "m", log=True)
# Drone distance to the camera (m): 0.5-m bins from 0 to 100.
DRONE_DISTANCE = Bins(0.0, 100.0, 200, "m")
# Visible box area (px): 10 log bins per decade from 1 px to 10^7 px.
BOX_AREA = Bins(1.0, 1e7, 70, "px", log=True)
# Visible box area as a share of the image (%): 10 log bins per decade from 10^-4 % to 100 %.
BOX_SHARE = Bins(1e-4, 100.0, 60, "% of image", log=True)
# Fractions 0..1 (occlusion, truncation, share of frames a drone is visible): 0.05 bins.
FRACTION = Bins(0.0, 1.0, 20, "fraction")
# Drone speed relative to the camera (m/s): 0.25 bins from 0 to 20.
RELATIVE_SPEED = Bins(0.0, 20.0, 80, "m/s")
# Number of visible drones in a frame: one bin per integer 0..20.
VISIBLE_PER_FRAME = Bins(-0.5, 20.5, 21, "drones", integer=True)
# COCO size classes by visible pixel area: small < 32^2, medium < 96^2, large otherwise.
COCO_CLASSES = ("small", "medium", "large")
COCO_LIMITS = (32**2, 96**2)

# Natural-image statistics (blendgen/stats/natural.py), on sampled frames:
# sRGB-encoded 8-bit value of each colour channel: 64 bins of 4 levels, 0-256.
COLOR_CHANNEL = Bins(0.0, 256.0, 64, "8-bit value")
# HSV saturation (max - min) / max of the encoded values: 50 bins of 0.02.
SATURATION = Bins(0.0, 1.0, 50, "saturation")
# Per-frame noise sigma (Immerkaer) of the luma, in 8-bit levels: 80 bins of 0.25, 0-20.
NOISE_SIGMA = Bins(0.0, 20.0, 80, "8-bit levels")
# 10-90 % rise width of strong edges, px: 80 bins of 0.25, 0-20.
EDGE_WIDTH = Bins(0.0, 20.0, 80, "px")
# Per-frame log-log slope of the radially averaged power spectrum: 60 bins of 0.1, -5 to 1.
SPECTRUM_SLOPE = Bins(-5.0, 1.0, 60, "slope")
# Radial frequency of the power spectrum, cycles/px: 4 log bins per octave from 1/256 to 1/2 (Nyquist).
SPECTRUM_FREQUENCY = Bins(1.0 / 256.0, 0.5, 28, "cycles/px", log=True)
# The frequencies the spectrum slope is fitted over (bin centres within), cycles/px: above the few lowest
# frequencies that the window and the crop size distort, below those that demosaicing, JPEG and
# resampling filters shape.
SPECTRUM_BAND = (1.0 / 32.0, 1.0 / 4.0)
# Object contrast against a ring around its box: Weber contrast (Y_box - Y_ring) / Y_ring of the mean
# linear luminance, 80 bins of 0.05 from -1 to 3; and the L* difference, 100 bins of 2 from -100 to 100.
WEBER_CONTRAST = Bins(-1.0, 3.0, 80, "Weber contrast")
LSTAR_DIFFERENCE = Bins(-100.0, 100.0, 100, "L*")

# Every histogram the report computes, by key.
HISTOGRAMS: dict[str, Bins] = {
    "flow_u": FLOW_COMPONENT,
    "flow_v": FLOW_COMPONENT,
    "flow_speed": FLOW_SPEED,
    "flow_direction": FLOW_DIRECTION,
    "flow_du_dx": FLOW_DERIVATIVE,
    "flow_du_dy": FLOW_DERIVATIVE,
    "flow_dv_dx": FLOW_DERIVATIVE,
    "flow_dv_dy": FLOW_DERIVATIVE,
    "flow_speed_drone": FLOW_SPEED,
    "flow_speed_background": FLOW_SPEED,
    "luminance": LUMINANCE,
    "luminance_drone": LUMINANCE,
    "image_gradient": IMAGE_GRADIENT,
    "depth": DEPTH,
    "depth_drone": DEPTH,
    "drone_distance": DRONE_DISTANCE,
    "drone_box_area": BOX_AREA,
    "drone_box_share": BOX_SHARE,
    "drone_occlusion": FRACTION,
    "drone_truncation": FRACTION,
    "drone_relative_speed": RELATIVE_SPEED,
    "drones_visible_per_frame": VISIBLE_PER_FRAME,
    "drone_visible_share": FRACTION,
}

# Statistics with one value per annotation, frame or drone: few enough to keep, and plotted on bins fitted
# to the data (fitted_bins); their HISTOGRAMS bins stay the ones to compare datasets on.
FITTED = frozenset({"drone_distance", "drone_box_area", "drone_box_share", "drone_occlusion", "drone_truncation",
                    "drone_relative_speed", "drones_visible_per_frame", "drone_visible_share"})


def _round(values: np.ndarray) -> list[float]:
    return [float(f"{v:.10g}") for v in values]


def as_dict(bins: Bins, counts: np.ndarray) -> dict:
    """A histogram as stats.json stores it: unit, scale, edges, in-range counts, below and above."""
    return {"unit": bins.unit, "scale": "log10" if bins.log else "linear", "edges": _round(bins.edges()),
            "counts": [int(c) for c in counts[1:-1]], "below": int(counts[0]), "above": int(counts[-1])}


def fitted_bins(values, like: Bins) -> Bins:
    """Bins spanning ``values`` with a margin, of the same kind as ``like`` (log, integer, unit) and within
    its range where the values are: Rice's rule of 2 n^(1/3) bins, 8 to 60. ``like`` when there are none."""
    x = np.asarray(values, dtype=np.float64)
    x = x[np.isfinite(x) & ((x > 0) if like.log else True)]
    if x.size == 0:
        return like
    lo, hi = float(x.min()), float(x.max())
    floor = like.lo if lo >= like.lo else -math.inf  # never beyond the fixed bins where the data is not
    ceiling = like.hi if hi <= like.hi else math.inf
    if like.integer:
        a, b = max(round(lo) - 1, math.ceil(floor)), min(round(hi) + 1, math.floor(ceiling))
        return Bins(a - 0.5, b + 0.5, b - a + 1, like.unit, integer=True)
    n = int(np.clip(np.ceil(2 * np.cbrt(x.size)), 8, 60))
    if like.log:
        a, b = math.log10(lo), math.log10(hi)
        pad = max(0.05 * (b - a), 0.15)
        return Bins(max(10 ** (a - pad), floor), min(10 ** (b + pad), ceiling), n, like.unit, log=True)
    pad = 0.05 * (hi - lo) or (0.5 * abs(lo) or 1.0)  # one value: a range around it
    return Bins(max(lo - pad, floor), min(hi + pad, ceiling), n, like.unit)


def coco_class(visible_pixels: float) -> int:
    """Index into COCO_CLASSES for an annotation's area."""
    return sum(visible_pixels >= limit for limit in COCO_LIMITS)


def percentile(counts: np.ndarray, bins: Bins, q: float) -> float | None:
    """The q-th percentile of the in-range counts (n + 2,), linear within a bin; None if empty."""
    inner = np.asarray(counts[1:-1], dtype=np.float64)
    total = inner.sum()
    if total == 0:
        return None
    cumulative = np.concatenate([[0.0], np.cumsum(inner)])
    target = q / 100.0 * total
    i = int(np.clip(np.searchsorted(cumulative, target, side="left"), 1, bins.n))
    edges = bins.edges()
    share = (target - cumulative[i - 1]) / inner[i - 1] if inner[i - 1] else 0.0
    return float(edges[i - 1] + share * (edges[i] - edges[i - 1]))


def _distribution(counts) -> np.ndarray | None:
    p = np.asarray(counts, dtype=np.float64)
    total = p.sum()
    return p / total if total > 0 else None


def jensen_shannon(p_counts, q_counts) -> float | None:
    """Jensen-Shannon divergence (base 2, 0..1) between two count vectors; None if one is empty."""
    p, q = _distribution(p_counts), _distribution(q_counts)
    if p is None or q is None:
        return None
    m = 0.5 * (p + q)

    def kl(a: np.ndarray) -> float:
        nz = a > 0
        return float(np.sum(a[nz] * np.log2(a[nz] / m[nz])))

    return max(0.0, 0.5 * kl(p) + 0.5 * kl(q))


def wasserstein(p_counts, q_counts, bins: Bins) -> float | None:
    """Earth mover's distance (1-D Wasserstein-1) between two binned distributions, in the bins'
    unit, with all mass at the bin centres; circular bins use the distance around the circle."""
    p, q = _distribution(p_counts), _distribution(q_counts)
    if p is None or q is None:
        return None
    gap = np.cumsum(p - q)
    if bins.circular:
        return float(np.sum(np.abs(gap - np.median(gap))) * (bins.hi - bins.lo) / bins.n)
    return float(np.sum(np.abs(gap[:-1]) * np.diff(bins.centres())))
