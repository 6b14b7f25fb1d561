"""Optical flow: from the Vector pass and the background's rotation flow (pinhole cameras), or by reprojecting
each pixel's surface point through the lens (a camera with a distorting ``camera.lens``, whose rays Cycles'
Vector pass does not follow)."""

from __future__ import annotations

import cv2
import numpy as np

from blendgen.conventions import flow_from_vector_pass
from blendgen.export.source import ExportError
from blendgen.lens import Lens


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


def reprojected_flow(depth: np.ndarray, objects: np.ndarray, lens: Lens, rays: np.ndarray, pose_from: np.ndarray,
                     pose_to: np.ndarray | None, motions: dict[int, np.ndarray]) -> np.ndarray:
    """Flow (H,W,2) float32 of every pixel's surface point to the camera ``pose_to``; NaN = unknown.

    The point is its planar depth along the pixel's ray (``rays``: Lens.rays, z = 1), moved with the part
    its Object Index names (``motions``: 4x4 world motions, missing = static), seen from ``pose_to`` and
    projected through ``lens``; background points lie at infinity along the ray (only the camera's rotation
    moves them). Unknown where ``pose_to`` is None (no such frame) or the point is not in front of that camera.
    """
    h, w = depth.shape
    if pose_to is None:
        return np.full((h, w, 2), np.nan, np.float32)
    to_inverse = np.linalg.inv(pose_to)
    static = to_inverse @ pose_from
    background = np.isinf(depth)
    points = rays * np.where(background, 0.0, depth)[..., None]
    moved = points @ static[:3, :3].T + static[:3, 3]
    moved[background] = rays[background] @ static[:3, :3].T  # a direction: the point at infinity
    for index in np.unique(objects[objects > 0]):
        motion = motions.get(int(index))
        if motion is not None:
            mask = (objects == index) & ~background
            part = to_inverse @ motion @ pose_from
            moved[mask] = points[mask] @ part[:3, :3].T + part[:3, 3]
    landed = lens.project(moved.reshape(-1, 3)).reshape(h, w, 2)
    grid = np.stack(np.meshgrid(np.arange(w, dtype=float), np.arange(h, dtype=float)), axis=-1)
    return (landed - grid).astype(np.float32)


def known_flow(flow: np.ndarray) -> np.ndarray:
    """(H,W) bool: both components finite (NaN and inf propagate through the sum)."""
    return np.isfinite(flow[..., 0] + flow[..., 1])
