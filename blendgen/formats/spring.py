"""Spring benchmark (Mehl et al., CVPR 2023) files: ``.flo5`` flow and ``.dsp5`` disparity, HDF5 files
holding one gzip-5 dataset, ``flow`` (H,W,2) or ``disparity`` (H,W), float32, NaN = unknown; the same
layout Spring's own readers (``readFlo5Flow``, ``readDsp5Disp``) expect. Written without timestamps,
so the same values give the same bytes."""

from __future__ import annotations

import os

import h5py
import numpy as np

from blendgen.atomic import atomic_write


def _write(path: str | os.PathLike, key: str, array: np.ndarray) -> None:
    with atomic_write(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.create_dataset(key, data=array, compression="gzip", compression_opts=5, track_times=False)


def _read(path: str | os.PathLike, key: str) -> np.ndarray:
    with h5py.File(path, "r") as f:
        if key not in f:
            raise ValueError(f"{path}: no {key!r} dataset")
        return f[key][()]


def write_flo5(path: str | os.PathLike, flow: np.ndarray) -> None:
    """Write flow (H,W,2) in pixels; NaN = unknown."""
    flow = np.asarray(flow, dtype=np.float32)
    if flow.ndim != 3 or flow.shape[2] != 2:
        raise ValueError(f"flow must be (H,W,2), got {flow.shape}")
    _write(path, "flow", flow)


def read_flo5(path: str | os.PathLike) -> np.ndarray:
    return _read(path, "flow")


def write_dsp5(path: str | os.PathLike, disparity: np.ndarray) -> None:
    """Write disparity (H,W) in pixels; NaN = unknown."""
    disparity = np.asarray(disparity, dtype=np.float32)
    if disparity.ndim != 2:
        raise ValueError(f"disparity must be (H,W), got {disparity.shape}")
    _write(path, "disparity", disparity)


def read_dsp5(path: str | os.PathLike) -> np.ndarray:
    return _read(path, "disparity")
