"""Middlebury flow colour coding: hue = direction on a 55-colour wheel (RY 15, YG 6, GC 4, CB 11,
BM 13, MR 6; flow to the right is red), saturation = speed / max radius; unknown flow is black."""

from __future__ import annotations

import os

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
    rad = np.hypot(u, v)
    if max_radius is None:
        max_radius = rad.max(initial=0.0)
    rad = rad / (max_radius if max_radius > 0 else 1.0)

    wheel = (color_wheel() / 255.0).astype(np.float32)
    n = len(wheel)
    angle = np.arctan2(-v, -u) / np.pi  # -1..1; +x (u > 0, v = 0) gives -1, the wheel's start
    pos = (angle + 1) / 2 * (n - 1)
    k0 = np.floor(pos).astype(int)
    k1 = (k0 + 1) % n
    frac = (pos - k0)[..., None]
    col = (1 - frac) * wheel[k0] + frac * wheel[k1]
    small = (rad <= 1)[..., None]
    col = np.where(small, 1 - rad[..., None] * (1 - col), col * 0.75)
    rgb = np.floor(255 * col).astype(np.uint8)
    rgb[unknown] = 0
    return rgb


def write_flow_viz(path: str | os.PathLike, flow: np.ndarray, max_radius: float | None = None) -> None:
    """Write the colour coding of flow (H,W,2) as an RGB PNG."""
    write_png_rgb(path, flow_to_color(flow, max_radius))
