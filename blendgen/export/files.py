"""Atomic writers for the text, JSON, NumPy and linked-image files of the export."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np

from blendgen.atomic import atomic_write, in_place
from blendgen.formats.masks import read_png_rgb, write_png_rgb


def write_text(path: Path, text: str) -> None:
    with atomic_write(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_json(path: Path, data) -> None:
    # allow_nan=False: unknown values are null, never NaN (not JSON)
    write_text(path, json.dumps(data, allow_nan=False) + "\n")


def read_json(path: Path):
    return json.loads(Path(path).read_text(encoding="utf-8"))


def link_or_copy(src: Path, dst: Path) -> None:
    """Make ``dst`` a hard link to ``src`` (a copy where linking is impossible, e.g. across devices)."""
    if dst.exists() and os.path.samefile(src, dst):
        in_place(dst)
        return  # renaming a link onto itself would leave the temporary behind
    with atomic_write(dst) as tmp:
        try:
            os.link(src, tmp)
        except OSError:
            shutil.copyfile(src, tmp)


def place_rgb_png(src: Path, dst: Path) -> None:
    """Link an 8-bit RGB PNG to ``dst``; re-encode other PNGs (e.g. RGBA) as 8-bit RGB."""
    with open(src, "rb") as f:
        header = f.read(26)
    if header[24:26] == b"\x08\x02":  # IHDR bit depth 8, colour type 2 (RGB)
        link_or_copy(src, dst)
    else:
        write_png_rgb(dst, read_png_rgb(src))


def write_npy(path: Path, array) -> None:
    with atomic_write(path) as tmp:
        np.save(tmp, array)
