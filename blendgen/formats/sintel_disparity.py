"""MPI-Sintel disparity PNG (8-bit RGB): R = floor(D/4), G = floor(D*2^6) mod 256,
B = floor(D*2^14) mod 256, so D = 4R + G/2^6 + B/2^14 (px, truncated to 2^-14); 0 = invalid."""

from __future__ import annotations

import os

import numpy as np

from blendgen.formats.masks import read_png_rgb, write_png

_STEPS = 2**14  # D is stored as the 24-bit integer floor(D * 2^14)


def write_sintel_disparity(path: str | os.PathLike, disparity: np.ndarray) -> None:
    """Write disparity (H,W) px; NaN, inf and values <= 0 become 0 (invalid), values >= 1024 saturate."""
    d = np.asarray(disparity)
    d = d.astype(np.result_type(d.dtype, np.float32), copy=False)  # float32 stays float32 (fast), float64 exact
    if d.ndim != 2:
        raise ValueError(f"disparity must be (H,W), got {d.shape}")
    d = np.where(np.isfinite(d) & (d > 0), d, 0)
    n = np.minimum(np.floor(d * _STEPS), 2**24 - 1).astype("<u4")  # scaling by 2^14 is exact
    # the little-endian bytes of n are (B, G, R, 0): OpenCV's BGR order as it is
    write_png(path, n.view(np.uint8).reshape(*n.shape, 4)[..., :3])


def read_sintel_disparity(path: str | os.PathLike) -> np.ndarray:
    """Read a Sintel disparity PNG as (H,W) float32 px (exact: every code fits float32)."""
    rgb = read_png_rgb(path).astype(np.int64)
    n = (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]
    return (n / _STEPS).astype(np.float32)
