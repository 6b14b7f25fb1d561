"""Occlusion and out-of-frame masks from geometry (conventions, "Occlusion"): a z-test of each pixel's
moved surface point against the depth where it lands, for flow (t -> t+1 and t -> t-1) and stereo.

The surface point of a pixel is its depth along the pixel-centre ray (through the lens, if any), moved
rigidly with the part its Object Index names (or not at all: the static scene), seen from the other
camera: that gives its depth Z' there. Its flow says where it lands. It is occluded when Z' exceeds, by the relative
tolerance, the largest depth among the 2x2 pixel centres around the landing point: a surface that is
nearer than the point at all of them is in front of it (for a plane, 1/depth is affine across the image,
so the largest corner depth bounds the depth between them; within a pixel of an occluding edge a
neighbour may show the point's own surface, and the point is then not marked; through a distorting lens
the bound holds within a pixel's span, where the distortion is close to affine). Background points lie
at infinity: occluded wherever geometry covers all four neighbours.
"""

from __future__ import annotations

import numpy as np

from blendgen.conventions import OCCLUSION_TOLERANCE


def moved_depth(depth: np.ndarray, objects: np.ndarray, rays: np.ndarray, pose_from: np.ndarray,
                pose_to: np.ndarray, motions: dict[int, np.ndarray]) -> np.ndarray:
    """Depth (H,W) in the camera ``pose_to`` of every pixel's surface point moved with its object.

    ``rays`` (H,W,3) are the pixel-centre rays with z = 1 (Lens.rays: the surface point is depth * ray).
    ``motions`` maps Object Index values to 4x4 world motions (missing: static). Background points
    give +inf in front of that camera and -inf behind it; points behind it give depths <= 0.
    """
    to_from = np.linalg.inv(pose_to)
    # depth there = row 2 of (camera there <- camera here) applied to depth * ray: affine in depth
    row = (to_from @ pose_from)[2]
    slope = (rays @ row[:3]).astype(np.float32)
    with np.errstate(invalid="ignore"):
        z = depth * slope + np.float32(row[3])
    background = np.isinf(depth)
    z[background] = np.where(slope[background] > 0, np.inf, -np.inf)
    for index in np.unique(objects[objects > 0]):
        motion = motions.get(int(index))
        if motion is None:
            continue
        ys, xs = np.nonzero((objects == index) & ~background)
        row = (to_from @ motion @ pose_from)[2]
        z[ys, xs] = depth[ys, xs] * (rays[ys, xs] @ row[:3]) + row[3]
    return z


def _largest_neighbour(depth: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Largest depth among the pixel centres around the points (x, y) (arrays that broadcast): floor and
    ceil of each coordinate (one centre per axis where it is an integer), clamped to the image."""
    h, w = depth.shape
    flat = depth.reshape(-1)
    x, y = np.clip(x, 0, w - 1), np.clip(y, 0, h - 1)  # then floor is truncation
    x0, y0 = x.astype(np.int32), y.astype(np.int32)
    x1, y1 = x0 + (x > x0), (y0 + (y > y0)) * w
    y0 *= w
    return np.maximum(np.maximum(flat.take(y0 + x0), flat.take(y0 + x1)),
                      np.maximum(flat.take(y1 + x0), flat.take(y1 + x1)))


def _behind(z: np.ndarray, nearest_there: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        return z > nearest_there * np.float32(1.0 + OCCLUSION_TOLERANCE)  # inf > inf is False


def flow_occlusions(flow: np.ndarray, z_there: np.ndarray, depth_there: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(occluded, out of frame) (H,W) bool for ``flow`` to another frame whose depth is ``depth_there``;
    ``z_there`` = moved_depth(...) of this frame's points. Pixels with unknown flow are in neither."""
    h, w = z_there.shape
    known = np.isfinite(flow[..., 0] + flow[..., 1])
    x = np.arange(w, dtype=np.float32)[None, :] + np.where(known, flow[..., 0], 0)
    y = np.arange(h, dtype=np.float32)[:, None] + np.where(known, flow[..., 1], 0)
    outside = (x < -0.5) | (x > w - 0.5) | (y < -0.5) | (y > h - 0.5) | (z_there <= 0)
    out = known & outside
    occluded = known & ~outside & _behind(z_there, _largest_neighbour(depth_there, x, y))
    return occluded, out


def stereo_occlusions(depth_left: np.ndarray, depth_right: np.ndarray, focal_px: float,
                      baseline: float) -> tuple[np.ndarray, np.ndarray]:
    """(occluded, out of frame) (H,W) bool of the left pixels in the right view of a rectified pair:
    a left pixel x at depth Z appears at x - f B / Z on the same row, at the same depth."""
    h, w = depth_left.shape
    with np.errstate(divide="ignore"):
        x = np.arange(w, dtype=np.float32)[None, :] - np.float32(focal_px * baseline) / depth_left  # 1/inf = 0
    out = x < -0.5
    occluded = ~out & _behind(depth_left, _largest_neighbour(depth_right, x, np.arange(h)[:, None]))
    return occluded, out
