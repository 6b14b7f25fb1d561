"""Ground-truth disparity from depth, and a realistic stereo-matched one (SGBM + WLS)."""

from __future__ import annotations

import math

import cv2
import numpy as np

from blendgen.conventions import disparity_from_depth

BLOCK_SIZE = 5
WLS_LAMBDA = 8000.0
WLS_SIGMA_COLOR = 1.5


def ground_truth_disparity(planar_depth: np.ndarray, K_left: np.ndarray, baseline: float) -> np.ndarray:
    """Left-view d = f B / Z (H,W) float32 px; 0 on the background."""
    return disparity_from_depth(planar_depth, float(K_left[0, 0]), float(baseline)).astype(np.float32)


def disparity_range(max_disparity: float, width: int) -> int:
    """SGBM numDisparities: the next multiple of 16 above the largest GT disparity, below the width."""
    wanted = 16 * max(1, math.ceil((max_disparity + 1) / 16))
    return min(wanted, max(16, 16 * ((width - 1) // 16)))


def matched_disparity(left_bgr: np.ndarray, right_bgr: np.ndarray, num_disparities: int) -> np.ndarray:
    """Left disparity (H,W) float32 px; 0 = no match.

    SGBM (3-way mode: deterministic, whatever the thread count) matches the grey images (about
    1.5x faster than colour); the WLS filter, guided by the colour left image, uses the right
    matcher's disparity for its left-right confidence.
    """
    left_grey = cv2.cvtColor(left_bgr, cv2.COLOR_BGR2GRAY)
    right_grey = cv2.cvtColor(right_bgr, cv2.COLOR_BGR2GRAY)
    area = BLOCK_SIZE * BLOCK_SIZE
    left_matcher = cv2.StereoSGBM_create(
        minDisparity=0, numDisparities=num_disparities, blockSize=BLOCK_SIZE,
        P1=8 * area, P2=32 * area, disp12MaxDiff=1, uniquenessRatio=10,
        speckleWindowSize=100, speckleRange=2, mode=cv2.STEREO_SGBM_MODE_SGBM_3WAY,
    )
    right_matcher = cv2.ximgproc.createRightMatcher(left_matcher)
    wls = cv2.ximgproc.createDisparityWLSFilter(left_matcher)
    wls.setLambda(WLS_LAMBDA)
    wls.setSigmaColor(WLS_SIGMA_COLOR)
    left = left_matcher.compute(left_grey, right_grey)
    right = right_matcher.compute(right_grey, left_grey)
    filtered = wls.filter(left, left_bgr, disparity_map_right=right).astype(np.float32) / 16.0  # fixed point x16
    return np.where(filtered > 0, filtered, np.float32(0))
