"""The report's data gallery: the first, middle and last frame of each sequence of the dataset as its
image, its forward flow in colour (one scale per sequence, the one of training/flow_viz), its depth (one
colour range per sequence) and its instance masks with the labels' boxes, drawn from the dataset's own
files into images beside report.html: JPEG for the photographs, fast-compressed PNG for the flat-coloured
rest (the masks' colours exact)."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
from matplotlib import colormaps

from blendgen.atomic import atomic_write, remove
from blendgen.formats.flow_viz import flow_to_color, wheel_legend
from blendgen.formats.masks import write_png_rgb
from blendgen.stats.layout import Sequence, scan
from blendgen.stats.readers import read_depth, read_flow, read_image, read_instance_ids, read_objects

FOLDER = "gallery"
TILE_WIDTH = 320  # px: frames are enlarged by a whole factor to at least this width, or shrunk to it
MAX_SEQUENCES = 40  # larger datasets show this many sequences, evenly spread
KINDS = ("image", "flow", "depth", "masks")
DEPTH_COLORS = colormaps["viridis"].resampled(256)  # of -log(depth): near is yellow, far is dark blue
PALETTE = colormaps["tab10"]  # mask colours, by the drone's place in its sequence
BACKGROUND = (255, 255, 255)  # depth tiles: no surface (infinite depth)


@dataclass
class GalleryFrame:
    frame: int
    tiles: dict = field(default_factory=dict)  # kind -> path relative to the report, or None
    notes: dict = field(default_factory=dict)  # kind -> why there is no tile


@dataclass
class GallerySequence:
    name: str
    size: tuple[int, int]  # the frames' width and height, px
    zoom: float  # display px per frame px
    flow_scale: float | None  # px/frame at full colour
    depth_range: tuple[float, float] | None  # m, the ends of the depth colours
    drones: list[tuple[int, str, str]]  # (id, name, mask colour as CSS hex)
    frames: list[GalleryFrame]
    preview: str | None = None  # the exporter's video/<seq>/preview.mp4, relative to the report


def picked(count: int, limit: int) -> list[int]:
    """Up to ``limit`` of ``count`` indices, evenly spread, first and last included."""
    if count <= limit:
        return list(range(count))
    return sorted({round(i * (count - 1) / (limit - 1)) for i in range(limit)})


PNG_COMPRESSION = 1  # zlib level of the flat-coloured tiles (flow, depth, masks): ~40x faster than 9, ~1.6x larger
JPEG_QUALITY = 90  # the image tiles: photographs, which PNG encodes slowly and large
SUFFIX = {"image": ".jpg", "flow": ".png", "depth": ".png", "masks": ".png"}


def _png(path: Path, rgb: np.ndarray, written: set[Path]) -> None:
    write_png_rgb(path, rgb, compression=PNG_COMPRESSION)
    written.add(path)


def _jpeg(path: Path, rgb: np.ndarray, written: set[Path]) -> None:
    ok, encoded = cv2.imencode(".jpg", np.ascontiguousarray(rgb[..., ::-1]), [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
    if not ok:
        raise ValueError(f"OpenCV could not encode {path} ({rgb.dtype} {rgb.shape})")
    with atomic_write(path) as tmp:
        tmp.write_bytes(encoded.tobytes())
    written.add(path)


def _zoom(width: int) -> float:
    return float(math.ceil(TILE_WIDTH / width)) if width < TILE_WIDTH else TILE_WIDTH / width


def _resize(image: np.ndarray, zoom: float, nearest: bool = False) -> np.ndarray:
    if zoom == 1:
        return image
    h, w = image.shape[:2]
    size = (max(1, round(w * zoom)), max(1, round(h * zoom)))
    smooth = cv2.INTER_AREA if zoom < 1 else cv2.INTER_NEAREST  # enlarged: every pixel stays a square
    return cv2.resize(image, size, interpolation=cv2.INTER_NEAREST if nearest else smooth)


def depth_colors(depth: np.ndarray, near: float, far: float) -> np.ndarray:
    """(H,W,3) uint8: log depth from ``near`` (yellow) to ``far`` (dark blue), clipped; no surface white."""
    known = np.isfinite(depth) & (depth > 0)
    span = max(math.log(far / near), 1e-6)
    t = np.clip(np.log(np.where(known, depth, near) / near) / span, 0.0, 1.0)
    lut = (255 * DEPTH_COLORS(np.arange(256))[:, :3]).astype(np.uint8)[::-1]
    rgb = lut[np.round(t * 255).astype(np.intp)]
    rgb[~known] = BACKGROUND
    return rgb


def depth_legend(width: int = 160, height: int = 10) -> np.ndarray:
    """The depth colours from near (left) to far (right)."""
    return np.repeat(depth_colors(np.geomspace(1, 10, width)[None], 1, 10), height, axis=0)


def mask_tile(image: np.ndarray | None, ids: np.ndarray, colors: dict[int, np.ndarray], boxes: list[tuple],
              zoom: float) -> np.ndarray:
    """Drone pixels in their colours over the faded image, each visible box drawn just outside its pixels."""
    grey = np.full(ids.shape, 200, np.uint8) if image is None else cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    base = np.repeat((155 + grey.astype(np.uint16) * 100 // 255).astype(np.uint8)[..., None], 3, axis=2)
    for drone, color in colors.items():
        base[ids == drone] = color
    tile = _resize(base, zoom, nearest=True)
    h, w = tile.shape[:2]
    for drone, (x, y, bw, bh) in boxes:
        x0, y0 = round(x * zoom) - 1, round(y * zoom) - 1  # box edges are pixel edges: [x, x + w]
        x1, y1 = round((x + bw) * zoom), round((y + bh) * zoom)
        cv2.rectangle(tile, (max(x0, 0), max(y0, 0)), (min(x1, w - 1), min(y1, h - 1)),
                      tuple(int(c) for c in colors.get(drone, (0, 0, 0))), 1)
    return tile


def _frame(seq: Sequence, frame: int, gallery: GallerySequence, labels, colors, folder: Path, out_dir: Path,
           written: set[Path]) -> GalleryFrame:
    item = GalleryFrame(frame)
    files = {"image": dict(seq.images), "flow": dict(seq.flow), "depth": dict(seq.depth)}
    image = read_image(files["image"][frame]) if frame in files["image"] else None
    pictures = {"image": image}
    if frame in files["flow"]:
        pictures["flow"] = flow_to_color(read_flow(files["flow"][frame]), gallery.flow_scale)
    elif seq.flow:
        item.notes["flow"] = "no forward flow (last frame)" if frame > max(dict(seq.flow)) else "no flow file"
    if frame in files["depth"] and gallery.depth_range:
        pictures["depth"] = depth_colors(read_depth(files["depth"][frame]), *gallery.depth_range)
    ids = read_instance_ids(seq.masks, frame, (gallery.size[1], gallery.size[0])) if seq.masks else None
    if ids is not None:
        boxes = [(r["id"], r["box"]) for r in (labels.by_frame.get(frame, []) if labels else [])
                 if r["visible_pixels"] > 0 and r["box"]]
        pictures["masks"] = mask_tile(image, ids, colors, boxes, gallery.zoom)
    for kind in KINDS:
        picture = pictures.get(kind)
        if picture is None:
            item.notes.setdefault(kind, f"no {kind}")
            continue
        path = folder / f"frame_{frame:04d}_{kind}{SUFFIX[kind]}"
        (_jpeg if kind == "image" else _png)(path, picture if kind == "masks" else _resize(picture, gallery.zoom),
                                             written)
        item.tiles[kind] = path.relative_to(out_dir).as_posix()
    return item


def _preview(path: Path, out_dir: Path) -> str | None:
    return Path(os.path.relpath(path.resolve(), out_dir.resolve())).as_posix() if path.is_file() else None


def _sequence(seq: Sequence, entry: dict, root: Path, out_dir: Path, written: set[Path]) -> GallerySequence | None:
    numbers = sorted({f for frames in (seq.images, seq.flow, seq.depth) for f, _ in frames})
    if not numbers or not entry["resolutions"]:
        return None
    size = tuple(int(v) for v in entry["resolutions"][0].split("x"))
    labels = read_objects(seq.objects) if seq.objects else None
    drones = entry["drones"]
    colors = {d["id"]: (255 * np.array(PALETTE(i % PALETTE.N)[:3])).astype(np.uint8) for i, d in enumerate(drones)}
    near, far = entry["depth_p01"], entry["depth_p99"]
    gallery = GallerySequence(
        name=seq.name, size=size, zoom=_zoom(size[0]), flow_scale=entry["flow_viz_scale_px"],
        depth_range=(near, max(far, near * 1.01)) if near and far else None,
        drones=[(d["id"], d["name"] or str(d["id"]), "#" + bytes(colors[d["id"]]).hex()) for d in drones],
        frames=[], preview=_preview(root / "video" / seq.name / "preview.mp4", out_dir))
    folder = out_dir / FOLDER / seq.name
    for frame in [numbers[i] for i in picked(len(numbers), 3)]:
        gallery.frames.append(_frame(seq, frame, gallery, labels, colors, folder, out_dir, written))
    return gallery


def write_gallery(doc: dict, out_dir: Path) -> tuple[list[GallerySequence], int]:
    """Write the gallery PNGs of the report's dataset (the first of ``doc``) under ``out_dir``/gallery,
    removing gallery PNGs of earlier reports; returns the sequences shown and the dataset's count."""
    entry = doc["datasets"][0]
    dataset = scan(Path(entry["path"]), doc["pass"])
    summaries = {s["name"]: s for s in entry["sequences"]}
    shown = [dataset.sequences[i] for i in picked(len(dataset.sequences), MAX_SEQUENCES)]
    written: set[Path] = set()
    _png(out_dir / FOLDER / "flow_wheel.png", wheel_legend(), written)
    _png(out_dir / FOLDER / "depth_colors.png", depth_legend(), written)
    sequences = [g for g in (_sequence(s, summaries[s.name], dataset.root, out_dir, written) for s in shown) if g is not None]
    for old in sorted(p for p in (out_dir / FOLDER).rglob("*") if p.suffix in (".png", ".jpg")):
        if old not in written:
            remove(old)
    return sequences, len(dataset.sequences)
