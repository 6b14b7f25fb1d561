"""Lens models, written once: OpenCV's pinhole camera with Brown–Conrady distortion and OpenCV's fisheye.

A lens maps camera-frame points (OpenCV axes) to pixels exactly as ``cv2.projectPoints`` (``brown_conrady``,
distortion (k1, k2, p1, p2, k3)) or ``cv2.fisheye.projectPoints`` (``fisheye``, equidistant, (k1, k2, k3, k4))
do with the intrinsics K (pixel centres at integer coordinates, conventions "Image coordinates"); no lens
(``pinhole``) is the ideal camera ``conventions.project``. ``rays`` inverts it: the camera-frame direction,
scaled to z = 1, of the ray through a pixel, by Newton's method (the renderer's OSL camera,
blendgen/blender/lens_camera.py, iterates the same way, in float32). Every exporter projects and unprojects
through a Lens, so the ground truth of a distorted image is the point sample along each distorted pixel's ray.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from blendgen.conventions import focal_length_px, intrinsics, pixel_rays, project, supersampled_intrinsics

MODELS = {"brown_conrady": ("k1", "k2", "p1", "p2", "k3"), "fisheye": ("k1", "k2", "k3", "k4")}  # OpenCV order
NEWTON_STEPS = 20  # at most; NumPy stops once every step is below CONVERGED_STEP (the shader takes all)
CONVERGED_STEP = 1e-13  # normalised coordinates
CONVERGED_PX = 1e-6  # validation: the largest reprojection residual of an unprojected pixel


@dataclass(frozen=True)
class Lens:
    K: np.ndarray  # 3x3 intrinsics
    model: str = "pinhole"  # pinhole | brown_conrady | fisheye
    distortion: tuple = ()  # OpenCV's coefficient vector of the model (MODELS), empty for pinhole

    @classmethod
    def from_metadata(cls, metadata: dict, view: str = "left") -> Lens:
        """The lens of a view of a render's metadata (no ``lens`` entry: the ideal pinhole)."""
        K = np.asarray(metadata["intrinsics"][view], dtype=float)
        lens = metadata.get("lens")
        if lens is None:
            return cls(K)
        return cls(K, lens["model"], tuple(float(c) for c in lens["distortion"]))

    @property
    def distorted(self) -> bool:
        return self.model != "pinhole"

    def supersampled(self, k: int) -> Lens:
        """The same lens on the k-times finer grid of sub-pixels (distortion acts on normalised coordinates)."""
        return Lens(supersampled_intrinsics(self.K, k), self.model, self.distortion)

    def distort(self, xy: np.ndarray) -> np.ndarray:
        """Normalised pinhole coordinates (..., 2) (x/z, y/z) -> normalised distorted coordinates."""
        x, y = xy[..., 0], xy[..., 1]
        r2 = x * x + y * y
        if self.model == "brown_conrady":
            k1, k2, p1, p2, k3 = self.distortion
            radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
            return np.stack([x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                             y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y], axis=-1)
        if self.model == "fisheye":
            r = np.sqrt(r2)
            theta = np.arctan(r)
            with np.errstate(invalid="ignore", divide="ignore"):
                scale = np.where(r > 0, _fisheye_theta_d(theta, self.distortion) / r, 1.0)
            return xy * scale[..., None]
        return np.asarray(xy, dtype=float)

    def project(self, points_cam: np.ndarray) -> np.ndarray:
        """Camera-frame points (N,3) -> pixel coordinates (N,2); through a distorting lens NaN for points
        not in front (z <= 0), which its model does not image."""
        points = np.asarray(points_cam, dtype=float)
        if not self.distorted:
            return project(self.K, points)
        with np.errstate(invalid="ignore", divide="ignore"):
            z = np.where(points[:, 2:3] > 0, points[:, 2:3], np.nan)
            d = self.distort(points[:, :2] / z)
        return d * [self.K[0, 0], self.K[1, 1]] + [self.K[0, 2], self.K[1, 2]]

    def undistort(self, pixels: np.ndarray) -> np.ndarray:
        """Pixel coordinates (..., 2) -> normalised pinhole coordinates (..., 2) of their rays."""
        K = self.K
        d = (np.asarray(pixels, dtype=float) - [K[0, 2], K[1, 2]]) / [K[0, 0], K[1, 1]]
        if self.model == "brown_conrady":
            return _newton_brown_conrady(d, self.distortion)
        if self.model == "fisheye":
            theta_d = np.hypot(d[..., 0], d[..., 1])
            theta = _newton_fisheye(theta_d, self.distortion)
            with np.errstate(invalid="ignore", divide="ignore"):
                scale = np.where(theta_d > 0, np.tan(theta) / theta_d, 1.0)
            return d * scale[..., None]
        return d

    def rays(self, width: int, height: int) -> np.ndarray:
        """Camera-frame ray directions (H,W,3), z = 1, through every pixel centre."""
        if not self.distorted:
            return pixel_rays(self.K, width, height)
        grid = np.stack(np.meshgrid(np.arange(width, dtype=float), np.arange(height, dtype=float)), axis=-1)
        xy = self.undistort(grid)
        return np.concatenate([xy, np.ones_like(xy[..., :1])], axis=-1)


def recipe_lens(camera: dict, resolution) -> Lens:
    """The lens of a resolved recipe's ``camera`` block at ``resolution`` [W, H]."""
    width, height = resolution
    K = intrinsics(width, height, focal_length_px(camera["focal_length"], camera["sensor_width"], width))
    spec = camera["lens"]
    if spec is None:
        return Lens(K)
    return Lens(K, spec["model"], tuple(float(spec[name]) for name in MODELS[spec["model"]]))


def lens_metadata(lens: Lens) -> dict | None:
    """The metadata's ``lens`` entry: model and OpenCV's distortion vector; None for the ideal pinhole."""
    return {"model": lens.model, "distortion": list(lens.distortion)} if lens.distorted else None


def _fisheye_theta_d(theta, k):
    t2 = theta * theta
    return theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))))


def _newton_fisheye(theta_d: np.ndarray, k) -> np.ndarray:
    """theta with theta (1 + k1 theta^2 + ... + k4 theta^8) = theta_d."""
    theta = np.array(theta_d, dtype=float)
    for _ in range(NEWTON_STEPS):
        t2 = theta * theta
        slope = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])))
        step = (_fisheye_theta_d(theta, k) - theta_d) / slope
        theta = theta - step
        if not np.abs(step).max(initial=0.0) > CONVERGED_STEP:  # NaN goes on (and fails validation)
            break
    return theta


def _newton_brown_conrady(d: np.ndarray, coefficients) -> np.ndarray:
    """Normalised undistorted (x, y) whose Brown–Conrady distortion is ``d`` (..., 2)."""
    k1, k2, p1, p2, k3 = coefficients
    xd, yd = d[..., 0], d[..., 1]
    x, y = xd.copy(), yd.copy()
    for _ in range(NEWTON_STEPS):
        r2 = x * x + y * y
        radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
        dradial = k1 + r2 * (2 * k2 + r2 * 3 * k3)  # d radial / d r2
        fx = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x) - xd
        fy = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y - yd
        a = radial + 2 * x * x * dradial + 2 * p1 * y + 6 * p2 * x  # d fx / dx
        b = 2 * x * y * dradial + 2 * p1 * x + 2 * p2 * y  # d fx / dy = d fy / dx
        c = radial + 2 * y * y * dradial + 6 * p1 * y + 2 * p2 * x  # d fy / dy
        det = a * c - b * b
        step_x, step_y = (c * fx - b * fy) / det, (a * fy - b * fx) / det
        x, y = x - step_x, y - step_y
        if not max(np.abs(step_x).max(initial=0.0), np.abs(step_y).max(initial=0.0)) > CONVERGED_STEP:
            break
    return np.stack([x, y], axis=-1)


def jacobian_det(lens: Lens, xy: np.ndarray) -> np.ndarray:
    """Determinant of d distort / d (x, y) at normalised points (..., 2), by central differences."""
    h = 1e-6
    dx = (lens.distort(xy + [h, 0]) - lens.distort(xy - [h, 0])) / (2 * h)
    dy = (lens.distort(xy + [0, h]) - lens.distort(xy - [0, h])) / (2 * h)
    return dx[..., 0] * dy[..., 1] - dx[..., 1] * dy[..., 0]


def lens_problem(lens: Lens, width: int, height: int) -> str | None:
    """Why ``lens`` cannot image the frame (W x H), or None: every pixel's ray must be found (Newton's
    steps converge, the fisheye's rays stay within 90 deg of the axis) and the distortion must not fold
    between the principal point and the frame's border (positive Jacobian)."""
    if not lens.distorted:
        return None
    xs, ys = np.arange(-0.5, width, 0.5), np.arange(-0.5, height, 0.5)  # the border, edges and centres
    border = np.concatenate([np.stack([xs, np.full_like(xs, y)], -1) for y in (-0.5, height - 0.5)]
                            + [np.stack([np.full_like(ys, x), ys], -1) for x in (-0.5, width - 0.5)])
    K = lens.K
    if lens.model == "fisheye":
        theta_d = np.hypot(*((border - [K[0, 2], K[1, 2]]) / [K[0, 0], K[1, 1]]).T)
        theta = _newton_fisheye(theta_d, lens.distortion)
        worst = int(np.argmax(np.where(np.isfinite(theta), theta, np.inf)))
        if not np.all(np.isfinite(theta)) or theta.max() >= math.pi / 2 * 0.999:
            x, y = border[worst]
            return (f"a fisheye whose rays stay within 90 deg of the optical axis, but the frame's border at "
                    f"({x:g}, {y:g}) px lies beyond (a longer focal_length, or other k1..k4)")
    xy = lens.undistort(border)
    back = lens.project(np.concatenate([xy, np.ones_like(xy[:, :1])], axis=1))
    error = np.hypot(*(back - border).T)
    bad = ~(error <= CONVERGED_PX)
    if bad.any():
        x, y = border[np.argmax(bad)]
        return (f"a distortion that can be inverted over the frame, but no ray maps to the pixel ({x:g}, {y:g}) "
                "(the model folds back before the frame's border: smaller coefficients)")
    t = np.linspace(0.0, 1.0, 65)[1:, None, None]
    if (jacobian_det(lens, t * xy[None]) <= 0).any():
        return ("a distortion that does not fold inside the frame, but it turns back between the principal "
                "point and the frame's border (smaller coefficients)")
    return None
