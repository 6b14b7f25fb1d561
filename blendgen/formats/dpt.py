"""MPI-Sintel ``.dpt`` depth: float32 tag 202021.25, int32 width, int32 height, then float32 depth
(metres), row-major, top row first, little-endian. Infinity (background) is stored as is."""

from __future__ import annotations

import os

import numpy as np

from blendgen.atomic import atomic_write
from blendgen.formats.flo import read_payload, read_tagged_header, tagged_header


def write_dpt(path: str | os.PathLike, depth: np.ndarray) -> None:
    """Write depth (H,W) in metres."""
    depth = np.asarray(depth, dtype="<f4")
    if depth.ndim != 2:
        raise ValueError(f"depth must be (H,W), got {depth.shape}")
    h, w = depth.shape
    with atomic_write(path) as tmp, open(tmp, "wb") as f:
        f.write(tagged_header(w, h))
        f.write(depth.tobytes())


def read_dpt(path: str | os.PathLike) -> np.ndarray:
    """Read a .dpt file as (H,W) float32."""
    with open(path, "rb") as f:
        w, h = read_tagged_header(f)
        return read_payload(f, "<f4", w * h).reshape(h, w).astype(np.float32)
