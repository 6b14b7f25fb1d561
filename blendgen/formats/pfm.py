"""PFM: text header "Pf" (1 channel) or "PF" (3 channels, RGB), "W H", scale (negative = little-endian),
then float32 rows stored bottom-to-top. Arrays here are top-to-bottom, (H,W) or (H,W,3) RGB."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from blendgen.atomic import atomic_write

# Magic, width, height, scale, then exactly one whitespace byte before the raster.
_HEADER = re.compile(rb"(P[Ff])\s+(\d+)\s+(\d+)\s+([-+0-9.eE]+)\s")


def write_pfm(path: str | os.PathLike, array: np.ndarray) -> None:
    """Write a float image (H,W) or (H,W,3) little-endian."""
    array = np.asarray(array, dtype="<f4")
    if array.ndim == 2:
        magic = "Pf"
    elif array.ndim == 3 and array.shape[2] == 3:
        magic = "PF"
    else:
        raise ValueError(f"PFM needs (H,W) or (H,W,3), got {array.shape}")
    h, w = array.shape[:2]
    with atomic_write(path) as tmp, open(tmp, "wb") as f:
        f.write(f"{magic}\n{w} {h}\n-1.0\n".encode("ascii"))
        f.write(np.ascontiguousarray(array[::-1]).tobytes())


def read_pfm(path: str | os.PathLike) -> np.ndarray:
    """Read a PFM file as float32 (H,W) or (H,W,3), top row first."""
    data = Path(path).read_bytes()
    m = _HEADER.match(data)
    if m is None:
        raise ValueError(f"{path}: not a PFM file")
    channels = 3 if m[1] == b"PF" else 1
    w, h, scale = int(m[2]), int(m[3]), float(m[4])
    dtype = "<f4" if scale < 0 else ">f4"
    count = w * h * channels
    if len(data) - m.end() < 4 * count:
        raise ValueError(f"{path}: truncated PFM raster")
    raster = np.frombuffer(data, dtype, count=count, offset=m.end())
    shape = (h, w, 3) if channels == 3 else (h, w)
    return raster.reshape(shape)[::-1].astype(np.float32)
