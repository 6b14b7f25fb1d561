"""Geometry conventions, written once. Every stage and exporter uses these.

Image coordinates
    x right, y down, origin at the top-left corner; pixel centres at *integer* coordinates
    (OpenCV/KITTI/Sintel style): array element ``img[r, c]`` is the point (x=c, y=r).
    The principal point of a centred camera is therefore ((W-1)/2, (H-1)/2).
Camera frame
    OpenCV axes: x right, y down, z forward (along the optical axis), metres.
    Blender cameras look down their local -Z with +Y up, so
    ``R_world_from_cv = R_world_from_blender @ diag(1, -1, -1)``.
Poses
    4x4 ``world_from_camera`` / ``world_from_body`` matrices (column vectors, metres).
    World frame is Blender's: z up.
Frames
    Numbered from 1, as in MPI Sintel; files are ``frame_0001.*``.
Boxes
    ``[x, y, w, h]`` in pixel-edge coordinates: pixel column c spans [c, c+1], so mask columns a..b give
    x = a, w = b - a + 1. MOTChallenge and VisDrone rows count pixels from 1 (their top-left pixel is
    (1, 1)): ``one_based_box`` gives their left = x + 1, top = y + 1.
Flow
    Forward flow at frame t: displacement (px) of each pixel's surface point from t to t+1.
    Backward flow at frame t: displacement from t to t-1.
Depth
    Planar depth: distance along the optical axis (z of the OpenCV camera frame), metres.
    Radial depth: Euclidean distance from the camera centre. Background (world) = +inf.
Disparity
    Left view is the reference: d = f * B / Z (px), the right image point is x_right = x_left - d.
Images
    8-bit PNGs are sRGB-encoded (Blender's Standard view transform); EXR Combined is linear.
Point samples
    Every ground-truth value of a pixel is the value at its centre: one ray through the centre gives
    its flow, depth and object together. Super-resolved ground truth (``supersample`` k) samples the
    centres of a k x k grid of sub-pixels: sub-pixel j of pixel c lies at x = c + (j + 0.5) / k - 0.5,
    so for odd k the central sub-pixel is the pixel centre. Super-resolved values are in pixels of
    the standard resolution.
Occlusion
    A pixel's surface point is occluded at t+1 when, moved with its object to t+1, it lies more than
    OCCLUSION_TOLERANCE (relative) behind every surface seen in the 2x2 pixels around where it lands;
    out of frame when it lands outside the image (or behind the camera). Stereo: the same test in the
    right view at x - d on the same row.
Parts
    Each pixel's part label is PART_NONE (not a drone or bird), PART_BODY (any part that is not a
    propeller or a wing), PART_PROPELLER or PART_WING (a bird's flapping wing parts).
"""

from __future__ import annotations

import numpy as np

FRAME_START = 1
BLENDER_TO_OPENCV = np.diag([1.0, -1.0, -1.0])

# Blender's Depth pass stores this (or more) for the world background.
BACKGROUND_DEPTH = 1e9

OCCLUSION_TOLERANCE = 1e-3  # relative depth margin of the occlusion z-test
PART_NONE, PART_BODY, PART_PROPELLER, PART_WING = 0, 1, 2, 3


def srgb_to_linear(v: np.ndarray) -> np.ndarray:
    """sRGB-encoded values in 0..1 -> linear light (IEC 61966-2-1)."""
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(v: np.ndarray) -> np.ndarray:
    """Linear light in 0..1 -> sRGB-encoded values."""
    return np.where(v <= 0.0031308, v * 12.92, 1.055 * np.power(v, 1 / 2.4) - 0.055)


def frame_name(frame: int) -> str:
    """File stem for a frame number (frames count from 1)."""
    return f"frame_{frame:04d}"


def one_based_box(box) -> list:
    """A pixel-edge box [x, y, w, h] as MOTChallenge and VisDrone rows give it: [x + 1, y + 1, w, h]."""
    x, y, w, h = box
    return [x + 1, y + 1, w, h]


def superres_name(frame: int) -> str:
    """File name of a frame's super-resolved data passes in ``renders/<seq>/<view>/``."""
    return f"superres_{frame:04d}.exr"


def final_name(frame: int, suffix: str = ".png") -> str:
    """File name of a frame's motion-blurred final-pass image in ``renders/<seq>/<view>/`` (``.exr``: in
    linear light, for the sensor model)."""
    return f"final_{frame:04d}{suffix}"


def focal_length_px(focal_mm: float, sensor_width_mm: float, width: int) -> float:
    """Focal length in pixels of a camera whose sensor width spans the image width (square pixels)."""
    return focal_mm / sensor_width_mm * width


def intrinsics(width: int, height: int, focal_px: float) -> np.ndarray:
    """3x3 intrinsics of a centred pinhole camera with square pixels (integer pixel centres)."""
    return np.array(
        [[focal_px, 0.0, (width - 1) / 2.0], [0.0, focal_px, (height - 1) / 2.0], [0.0, 0.0, 1.0]]
    )


def supersampled_intrinsics(K: np.ndarray, k: int) -> np.ndarray:
    """Intrinsics of the k-times finer grid of sub-pixels (their centres at integer coordinates)."""
    fine = np.array(K, dtype=float) * k
    fine[0, 2] += (k - 1) / 2.0
    fine[1, 2] += (k - 1) / 2.0
    fine[2, 2] = 1.0
    return fine


def standard_data_rendered(k: int) -> bool:
    """Whether the data passes are rendered at the standard resolution; for odd k > 1 they are the
    central sub-pixels of the super-resolved ones instead."""
    return k == 1 or k % 2 == 0


def central_subsample(fine: np.ndarray, k: int) -> np.ndarray:
    """The pixel-centre samples (H,W,...) of a super-resolved array (kH,kW,...); k must be odd."""
    if k % 2 == 0:
        raise ValueError(f"an even supersample ({k}) has no sub-pixel at the pixel centre")
    return fine[k // 2::k, k // 2::k]


def subsamples(fine: np.ndarray, k: int) -> np.ndarray:
    """A super-resolved array (kH,kW,...) regrouped per pixel as (H,W,k*k,...)."""
    h, w = fine.shape[0] // k, fine.shape[1] // k
    grouped = fine.reshape(h, k, w, k, *fine.shape[2:]).swapaxes(1, 2)
    return grouped.reshape(h, w, k * k, *fine.shape[2:])


def opencv_from_blender_camera(world_from_blender_cam: np.ndarray) -> np.ndarray:
    """Turn a Blender camera's world matrix into a world_from_camera pose with OpenCV axes."""
    pose = np.array(world_from_blender_cam, dtype=float).copy()
    pose[:3, :3] = pose[:3, :3] @ BLENDER_TO_OPENCV
    return pose


def world_to_camera(world_from_camera: np.ndarray, points_world: np.ndarray) -> np.ndarray:
    """Points (N,3) in the world frame -> the camera frame of a world_from_camera pose."""
    pose = np.asarray(world_from_camera, dtype=float)
    rot, t = pose[:3, :3], pose[:3, 3]
    return (np.asarray(points_world, dtype=float) - t) @ rot


def project(K: np.ndarray, points_cam: np.ndarray) -> np.ndarray:
    """Camera-frame points (N,3) -> pixel coordinates (N,2)."""
    p = np.asarray(points_cam, dtype=float) @ np.asarray(K, dtype=float).T
    return p[:, :2] / p[:, 2:3]


def flow_from_vector_pass(vector: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Blender Vector pass (H,W,4) -> (forward, backward) flow (H,W,2) in image coordinates.

    Blender stores (X,Y) = position in previous frame - current and (Z,W) = current - position
    in next frame, in raster pixels with y up; image y points down, hence the sign flips.
    """
    v = np.asarray(vector, dtype=np.float32)
    forward = np.stack([-v[..., 2], v[..., 3]], axis=-1)
    backward = np.stack([v[..., 0], -v[..., 1]], axis=-1)
    return forward, backward


def pixel_rays(K: np.ndarray, width: int, height: int) -> np.ndarray:
    """Camera-frame ray directions (H,W,3) with z = 1 through every pixel centre."""
    K = np.asarray(K, dtype=float)
    x = (np.arange(width) - K[0, 2]) / K[0, 0]
    y = (np.arange(height) - K[1, 2]) / K[1, 1]
    xx, yy = np.meshgrid(x, y)
    return np.stack([xx, yy, np.ones_like(xx)], axis=-1)


def radial_from_planar(depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Planar depth (H,W) -> radial distance from the camera centre (H,W)."""
    h, w = depth.shape
    return depth * np.linalg.norm(pixel_rays(K, w, h), axis=-1)


def disparity_from_depth(depth: np.ndarray, focal_px: float, baseline_m: float) -> np.ndarray:
    """Left-view disparity d = f*B/Z in pixels; 0 where depth is infinite."""
    with np.errstate(divide="ignore"):
        return np.where(np.isfinite(depth) & (depth > 0), focal_px * baseline_m / depth, 0.0)
