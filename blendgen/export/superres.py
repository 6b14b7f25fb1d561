"""What the k x k sub-pixel samples of each pixel give beyond its centre sample: per-instance coverage,
Spring-style detail maps, and maps that hold only where all sub-pixels agree (rigid, sky)."""

from __future__ import annotations

import warnings
from functools import partial
from pathlib import Path

import numpy as np

from blendgen.atomic import atomic_write
from blendgen.conventions import subsamples
from blendgen.export.disparity import ground_truth_disparity
from blendgen.export.samples import Samples
from blendgen.export.source import RenderedSequence
from blendgen.export.spring import SpringLayout
from blendgen.formats.masks import write_mask8
from blendgen.formats.npz import write_npz
from blendgen.formats.spring import write_dsp5, write_flo5

DETAIL_THRESHOLD = 1.0  # px: Spring's detail map: a sub-pixel this far from the pixel's median


def coverage(fine_ids: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """(ids (N,) uint16, shares (N,H,W) float32) of the drones any sub-pixel sees: the share of each
    pixel's k*k sub-pixels showing drone ids[i], in steps of 1/k^2."""
    grouped = subsamples(fine_ids, k)
    ids = np.unique(grouped[grouped > 0]).astype(np.uint16)
    shares = np.stack([(grouped == i).sum(axis=-1) for i in ids]) if len(ids) else \
        np.zeros((0, *grouped.shape[:2]), np.int64)
    return ids, (shares / np.float32(k * k)).astype(np.float32)


def detail_map(fine: np.ndarray, k: int) -> np.ndarray:
    """(H,W) bool: some sub-pixel's value (flow (kH,kW,2) or disparity (kH,kW)) lies more than
    DETAIL_THRESHOLD px from the per-component median of its pixel's sub-pixels; unknown (NaN)
    sub-pixels are left out."""
    grouped = subsamples(fine if fine.ndim == 3 else fine[..., None], k)  # (H,W,k*k,C)
    values = np.where(np.isfinite(grouped).all(axis=-1, keepdims=True), grouped, np.nan)
    if np.isnan(values).any():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # no known sub-pixel: NaN median, no detail
            median = np.nanmedian(values, axis=2, keepdims=True)
    else:
        median = np.median(values, axis=2, keepdims=True)  # much faster than nanmedian
    with np.errstate(invalid="ignore"):
        distance = np.sqrt(((values - median) ** 2).sum(axis=-1))
    return (distance > DETAIL_THRESHOLD).any(axis=-1)


def all_subsamples(fine_mask: np.ndarray, k: int) -> np.ndarray:
    """(H,W) bool: ``fine_mask`` (kH,kW) holds at every sub-pixel of the pixel."""
    return subsamples(fine_mask, k).all(axis=-1)


def _write_coverage(path: Path, fine_ids: np.ndarray, k: int) -> None:
    ids, shares = coverage(fine_ids, k)
    with atomic_write(path) as tmp:
        write_npz(tmp, {"ids": ids, "coverage": shares})


def _write_detail(path: Path, fine: np.ndarray, k: int) -> None:
    write_mask8(path, detail_map(fine, k))


def superres_jobs(seq: RenderedSequence, flags: dict, index: int, fine: Samples, training, spring: SpringLayout,
                  forward: bool, backward: bool) -> list:
    """The writes of one frame's super-resolved products: coverage and detail maps under ``training/``
    (``training(product, frame, suffix)`` names a file), flow and disparity in the Spring tree;
    ``forward``/``backward``: that flow is known."""
    frame, k = index + 1, fine.scale
    jobs = []
    if flags["masks"]:
        drone_of = seq.object_tables[0]
        jobs.append(partial(_write_coverage, training("coverage", frame, ".npz"), drone_of[fine.objects], k))
    if flags["flow"] and forward:
        jobs += [partial(_write_detail, training("detail", frame, ".png"), fine.forward, k),
                 partial(write_flo5, spring.file("flow_FW_left", frame, ".flo5"), fine.forward)]
    if flags["flow"] and backward and flags["backward_flow"]:
        jobs += [partial(_write_detail, training("detail_backward", frame, ".png"), fine.backward, k),
                 partial(write_flo5, spring.file("flow_BW_left", frame, ".flo5"), fine.backward)]
    if seq.stereo and flags["disparity"]:
        disparity = ground_truth_disparity(fine.depth, seq.K("left"), seq.metadata["baseline"])
        jobs += [partial(_write_detail, training("detail_disparity", frame, ".png"), disparity, k),
                 partial(write_dsp5, spring.file("disp1_left", frame, ".dsp5"), disparity)]
    return jobs
