"""KITTI 2015 PNGs. Flow: 16-bit RGB, u = (R - 2^15)/64, v = (G - 2^15)/64, B = valid (1/0).
Disparity: 16-bit grey, d = value/256, 0 = invalid."""

from __future__ import annotations

import os

import numpy as np

from blendgen.formats.flo import finite_flow
from blendgen.formats.masks import read_png, write_png

FLOW_SCALE = 64.0
FLOW_OFFSET = 2.0**15
DISPARITY_SCALE = 256.0


def _valid_mask(values: np.ndarray, valid: np.ndarray | None) -> np.ndarray:
    finite = np.isfinite(values) if values.ndim == 2 else finite_flow(values)
    return finite if valid is None else finite & np.asarray(valid, dtype=bool)


def write_kitti_flow(path: str | os.PathLike, flow: np.ndarray, valid: np.ndarray | None = None) -> None:
    """Write flow (H,W,2); ``valid`` (H,W) bool defaults to the finite pixels. Values are rounded
    to 1/64 px and clipped to [-512, 512 - 1/64]; invalid pixels are written as (0, 0, 0)."""
    flow = np.asarray(flow, dtype=np.float32)
    if flow.ndim != 3 or flow.shape[2] != 2:
        raise ValueError(f"flow must be (H,W,2), got {flow.shape}")
    ok = _valid_mask(flow, valid)
    bgr = np.empty(flow.shape[:2] + (3,), dtype=np.uint16)  # OpenCV order: B = valid, G = v, R = u
    bgr[..., 0] = ok
    for channel, component in ((2, flow[..., 0]), (1, flow[..., 1])):
        # round before adding the offset: float32 is exact on the integers, not on 2^15 + fractions
        steps = np.rint(np.nan_to_num(component * np.float32(FLOW_SCALE), posinf=65535, neginf=-65535))
        bgr[..., channel] = np.clip(steps + np.float32(FLOW_OFFSET), 0, 65535) * ok
    write_png(path, bgr)


def read_kitti_flow(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read a KITTI flow PNG as (flow (H,W,2) float32 with NaN where invalid, valid (H,W) bool)."""
    bgr = read_png(path)
    if bgr.dtype != np.uint16 or bgr.ndim != 3 or bgr.shape[2] != 3:
        raise ValueError(f"{path}: not a 16-bit 3-channel KITTI flow PNG")
    valid = bgr[..., 0] > 0
    flow = (bgr[..., [2, 1]].astype(np.float32) - np.float32(FLOW_OFFSET)) / np.float32(FLOW_SCALE)
    flow[~valid] = np.nan
    return flow, valid


def write_kitti_disparity(
    path: str | os.PathLike, disparity: np.ndarray, valid: np.ndarray | None = None
) -> None:
    """Write disparity (H,W) px; ``valid`` defaults to finite positive pixels. Values are rounded
    to 1/256 px and clipped to [1/256, 65535/256] so that a valid pixel never reads as invalid."""
    disparity = np.asarray(disparity, dtype=np.float64)
    if disparity.ndim != 2:
        raise ValueError(f"disparity must be (H,W), got {disparity.shape}")
    if valid is None:
        valid = disparity > 0
    ok = _valid_mask(disparity, valid)
    coded = np.clip(np.rint(np.where(ok, disparity, 0.0) * DISPARITY_SCALE), 1, 65535)
    write_png(path, np.where(ok, coded, 0).astype(np.uint16))


def read_kitti_disparity(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read a KITTI disparity PNG as (disparity (H,W) float32 with NaN where invalid, valid bool)."""
    value = read_png(path)
    if value.dtype != np.uint16 or value.ndim != 2:
        raise ValueError(f"{path}: not a 16-bit single-channel KITTI disparity PNG")
    valid = value > 0
    disparity = value.astype(np.float32) / np.float32(DISPARITY_SCALE)
    disparity[~valid] = np.nan
    return disparity, valid
