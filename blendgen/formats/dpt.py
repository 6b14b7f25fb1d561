"""MPI-Sintel ``.dpt`` depth: float32 tag 202021.25, int32 width, int32 height, then float32 depth
(metres), row-major, top row first, little-endian. Infinity (background) is stored as is."""

from __future__ import annotations

import os

import numpy as np

from blendgen.formats.flo import read_tagged, write_tagged


def write_dpt(path: str | os.PathLike, depth: np.ndarray) -> None:
    """Write depth (H,W) in metres."""
    depth = np.asarray(depth, dtype="<f4")
    if depth.ndim != 2:
        raise ValueError(f"depth must be (H,W), got {depth.shape}")
    write_tagged(path, depth)


def read_dpt(path: str | os.PathLike) -> np.ndarray:
    """Read a .dpt file as (H,W) float32."""
    return read_tagged(path, 1)
