"""PNG images via OpenCV: 16-bit instance-id masks, 8-bit binary masks (255 = true, 0 = false) and
8-bit RGB images. Arrays are RGB; the BGR order OpenCV uses is handled here."""

from __future__ import annotations

import os

import cv2
import numpy as np

from blendgen.atomic import atomic_write


# zlib level 1: several times faster than OpenCV's default (3) on flow and mask images, a few % larger
PNG_COMPRESSION = 1  # zlib level: fast, for the dataset's many PNGs


def write_png(path: str | os.PathLike, image: np.ndarray, compression: int = PNG_COMPRESSION) -> None:
    """Write an array as PNG exactly as given (OpenCV channel order: BGR). Encoded in memory and written
    by Python, so a write that fails (a full disk) raises the OSError that says why."""
    ok, encoded = cv2.imencode(".png", np.ascontiguousarray(image), [cv2.IMWRITE_PNG_COMPRESSION, compression])
    if not ok:
        raise ValueError(f"OpenCV could not encode {path} ({image.dtype} {image.shape})")
    with atomic_write(path) as tmp:
        with open(tmp, "wb") as handle:
            handle.write(encoded.data)


def png_size(path: str | os.PathLike) -> tuple[int, int]:
    """(width, height) from a PNG's IHDR chunk."""
    with open(path, "rb") as handle:
        head = handle.read(24)
    if len(head) < 24 or not head.startswith(b"\x89PNG\r\n\x1a\n") or head[12:16] != b"IHDR":
        raise OSError(f"{path}: not a PNG file")
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def read_png(path: str | os.PathLike) -> np.ndarray:
    """Read a PNG unchanged (bit depth kept, OpenCV channel order: BGR)."""
    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise OSError(f"OpenCV could not read {path}")
    return image


def write_mask16(path: str | os.PathLike, ids: np.ndarray) -> None:
    """Write an id image (H,W) with values 0..65535 as a single-channel 16-bit PNG."""
    ids = np.asarray(ids)
    if ids.ndim != 2 or not np.issubdtype(ids.dtype, np.integer):
        raise ValueError(f"ids must be an integer (H,W) array, got {ids.dtype} {ids.shape}")
    if ids.size and (ids.min() < 0 or ids.max() > 65535):
        raise ValueError("ids must lie in 0..65535")
    write_png(path, ids.astype(np.uint16))


def read_mask16(path: str | os.PathLike) -> np.ndarray:
    """Read a 16-bit id PNG as (H,W) uint16."""
    ids = read_png(path)
    if ids.ndim != 2 or ids.dtype != np.uint16:
        raise ValueError(f"{path}: not a single-channel 16-bit PNG")
    return ids


def write_mask8(path: str | os.PathLike, mask: np.ndarray) -> None:
    """Write a boolean mask (H,W) as an 8-bit PNG: 255 = true, 0 = false."""
    mask = np.asarray(mask, dtype=bool)
    if mask.ndim != 2:
        raise ValueError(f"mask must be (H,W), got {mask.shape}")
    write_png(path, mask.astype(np.uint8) * np.uint8(255))


def write_labels8(path: str | os.PathLike, labels: np.ndarray) -> None:
    """Write a label image (H,W) with values 0..255 as an 8-bit PNG, values unchanged."""
    labels = np.asarray(labels)
    if labels.ndim != 2 or not np.issubdtype(labels.dtype, np.integer) or (labels.size and
                                                                          (labels.min() < 0 or labels.max() > 255)):
        raise ValueError(f"labels must be an integer (H,W) array of 0..255, got {labels.dtype} {labels.shape}")
    write_png(path, labels.astype(np.uint8))


def read_mask8(path: str | os.PathLike) -> np.ndarray:
    """Read an 8-bit mask PNG as (H,W) bool (nonzero = true, as in MPI Sintel)."""
    image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if image is None:
        raise OSError(f"OpenCV could not read {path}")
    return image != 0


def write_png_rgb(path: str | os.PathLike, rgb: np.ndarray, compression: int = PNG_COMPRESSION) -> None:
    """Write an 8-bit RGB image (H,W,3)."""
    rgb = np.asarray(rgb)
    if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"rgb must be uint8 (H,W,3), got {rgb.dtype} {rgb.shape}")
    write_png(path, rgb[..., ::-1], compression)


def read_png_rgb(path: str | os.PathLike) -> np.ndarray:
    """Read an image as 8-bit RGB (H,W,3)."""
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise OSError(f"OpenCV could not read {path}")
    return np.ascontiguousarray(bgr[..., ::-1])
