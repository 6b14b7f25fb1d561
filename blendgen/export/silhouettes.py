"""Exact amodal silhouettes of the drone meshes: amodal box, amodal area and truncation.

The triangles are rasterised here with the pixel-centre rule (a pixel belongs to the silhouette
when its centre lies in some triangle), the rule the un-anti-aliased Object Index pass follows.
cv2.fillPoly is not used: it fills even-odd (the front and back faces of a closed mesh cancel)
and draws boundary pixels (a 10x10 px square becomes 11x11), which would bias occlusion.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from blendgen.conventions import world_to_camera
from blendgen.lens import Lens

NEAR = 1e-3  # m; triangles are clipped to z >= NEAR before projecting
MAX_ROW_SPANS = 1_000_000  # (triangle, row) pairs; above this the amodal area is measured on a shrunk raster
_EDGE_EPS = 1e-9  # px; keeps pixel centres lying exactly on a shared edge inside
EDGE_SAMPLES = 17  # points along each triangle edge bounding the amodal box through a distorting lens

Mesh = tuple[np.ndarray, np.ndarray]  # vertices (V,3) part-local, faces (F,3)


def load_meshes(path: str | Path) -> dict[int, dict[str, Mesh]]:
    """``meshes.npz`` -> {drone id: {part: (vertices, faces)}}."""
    arrays: dict[int, dict[str, dict[str, np.ndarray]]] = {}
    with np.load(path) as npz:
        for key in npz.files:
            drone, rest = key.split("/", 1)
            part, _, kind = rest.rpartition("/")
            arrays.setdefault(int(drone), {}).setdefault(part, {})[kind] = npz[key]
    return {
        drone: {part: (a["vertices"].astype(float), a["faces"].astype(np.int64)) for part, a in parts.items()}
        for drone, parts in arrays.items()
    }


@dataclass
class Silhouette:
    amodal_box: list[float] | None  # [x, y, w, h] pixel-edge coordinates, None if nothing is in front
    area: float  # amodal silhouette, px (pixel centres covered, in or out of the frame)
    area_in_frame: int  # the part of it inside the image, px
    truncation: float  # 1 - area_in_frame / area


def camera_triangles(meshes: dict[str, Mesh], part_poses: dict[str, list], world_from_camera) -> np.ndarray:
    """All mesh triangles (M,3,3) in the camera frame, posed by world_from_part matrices."""
    tris = []
    for part, (vertices, faces) in meshes.items():
        pose = np.asarray(part_poses[part], dtype=float)
        world = vertices @ pose[:3, :3].T + pose[:3, 3]
        tris.append(world_to_camera(world_from_camera, world)[faces])
    return np.concatenate(tris) if tris else np.zeros((0, 3, 3))


def _cut(p: np.ndarray, q: np.ndarray, near: float) -> np.ndarray:
    """Point of segment p-q (vertices on opposite sides of z = near) at z = near."""
    t = (near - p[:, 2]) / (q[:, 2] - p[:, 2])
    return p + t[:, None] * (q - p)


def _rolled(tris: np.ndarray, first: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices of each triangle rotated (winding kept) so that vertex ``first`` comes first."""
    order = (first[:, None] + np.arange(3)) % 3
    r = np.take_along_axis(tris, order[..., None], axis=1)
    return r[:, 0], r[:, 1], r[:, 2]


def clip_near(tris: np.ndarray, near: float = NEAR) -> np.ndarray:
    """The parts of camera-frame triangles (M,3,3) with z >= near, as triangles."""
    front = tris[..., 2] >= near
    count = front.sum(axis=1)
    a, b, c = _rolled(tris[count == 1], np.argmax(front[count == 1], axis=1))  # a in front
    one_in = np.stack([a, _cut(a, b, near), _cut(a, c, near)], axis=1)
    a, b, c = _rolled(tris[count == 2], np.argmin(front[count == 2], axis=1))  # a behind
    ab, ca = _cut(b, a, near), _cut(c, a, near)
    two_in = np.concatenate([np.stack([b, c, ca], axis=1), np.stack([b, ca, ab], axis=1)])
    return np.concatenate([tris[count == 3], one_in, two_in])


def _row_counts(pix: np.ndarray, rows: tuple[int, int] | None) -> tuple[np.ndarray, np.ndarray]:
    """First pixel row and number of pixel rows whose centres each triangle's height spans."""
    first = np.ceil(pix[..., 1].min(axis=1) - _EDGE_EPS)
    last = np.floor(pix[..., 1].max(axis=1) + _EDGE_EPS)
    if rows is not None:
        first, last = np.maximum(first, rows[0]), np.minimum(last, rows[1])
    return first, np.maximum(last - first + 1, 0).astype(np.int64)


def _covered(pix: np.ndarray, rows=None, cols=None) -> int:
    """Pixel centres covered by the union of 2D triangles (M,3,2), optionally within row/col ranges.

    Each triangle is cut into one span of pixel centres per row (intersection of its three
    half-planes with the row's line); the union of the spans of every row is then counted.
    """
    a, b, c = pix[:, 0], pix[:, 1], pix[:, 2]
    orient = np.sign((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    first, n = _row_counts(pix, rows)
    n[orient == 0] = 0
    tri = np.repeat(np.arange(len(pix)), n)
    if tri.size == 0:
        return 0
    starts = np.cumsum(n) - n
    y = first[tri] + (np.arange(tri.size) - starts[tri])
    lo = np.full(tri.size, -np.inf)
    hi = np.full(tri.size, np.inf)
    for p, q in ((a, b), (b, c), (c, a)):
        # inside: s * ((qx - px)(y - py) - (qy - py)(x - px)) >= 0, i.e. slope * x + offset >= 0
        s, px, py = orient[tri], p[tri, 0], p[tri, 1]
        dx, dy = q[tri, 0] - px, q[tri, 1] - py
        slope, offset = -s * dy, s * (dx * (y - py) + dy * px)
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = -offset / slope
        lo = np.where(slope > 0, np.maximum(lo, bound), lo)
        hi = np.where(slope < 0, np.minimum(hi, bound), hi)
        hi = np.where((slope == 0) & (offset < -_EDGE_EPS), -np.inf, hi)
    x0, x1 = np.ceil(lo - _EDGE_EPS), np.floor(hi + _EDGE_EPS)
    if cols is not None:
        x0, x1 = np.maximum(x0, cols[0]), np.minimum(x1, cols[1])
    keep = x0 <= x1
    return _union_length(y[keep], x0[keep], x1[keep])


def _union_length(y: np.ndarray, x0: np.ndarray, x1: np.ndarray) -> int:
    """Number of integer points in the union of the inclusive spans [x0, x1] on each row y."""
    if y.size == 0:
        return 0
    base, stride = x0.min(), x1.max() - x0.min() + 2  # rows laid end to end on one integer line
    row = (y - y.min()) * stride
    start = (row + x0 - base).astype(np.int64)
    end = (row + x1 - base + 1).astype(np.int64)
    order = np.argsort(start, kind="stable")
    start, end = start[order], end[order]
    reach = np.concatenate([start[:1], np.maximum.accumulate(end)[:-1]])
    return int(np.maximum(end - np.maximum(start, reach), 0).sum())


def _amodal_area(pix: np.ndarray) -> float:
    """Covered pixel centres in or out of the frame; huge silhouettes (a drone grazing the camera)
    are measured on a shrunk copy and scaled back."""
    total = _row_counts(pix, None)[1].sum()
    if total <= MAX_ROW_SPANS:
        return float(_covered(pix))
    scale = MAX_ROW_SPANS / total
    return _covered(pix * scale) / scale**2


def _box_fraction_in_frame(box: list[float], width: int, height: int) -> float:
    x, y, w, h = box
    if w <= 0 or h <= 0:
        return float(0 <= x <= width and 0 <= y <= height)
    inside_w = max(0.0, min(x + w, width) - max(x, 0.0))
    inside_h = max(0.0, min(y + h, height) - max(y, 0.0))
    return inside_w * inside_h / (w * h)


def silhouette(tris_cam: np.ndarray, lens: Lens, width: int, height: int) -> Silhouette:
    """Amodal box, areas and truncation of camera-frame triangles seen through ``lens``.

    Through a distorting lens the amodal box bounds the triangles' edges projected through it at
    EDGE_SAMPLES points each (distortion bends them); the areas count the pixel centres in the triangles
    whose projected vertices are joined by straight edges."""
    tris = clip_near(tris_cam)
    if len(tris) == 0:
        return Silhouette(None, 0.0, 0, 1.0)
    pix = lens.project(tris.reshape(-1, 3)).reshape(-1, 3, 2)
    outline = pix.reshape(-1, 2)
    if lens.distorted:
        t = np.linspace(0.0, 1.0, EDGE_SAMPLES)[:, None, None, None]
        edges = tris + t * (np.roll(tris, -1, axis=1) - tris)  # (samples, M, 3, 3): points along every edge
        outline = lens.project(edges.reshape(-1, 3))
    (x0, y0), (x1, y1) = outline.min(axis=0), outline.max(axis=0)
    box = [float(x0 + 0.5), float(y0 + 0.5), float(x1 - x0), float(y1 - y0)]  # centre -> edge coordinates
    in_frame = _covered(pix, rows=(0, height - 1), cols=(0, width - 1))
    inside = 0 <= box[0] and 0 <= box[1] and box[0] + box[2] <= width and box[1] + box[3] <= height
    area = float(in_frame) if inside else _amodal_area(pix)
    if area > 0:
        truncation = 1.0 - in_frame / area
    else:  # smaller than a pixel: no pixel centre covered
        truncation = 1.0 - _box_fraction_in_frame(box, width, height)
    return Silhouette(box, area, int(in_frame), float(min(max(truncation, 0.0), 1.0)))
