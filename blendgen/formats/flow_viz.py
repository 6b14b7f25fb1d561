"""Middlebury flow colour coding: hue = direction on a 55-colour wheel (RY 15, YG 6, GC 4, CB 11,
BM 13, MR 6; flow to the right is red), saturation = speed / max radius; unknown flow is black."""

from __future__ import annotations

import os

import cv2
import numpy as np

from blendgen.formats.flo import UNKNOWN_THRESHOLD, finite_flow
from blendgen.formats.masks import write_png_rgb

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


def flow_to_color(flow: np.ndarray, max_radius: float | None = None) -> np.ndarray:
    """Colour-code flow (H,W,2) as uint8 RGB (H,W,3).

    Speeds are divided by ``max_radius`` (default: the largest known speed); beyond 1 the colour
    is darkened to 75%. NaN, inf and |u| or |v| > 1e9 are unknown and shown black.
    """
    flow = np.asarray(flow, dtype=np.float32)
    if flow.ndim != 3 or flow.shape[2] != 2:
        raise ValueError(f"flow must be (H,W,2), got {flow.shape}")
    unknown = ~finite_flow(flow) | (np.maximum(np.abs(flow[..., 0]), np.abs(flow[..., 1])) > UNKNOWN_THRESHOLD)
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
