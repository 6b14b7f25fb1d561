"""The preview video of a sequence, ``video/<seq>/preview.mp4``: per frame its image | forward flow in
colour | depth | instance masks side by side, drawn from the dataset's own files as the statistics
report's gallery draws them (one flow scale per sequence, the one of training/flow_viz; log depth colours
between the sequence's 1st and 99th depth percentiles), each tile at most TILE_WIDTH px wide.
A kind the export did not write (or the last frame's forward flow) is a black tile."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np

from blendgen.export.video import write_video
from blendgen.formats.dpt import read_dpt
from blendgen.formats.masks import read_mask16, read_png_rgb
from blendgen.stats.gallery import PALETTE, depth_colors

TILE_WIDTH = 640  # px


def _depth_range(paths: list[Path]) -> tuple[float, float]:
    """The 1st and 99th percentiles of the finite depths of (up to 8 of) the sequence's frames."""
    step = max(1, len(paths) // 8)
    known = np.concatenate([d[np.isfinite(d) & (d > 0)] for d in (read_dpt(p)[::4, ::4] for p in paths[::step])])
    if known.size == 0:
        return 1.0, 10.0
    near, far = np.percentile(known, [1, 99])
    return float(near), float(max(far, near * 1.01))


def _frame(training: Callable[[str, int, str], Path], image_product: str, frame: int, size: tuple[int, int],
           depth_range: tuple[float, float] | None, masks: bool) -> np.ndarray:
    width, height = size
    black = np.zeros((height, width, 3), np.uint8)
    image = read_png_rgb(training(image_product, frame, ".png"))
    flow = training("flow_viz", frame, ".png")
    tiles = [image, read_png_rgb(flow) if flow.is_file() else black,
             depth_colors(read_dpt(training("depth", frame, ".dpt")), *depth_range) if depth_range else black]
    if masks:
        ids = read_mask16(training("instance_masks", frame, ".png"))
        colors = (255 * np.array([PALETTE(i % PALETTE.N)[:3] for i in range(PALETTE.N)])).astype(np.uint8)
        faded = (155 + cv2.cvtColor(image, cv2.COLOR_RGB2GRAY).astype(np.uint16) * 100 // 255).astype(np.uint8)
        tile = np.repeat(faded[..., None], 3, axis=2)
        tile[ids > 0] = colors[(ids[ids > 0] - 1) % PALETTE.N]
        tiles.append(tile)
    else:
        tiles.append(black)
    row = np.concatenate(tiles, axis=1)
    if width > TILE_WIDTH:
        row = cv2.resize(row, (4 * TILE_WIDTH, round(height * TILE_WIDTH / width)), interpolation=cv2.INTER_AREA)
    return row


def write_preview(path: Path, training: Callable[[str, int, str], Path], frames: int, size: tuple[int, int],
                  fps: float, flags: dict, final: bool) -> None:
    """The preview of a sequence's ``frames`` (the final pass's images when it has one, else the clean)."""
    depth_range = _depth_range([training("depth", f, ".dpt") for f in range(1, frames + 1)]) if flags["depth"] \
        else None
    image_product = "final" if final else "clean"
    write_video(path, (_frame(training, image_product, f, size, depth_range, flags["masks"])
                       for f in range(1, frames + 1)), fps, "h264", crf=23)
