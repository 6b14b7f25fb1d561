"""Middlebury flow colour coding: hue = direction on a 55-colour wheel (RY 15, YG 6, GC 4, CB 11,
BM 13, MR 6; flow to the right is red), saturation = speed / max radius; unknown flow is black.

A sequence's colour images share one scale (``FlowScale``), so the same motion has the same colour in
every frame: the smallest of 1, 2, 5 x 10^k px/frame that at least 99 % of the sequence's known
speeds do not exceed."""

from __future__ import annotations

import json
import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import cv2
import numpy as np

from blendgen.atomic import atomic_write
from blendgen.formats.flo import UNKNOWN_THRESHOLD, finite_flow, read_flo
from blendgen.formats.masks import write_png_rgb

SCALE_PERCENTILE = 99.0
SCALE_STEPS = np.array([m * 10.0**k for k in range(5) for m in (1, 2, 5)])  # 1 .. 50000 px/frame
SCALE_FILE = "scale.json"  # beside a sequence's colour images
SCALE_RULE = (f"the smallest of 1, 2, 5 x 10^k px/frame that at least {SCALE_PERCENTILE:g} % of the sequence's "
              "known forward-flow speeds do not exceed")

# (length, channel held at 255, channel ramped, ramp rises?) for RY, YG, GC, CB, BM, MR; 0=R 1=G 2=B.
_SEGMENTS = (
    (15, 0, 1, True), (6, 1, 0, False), (4, 1, 2, True), (11, 2, 1, False), (13, 2, 0, True), (6, 0, 2, False)
)


def color_wheel() -> np.ndarray:
    """The wheel as (55,3) float RGB in 0..255, starting at red and turning through yellow."""
    segments = []
    for n, held, ramped, rises in _SEGMENTS:
        step = np.floor(255 * np.arange(n) / n)
        seg = np.zeros((n, 3))
        seg[:, held] = 255
        seg[:, ramped] = step if rises else 255 - step
        segments.append(seg)
    return np.concatenate(segments)


_ANGLE_STEPS = 4096  # directions are looked up in a table: at most 2*pi/4096 rad off, below one colour level


def _direction_table() -> np.ndarray:
    """(4096,3) wheel colour (0..1) for directions theta = atan2(-v, -u) in [0, 2*pi), Middlebury's interpolation."""
    wheel = color_wheel() / 255.0
    n = len(wheel)
    theta = (np.arange(_ANGLE_STEPS) + 0.5) * (2 * np.pi / _ANGLE_STEPS)
    angle = np.where(theta < np.pi, theta, theta - 2 * np.pi) / np.pi  # -1..1; +x (u > 0) gives -1
    pos = (angle + 1) / 2 * (n - 1)
    k0 = np.floor(pos).astype(int)
    frac = (pos - k0)[:, None]
    return ((1 - frac) * wheel[k0] + frac * wheel[(k0 + 1) % n]).astype(np.float32)


_DIRECTIONS = _direction_table()


def unknown_flow(flow: np.ndarray) -> np.ndarray:
    """(H,W) True where flow is unknown: NaN, inf, or |u| or |v| > 1e9."""
    return ~finite_flow(flow) | (np.maximum(np.abs(flow[..., 0]), np.abs(flow[..., 1])) > UNKNOWN_THRESHOLD)


class FlowScale:
    """The colour scale of a sequence, from its flow frames one at a time: integer counts of speeds
    between the SCALE_STEPS, so it is streaming, exact and independent of the order of frames."""

    def __init__(self):
        self.counts = np.zeros(len(SCALE_STEPS) + 1, np.int64)  # [i]: speeds in (STEPS[i-1], STEPS[i]]

    def add_speeds(self, speed: np.ndarray) -> None:
        """Count speeds (px/frame); non-finite ones (unknown flow) are left out."""
        speed = np.asarray(speed).ravel()
        # NaN and inf sort above every step: counted in the last bin, then taken back out (faster than a mask)
        self.counts += np.bincount(np.searchsorted(SCALE_STEPS, speed, side="left"), minlength=len(SCALE_STEPS) + 1)
        self.counts[-1] -= np.count_nonzero(~np.isfinite(speed))

    def add(self, flow: np.ndarray) -> None:
        flow = np.asarray(flow, dtype=np.float32)
        self.add_speeds(np.hypot(flow[..., 0], flow[..., 1])[~unknown_flow(flow)])

    def merge(self, other: FlowScale) -> None:
        self.counts += other.counts

    def value(self) -> float:
        """px/frame shown at full saturation: the smallest step at or above the 99th-percentile speed
        (1 px/frame without known flow; the largest step when even that is exceeded)."""
        within = np.cumsum(self.counts[:-1])
        enough = np.nonzero(within >= SCALE_PERCENTILE / 100.0 * self.counts.sum())[0]
        return float(SCALE_STEPS[enough[0] if len(enough) else -1])


def flow_to_color(flow: np.ndarray, max_radius: float | None = None) -> np.ndarray:
    """Colour-code flow (H,W,2) as uint8 RGB (H,W,3).

    Speeds are divided by ``max_radius`` (default: the largest known speed); beyond 1 the colour
    is darkened to 75%. NaN, inf and |u| or |v| > 1e9 are unknown and shown black.
    """
    flow = np.asarray(flow, dtype=np.float32)
    if flow.ndim != 3 or flow.shape[2] != 2:
        raise ValueError(f"flow must be (H,W,2), got {flow.shape}")
    unknown = unknown_flow(flow)
    u = np.where(unknown, np.float32(0), flow[..., 0])
    v = np.where(unknown, np.float32(0), flow[..., 1])
    rad, theta = cv2.cartToPolar(-u, -v)  # theta in [0, 2*pi)
    if max_radius is None:
        max_radius = float(rad.max(initial=0.0))
    rad /= np.float32(max_radius if max_radius > 0 else 1.0)
    step = np.minimum((theta * np.float32(_ANGLE_STEPS / (2 * np.pi))).astype(np.intp), _ANGLE_STEPS - 1)
    col = _DIRECTIONS[step]
    small = (rad <= 1)[..., None]
    col = np.where(small, 1 - rad[..., None] * (1 - col), col * np.float32(0.75))
    rgb = (np.float32(255) * col).astype(np.uint8)  # truncation = floor for these non-negative values
    rgb[unknown] = 0
    return rgb


def write_flow_viz(path: str | os.PathLike, flow: np.ndarray, max_radius: float | None = None) -> None:
    """Write the colour coding of flow (H,W,2) as an RGB PNG."""
    write_png_rgb(path, flow_to_color(flow, max_radius))


def scale_document(scale: float) -> dict:
    """What SCALE_FILE holds: the scale and how it was chosen."""
    return {"scale_px_per_frame": scale, "rule": SCALE_RULE,
            "coding": "Middlebury colour wheel: hue = direction (right = red), saturation = speed / scale; "
                      "faster than the scale darkened to 75 %; unknown flow black"}


def write_sequence_flow_viz(frames: list[tuple[Path, Path]], scale: float) -> None:
    """Colour-code a sequence's .flo files, ``frames`` = [(flo path, png path)], on its one ``scale``
    (FlowScale.value over all of them), and write the scale to SCALE_FILE beside the first PNG."""
    if not frames:
        return
    with ThreadPoolExecutor(max_workers=len(os.sched_getaffinity(0))) as pool:
        list(pool.map(lambda pair: write_flow_viz(pair[1], read_flo(pair[0]), scale), frames))
    with atomic_write(Path(frames[0][1]).parent / SCALE_FILE) as tmp:
        tmp.write_text(json.dumps(scale_document(scale), indent=1) + "\n")


def wheel_legend(size: int = 96) -> np.ndarray:
    """(size,size,3) uint8: the colour coding of a disc of flows up to 1.25 times the scale (white
    outside), with a grey circle at the scale; for legends."""
    r = (np.arange(size) + 0.5 - size / 2) / (size / 2) * 1.25
    u, v = np.meshgrid(r, r)
    rgb = flow_to_color(np.dstack([u, v]), max_radius=1.0)
    radius = np.hypot(u, v)
    rgb[radius > 1.25] = 255
    rgb[np.abs(radius - 1.0) < 1.25 / size] = 128
    return rgb
