"""MPI-Sintel ``.cam`` camera: float32 tag 202021.25, then 9 float64 (3x3 intrinsics K) and 12 float64
(3x4 world->camera extrinsics N, OpenCV axes), row-major, little-endian, so that x ~ K N X."""

from __future__ import annotations

import os

import numpy as np

from blendgen.atomic import atomic_write
from blendgen.formats.flo import TAG, read_payload


def write_cam(path: str | os.PathLike, K: np.ndarray, world_from_camera: np.ndarray) -> None:
    """Write intrinsics K (3x3) and the inverse of the 4x4 ``world_from_camera`` pose."""
    K = np.asarray(K, dtype=float)
    pose = np.asarray(world_from_camera, dtype=float)
    if K.shape != (3, 3) or pose.shape != (4, 4):
        raise ValueError(f"need K (3,3) and world_from_camera (4,4), got {K.shape}, {pose.shape}")
    camera_from_world = np.linalg.inv(pose)[:3, :4]
    with atomic_write(path) as tmp, open(tmp, "wb") as f:
        f.write(np.array([TAG], "<f4").tobytes())
        f.write(K.astype("<f8").tobytes())
        f.write(camera_from_world.astype("<f8").tobytes())


def read_cam(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read a .cam file as (K 3x3, N 3x4 world->camera), float64."""
    with open(path, "rb") as f:
        if np.frombuffer(f.read(4), "<f4").tolist() != [TAG]:
            raise ValueError(f"{path}: not a Sintel .cam file")
        data = read_payload(f, "<f8", 21).astype(np.float64)
    return data[:9].reshape(3, 3), data[9:].reshape(3, 4)
