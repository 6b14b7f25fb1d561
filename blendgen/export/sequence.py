"""Export one rendered sequence (``renders/<seq>/``) into the dataset layout (README, "Dataset layout")."""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import cv2
import numpy as np

from blendgen.conventions import frame_name
from blendgen.exr import read_passes
from blendgen.export import depth as depth_products
from blendgen.export.corridor import corridor_csv
from blendgen.export.disparity import disparity_range, ground_truth_disparity, matched_disparity
from blendgen.export.files import place_rgb_png, write_npy, write_text
from blendgen.export.final import final_jobs
from blendgen.export.flow import frame_flows, known_flow, occlusion_mask
from blendgen.export.localisation import localisation_csv
from blendgen.export.mot import write_mot
from blendgen.export.objects import frame_records, labels_document, labels_json
from blendgen.export.outputs import resolve_outputs
from blendgen.export.silhouettes import load_meshes
from blendgen.export.source import RenderedSequence
from blendgen.export.visdrone import visdrone_text
from blendgen.formats.cam import write_cam
from blendgen.formats.dpt import write_dpt
from blendgen.formats.flo import write_flo
from blendgen.formats.flow_viz import write_flow_viz
from blendgen.formats.kitti import write_kitti_disparity, write_kitti_flow
from blendgen.formats.masks import write_mask16, write_mask8
from blendgen.formats.pfm import write_pfm
from blendgen.formats.sintel_disparity import write_sintel_disparity


@dataclass
class SequenceExport:
    name: str
    outputs: dict[str, bool]
    labels: dict  # the canonical labels document (training/objects/<seq>.json)


@dataclass
class _Frame:
    """What one left EXR gives, read once and kept while the next frame needs it."""
    ids: np.ndarray  # Object Index pass (H,W) int32
    planar: np.ndarray
    forward: np.ndarray | None
    backward: np.ndarray | None


class _Layout:
    """Paths of one sequence's files under the dataset root."""

    def __init__(self, root: Path, sequence: str):
        self.root, self.sequence = root, sequence

    def training(self, product: str, frame: int, suffix: str) -> Path:
        return self.root / "training" / product / self.sequence / f"{frame_name(frame)}{suffix}"


def _read_frame(seq: RenderedSequence, index: int, with_flow: bool) -> _Frame:
    passes = read_passes(seq.exr("left", index + 1))
    planar = depth_products.planar_depth(passes.depth)
    background = np.isinf(planar)
    forward = backward = None
    if with_flow:
        last = seq.frame_count - 1
        forward, backward = frame_flows(
            passes.vector, background, seq.K("left"), seq.camera_pose(index),
            pose_prev=seq.camera_pose(index - 1) if index > 0 else None,
            pose_next=seq.camera_pose(index + 1) if index < last else None,
        )
    return _Frame(passes.index, planar, forward, backward)


def _write_flow_npy(path: Path, forward: np.ndarray, backward: np.ndarray) -> None:
    write_npy(path, np.concatenate([forward, backward], axis=-1))


def _write_invalid(path: Path, forward: np.ndarray) -> None:
    write_mask8(path, ~known_flow(forward))


def _write_occlusions(path: Path, forward: np.ndarray, backward_next: np.ndarray) -> None:
    write_mask8(path, occlusion_mask(forward, backward_next))


def _write_radial_depth(path: Path, planar: np.ndarray, K: np.ndarray) -> None:
    write_dpt(path, depth_products.radial_depth(planar, K))


def _write_true_disparities(out: _Layout, frame: int, planar: np.ndarray, K: np.ndarray, baseline: float) -> None:
    truth = ground_truth_disparity(planar, K, baseline)
    write_sintel_disparity(out.training("disparities", frame, ".png"), truth)
    write_kitti_disparity(out.training("disparities_kitti", frame, ".png"), truth, truth > 0)
    write_pfm(out.training("disparities_pfm", frame, ".pfm"), truth)


def _write_matched_disparity(path: Path, left_png: Path, right_png: Path, planar: np.ndarray,
                             K: np.ndarray, baseline: float) -> None:
    left = cv2.imread(str(left_png), cv2.IMREAD_COLOR)
    right = cv2.imread(str(right_png), cv2.IMREAD_COLOR)
    nearest = float(np.min(planar, where=planar > 0, initial=np.inf))
    max_disparity = float(K[0, 0]) * baseline / nearest  # 0 when all background (inf)
    write_pfm(path, matched_disparity(left, right, disparity_range(max_disparity, left.shape[1])))


def _flow_jobs(out: _Layout, frame: int, current: _Frame, following: _Frame | None,
               backward_flo: bool) -> list[Callable[[], None]]:
    forward, backward = current.forward, current.backward
    jobs = [partial(_write_flow_npy, out.training("flow_npy", frame, ".npy"), forward, backward)]
    if frame > 1 and backward_flo:
        jobs.append(partial(write_flo, out.training("flow_backward", frame, ".flo"), backward))
    if following is not None:  # the last frame has no forward flow
        jobs += [
            partial(write_flo, out.training("flow", frame, ".flo"), forward),
            partial(write_flow_viz, out.training("flow_viz", frame, ".png"), forward),
            partial(write_kitti_flow, out.training("flow_kitti", frame, ".png"), forward),  # valid = finite
            partial(_write_invalid, out.training("invalid", frame, ".png"), forward),
            partial(_write_occlusions, out.training("occlusions", frame, ".png"), forward, following.backward),
        ]
    return jobs


def _frame_jobs(out, seq, flags, index, current: _Frame, following: _Frame | None) -> list[Callable[[], None]]:
    """Every file write of the frame at 0-based ``index``, as independent jobs."""
    frame = index + 1
    K = seq.K("left")
    jobs = [partial(place_rgb_png, seq.png("left", frame), out.training("clean", frame, ".png"))]
    if seq.stereo:
        jobs += [partial(place_rgb_png, seq.png("left", frame), out.training("clean_left", frame, ".png")),
                 partial(place_rgb_png, seq.png("right", frame), out.training("clean_right", frame, ".png"))]
    jobs += final_jobs(seq, frame, out.training)
    if flags["flow"]:
        jobs += _flow_jobs(out, frame, current, following, flags["backward_flow"])
    if flags["depth"]:
        jobs += [partial(write_dpt, out.training("depth", frame, ".dpt"), current.planar),
                 partial(write_cam, out.training("camdata_left", frame, ".cam"), K, seq.camera_pose(index))]
    if flags["radial_depth"]:
        jobs.append(partial(_write_radial_depth, out.training("depth_radial", frame, ".dpt"), current.planar, K))
    baseline = seq.metadata["baseline"]
    if seq.stereo and flags["disparity"]:
        jobs.append(partial(_write_true_disparities, out, frame, current.planar, K, baseline))
    if seq.stereo and flags["stereo_matching"]:
        jobs.append(partial(_write_matched_disparity, out.training("disparities_sgbm", frame, ".pfm"),
                            seq.png("left", frame), seq.png("right", frame), current.planar, K, baseline))
    if flags["masks"]:
        jobs.append(partial(write_mask16, out.training("instance_masks", frame, ".png"), current.ids))
    return jobs


def export_sequence(render_dir: str | Path, root: str | Path, outputs: dict | None = None,
                    log: Callable[[str], None] = print) -> SequenceExport:
    """Export ``render_dir`` (a ``renders/<seq>/``) into the dataset at ``root``.

    ``outputs`` overrides some of the recipe's ``outputs`` flags (see blendgen.export.outputs). Writes the
    per-frame ``training/`` products, the canonical labels and the per-sequence annotation files
    (MOT, VisDrone, localisation); COCO and YOLO span all sequences (see export_dataset).
    """
    seq = RenderedSequence.load(render_dir)
    flags = resolve_outputs(seq.metadata, outputs)
    out = _Layout(Path(root), seq.name)
    meshes = load_meshes(seq.directory / "meshes.npz")
    width, height = seq.size
    records: list[dict] = []
    # Files are encoded and written on worker threads (PNG encoding and NumPy release the GIL)
    # while the main thread reads the next EXR; a frame's writes are awaited after the next
    # frame's are submitted, so at most two frames of arrays are held.
    with ThreadPoolExecutor(max_workers=len(os.sched_getaffinity(0))) as pool:
        pending: list = []
        current = _read_frame(seq, 0, flags["flow"])
        for index in range(seq.frame_count):
            # the occlusion mask of frame t needs the backward flow of t+1: read one frame ahead
            following = _read_frame(seq, index + 1, flags["flow"]) if index + 1 < seq.frame_count else None
            submitted = [pool.submit(job) for job in _frame_jobs(out, seq, flags, index, current, following)]
            records += frame_records(seq.metadata["frames"][index], seq.drone_names(), current.ids,
                                     meshes, seq.K("left"), width, height)
            for future in pending:
                future.result()  # re-raises a failed write
            pending, current = submitted, following
        for future in pending:
            future.result()
    labels = labels_document(seq.name, width, height, seq.metadata["fps"], seq.frame_count, records)
    write_text(out.root / "training" / "objects" / f"{seq.name}.json", labels_json(labels))
    clean = [out.training("clean", frame, ".png") for frame in range(1, seq.frame_count + 1)]
    if flags["mot"]:
        write_mot(out.root / "mot" / seq.name, labels, clean)
    if flags["visdrone"]:
        write_text(out.root / "visdrone" / f"{seq.name}.txt", visdrone_text(labels))
    if flags["localisation"]:
        write_text(out.root / "localisation" / f"{seq.name}.csv", localisation_csv(labels))
    if seq.metadata.get("scene") == "corridor":
        write_text(out.root / "training" / "corridor" / f"{seq.name}.csv", corridor_csv(seq.metadata))
    log(f"exported {seq.name}: {seq.frame_count} frames -> {out.root}")
    return SequenceExport(seq.name, flags, labels)
