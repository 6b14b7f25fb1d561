"""Blender multilayer OpenEXR reading (OpenEXR 3.x ``OpenEXR.File``).

Channels are named ``<view layer>.<pass>.<channel>``, e.g. ``ViewLayer.Depth.Z``; passes are found
by name whatever the view layer is called. Blender 5 names the object-index pass ``Object Index``;
older releases call it ``IndexOB``. Both are accepted.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import OpenEXR

from blendgen.conventions import BACKGROUND_DEPTH

_INDEX_PASSES = ("Object Index", "IndexOB")


@dataclass
class Passes:
    """The data passes blendgen uses, all (H,W,...) arrays in image orientation (top row first)."""

    depth: np.ndarray  # (H,W) float32 planar depth, m; background = inf
    vector: np.ndarray | None  # (H,W,4) float32 Blender Vector pass (X,Y,Z,W)
    index: np.ndarray  # (H,W) int32 object index (drone id, 0 = none)


def _open(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """All channels of every part as native arrays (decoding uses every CPU core).

    Blender may write a multilayer EXR as a multi-part file, one part per pass.
    """
    cores = len(os.sched_getaffinity(0))
    if OpenEXR.global_thread_count() < cores:
        OpenEXR.set_global_thread_count(cores)  # the default pool has no threads
    exr = OpenEXR.File(str(path), separate_channels=True)
    return {name: channel.pixels for part in exr.parts for name, channel in part.channels.items()}


def exr_size(path: str | os.PathLike) -> tuple[int, int]:
    """(width, height) of an EXR's first part, from its header alone."""
    try:
        header = OpenEXR.File(str(path), header_only=True).parts[0].header
    except Exception as e:  # the bindings raise plain exceptions for unreadable files
        raise OSError(f"{path}: not a readable OpenEXR file ({e})") from None
    (xmin, ymin), (xmax, ymax) = header["dataWindow"]
    return int(xmax - xmin + 1), int(ymax - ymin + 1)


def read_channels(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Every channel of an EXR file as a (H,W) float32 array, keyed by full channel name."""
    return {name: pixels.astype(np.float32, copy=False) for name, pixels in _open(path).items()}


def _split(name: str) -> tuple[str, str, str]:
    """``layer.pass.channel`` -> (layer, pass, channel); the layer may itself contain dots or be empty."""
    head, _, channel = name.rpartition(".")
    layer, _, pass_name = head.rpartition(".")
    return layer, pass_name, channel


def read_passes(path: str | os.PathLike, layer: str | None = None) -> Passes:
    """Read Depth, Vector and Object Index from a Blender multilayer EXR.

    ``layer`` picks the view layer; by default the single layer that has a Depth pass (blendgen's
    ``data`` layer; the ``beauty`` layer holds Combined, from Blender 5.1 on a Vector pass too). A missing
    Vector pass gives None.
    """
    passes: dict[str, dict[str, dict[str, np.ndarray]]] = {}
    for name, pixels in _open(path).items():
        layer_name, pass_name, channel = _split(name)
        passes.setdefault(layer_name, {}).setdefault(pass_name, {})[channel] = pixels
    if layer is None:
        candidates = [name for name, layer_passes in passes.items() if "Depth" in layer_passes]
        if len(candidates) != 1:
            raise ValueError(f"{path}: need exactly one view layer with a Depth pass, found {candidates}")
        layer = candidates[0]
    if layer not in passes:
        raise KeyError(f"{path}: no view layer {layer!r}; layers: {sorted(passes)}")
    found = passes[layer]

    index_pass = next((p for p in _INDEX_PASSES if p in found), None)
    if "Depth" not in found or index_pass is None:
        raise KeyError(f"{path}: layer {layer!r} needs Depth and Object Index passes, has {sorted(found)}")
    depth = found["Depth"]["Z"].astype(np.float32, copy=False)  # freshly decoded: safe to edit in place
    depth[depth >= BACKGROUND_DEPTH] = np.inf
    return Passes(
        depth=depth,
        vector=np.stack([found["Vector"][c] for c in "XYZW"], axis=-1, dtype=np.float32)
        if "Vector" in found else None,
        index=np.rint(found[index_pass]["X"]).astype(np.int32),
    )
