"""Optical flow from the Vector pass and the background's rotation flow."""

from __future__ import annotations

import cv2
import numpy as np

from blendgen.conventions import flow_from_vector_pass
from blendgen.export.source import ExportError


def rotation_flow(K: np.ndarray, pose_from: np.ndarray, pose_to: np.ndarray,
                  width: int, height: int) -> np.ndarray:
    """Flow (H,W,2) float32 of points at infinite depth between two world_from_camera poses.

    Only the rotation matters at infinity: x' = K R_to^T R_from K^-1 x. Pixels whose ray ends
    up behind the second camera get NaN (unknown).
    """
    K = np.asarray(K, dtype=float)
    H = K @ pose_to[:3, :3].T @ pose_from[:3, :3] @ np.linalg.inv(K)
    x = np.arange(width, dtype=float)[None, :]
    y = np.arange(height, dtype=float)[:, None]
    den = H[2, 0] * x + (H[2, 1] * y + H[2, 2])
    behind = den <= 0
    np.reciprocal(den, out=den)  # in place: this runs twice per frame on full-size arrays
    u = H[0, 0] * x + (H[0, 1] * y + H[0, 2])
    u *= den
    u -= x
    v = H[1, 0] * x + (H[1, 1] * y + H[1, 2])
    v *= den
    v -= y
    flow = cv2.merge([u.astype(np.float32), v.astype(np.float32)])
    if behind.any():
        flow[behind] = np.nan
    return flow


def _with_background(flow, background, K, pose_from, pose_to):
    """Unknown (NaN) everywhere without a neighbouring frame; rotation flow on the background."""
    height, width = background.shape
    if pose_to is None:
        return np.full_like(flow, np.nan)
    if background.any():
        flow = np.where(background[..., None], rotation_flow(K, pose_from, pose_to, width, height), flow)
    return flow


def frame_flows(vector, background, K, pose, pose_prev=None, pose_next=None):
    """(forward, backward) flow (H,W,2) float32 of one frame; NaN = unknown.

    ``pose_prev`` / ``pose_next`` are the left camera's world_from_camera at t-1 / t+1, None at the
    sequence ends (so the first backward and the last forward flow are unknown, not zero).
    """
    if vector is None:
        raise ExportError("flow needs the Vector pass in the render EXRs")
    forward, backward = flow_from_vector_pass(vector)
    return (
        _with_background(forward, background, K, pose, pose_next),
        _with_background(backward, background, K, pose, pose_prev),
    )


def known_flow(flow: np.ndarray) -> np.ndarray:
    """(H,W) bool: both components finite (NaN and inf propagate through the sum)."""
    return np.isfinite(flow[..., 0] + flow[..., 1])
