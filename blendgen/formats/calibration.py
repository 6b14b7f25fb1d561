"""A sequence's camera calibration as OpenCV YAML (``cv2.FileStorage``): what ``cv2.projectPoints`` and
``cv2.undistortPoints`` (``cv2.fisheye.*`` for the fisheye model) take, for the pixel grid of the images.

Keys: ``image_width``, ``image_height``, ``camera_matrix`` (3x3 K, pixel centres at integer coordinates, as
OpenCV's), ``distortion_model`` (``pinhole``: no distortion, ``brown_conrady``: OpenCV's k1 k2 p1 p2 k3,
``fisheye``: ``cv2.fisheye``'s k1 k2 k3 k4) and ``distortion_coefficients`` (1xN, OpenCV's order; 1x5 zeros
for the pinhole), and for a stereo pair ``baseline`` (m, the right camera along the left one's +x).
"""

from __future__ import annotations

import os

import cv2
import numpy as np

from blendgen.atomic import atomic_write
from blendgen.lens import Lens


def calibration_text(lens: Lens, width: int, height: int, baseline: float | None = None) -> str:
    """The OpenCV YAML document of a view's calibration."""
    storage = cv2.FileStorage("calibration.yaml", cv2.FILE_STORAGE_WRITE | cv2.FILE_STORAGE_MEMORY)
    storage.write("image_width", int(width))
    storage.write("image_height", int(height))
    storage.write("camera_matrix", np.asarray(lens.K, dtype=np.float64))
    storage.write("distortion_model", lens.model)
    coefficients = lens.distortion if lens.distorted else (0.0,) * 5
    storage.write("distortion_coefficients", np.array([coefficients], dtype=np.float64))
    if baseline is not None:
        storage.write("baseline", float(baseline))
    return storage.releaseAndGetString()


def write_calibration(path: str | os.PathLike, lens: Lens, width: int, height: int,
                      baseline: float | None = None) -> None:
    with atomic_write(path) as tmp:
        tmp.write_text(calibration_text(lens, width, height, baseline), encoding="utf-8")


def read_calibration(path: str | os.PathLike) -> tuple[Lens, int, int]:
    """(lens, width, height) of a calibration file, read with cv2.FileStorage."""
    storage = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    try:
        model = storage.getNode("distortion_model").string()
        K = storage.getNode("camera_matrix").mat()
        coefficients = tuple(storage.getNode("distortion_coefficients").mat().ravel().tolist())
        width, height = int(storage.getNode("image_width").real()), int(storage.getNode("image_height").real())
    finally:
        storage.release()
    return Lens(K, model, coefficients if model != "pinhole" else ()), width, height
