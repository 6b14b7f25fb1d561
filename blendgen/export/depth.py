"""Planar and radial depth from Blender's Depth pass."""

from __future__ import annotations

import numpy as np

from blendgen.conventions import BACKGROUND_DEPTH


def background_mask(depth_pass: np.ndarray) -> np.ndarray:
    """World-background pixels: Blender stores ~1e10 there (inf once read by blendgen.exr)."""
    with np.errstate(invalid="ignore"):
        return ~np.isfinite(depth_pass) | (depth_pass >= BACKGROUND_DEPTH * 0.5)


def planar_depth(depth_pass: np.ndarray) -> np.ndarray:
    """Planar depth (H,W) float32 in metres, background = inf."""
    return np.where(background_mask(depth_pass), np.float32(np.inf), depth_pass).astype(np.float32)


def radial_depth(planar: np.ndarray, rays: np.ndarray) -> np.ndarray:
    """Distance to the camera centre (H,W) float32, background = inf; ``rays``: the pixel-centre rays (H,W,3)
    with z = 1 (Lens.rays)."""
    return (planar * np.linalg.norm(rays, axis=-1)).astype(np.float32)
