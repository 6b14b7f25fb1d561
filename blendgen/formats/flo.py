"""Middlebury ``.flo`` optical flow: float32 tag 202021.25 ("PIEH"), int32 width, int32 height,
then float32 (u, v) interleaved, row-major, top row first, little-endian. Unknown: |u| or |v| > 1e9."""

from __future__ import annotations

import os
from typing import BinaryIO

import numpy as np

from blendgen.atomic import atomic_write

TAG = 202021.25
UNKNOWN = 1e10  # written for unknown flow
UNKNOWN_THRESHOLD = 1e9  # readers treat |value| above this as unknown


def tagged_header(width: int, height: int) -> bytes:
    """The 12-byte header shared by .flo and Sintel .dpt: tag, width, height."""
    return np.array([TAG], "<f4").tobytes() + np.array([width, height], "<i4").tobytes()


def read_tagged_header(f: BinaryIO) -> tuple[int, int]:
    """Check the tag and return (width, height)."""
    raw = f.read(12)
    if len(raw) != 12 or np.frombuffer(raw[:4], "<f4")[0] != np.float32(TAG):
        raise ValueError(f"{getattr(f, 'name', 'file')}: not a PIEH-tagged file")
    width, height = (int(v) for v in np.frombuffer(raw[4:], "<i4"))
    return width, height


def write_tagged(path: str | os.PathLike, array: np.ndarray) -> None:
    """Write a float32 (H,W) or (H,W,C) image after the tag header (.flo, .dpt)."""
    h, w = array.shape[:2]
    with atomic_write(path) as tmp, open(tmp, "wb") as f:
        f.write(tagged_header(w, h))
        f.write(np.ascontiguousarray(array, dtype="<f4").tobytes())


def read_tagged(path: str | os.PathLike, channels: int) -> np.ndarray:
    """Read a tagged float32 image as (H,W) (one channel) or (H,W,C)."""
    with open(path, "rb") as f:
        w, h = read_tagged_header(f)
        data = read_payload(f, "<f4", w * h * channels).astype(np.float32)
    return data.reshape((h, w) if channels == 1 else (h, w, channels))


def read_payload(f: BinaryIO, dtype: str, count: int) -> np.ndarray:
    """Read exactly ``count`` values, failing on a truncated file."""
    data = np.frombuffer(f.read(), dtype)
    if data.size != count:
        raise ValueError(f"{getattr(f, 'name', 'file')}: expected {count} values, found {data.size}")
    return data


def finite_flow(flow: np.ndarray) -> np.ndarray:
    """(H,W) True where both flow components are finite (one pass over the array, not two)."""
    return np.isfinite(flow[..., 0] + flow[..., 1])


def write_flo(path: str | os.PathLike, flow: np.ndarray, invalid: np.ndarray | None = None) -> None:
    """Write flow (H,W,2) in pixels; ``invalid`` (H,W) bool and non-finite pixels become unknown."""
    flow = np.array(flow, dtype="<f4")
    if flow.ndim != 3 or flow.shape[2] != 2:
        raise ValueError(f"flow must be (H,W,2), got {flow.shape}")
    unknown = ~finite_flow(flow)
    if invalid is not None:
        unknown |= np.asarray(invalid, dtype=bool)
    flow[unknown] = UNKNOWN
    write_tagged(path, flow)


def read_flo(path: str | os.PathLike) -> np.ndarray:
    """Read a .flo file as (H,W,2) float32; unknown pixels are NaN (both components)."""
    flow = read_tagged(path, 2)
    flow[(np.abs(flow) > UNKNOWN_THRESHOLD).any(axis=-1)] = np.nan
    return flow
