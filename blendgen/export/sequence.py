"""Export one rendered sequence (``renders/<seq>/``) into the dataset layout (README, "Dataset layout")."""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import cv2
import numpy as np

from blendgen.atomic import collect_written, remove, remove_temporaries, remove_temporaries_of
from blendgen.conventions import frame_name
from blendgen.export import depth as depth_products
from blendgen.export.corridor import corridor_csv
from blendgen.export.disparity import disparity_range, ground_truth_disparity, matched_disparity
from blendgen.export.files import place_rgb_png, write_npy, write_text
from blendgen.export.final import FinalPass
from blendgen.export.flow import known_flow, reprojected_flow
from blendgen.export.localisation import localisation_csv
from blendgen.export.mot import sequence_folder, write_mot
from blendgen.export.objects import frame_records, labels_document, labels_json
from blendgen.export.occlusion import flow_occlusions, moved_depth, stereo_occlusions
from blendgen.export.outputs import resolve_outputs
from blendgen.export.samples import Samples, read_samples
from blendgen.export.silhouettes import load_meshes
from blendgen.export.source import RenderedSequence
from blendgen.export.spring import SpringLayout, link_spring_tree
from blendgen.export.superres import all_subsamples, superres_jobs
from blendgen.export.visdrone import visdrone_text
from blendgen.formats.calibration import write_calibration
from blendgen.formats.cam import write_cam
from blendgen.formats.dpt import write_dpt
from blendgen.formats.flo import write_flo
from blendgen.formats.flow_viz import FlowScale, write_sequence_flow_viz
from blendgen.formats.kitti import write_kitti_disparity, write_kitti_flow
from blendgen.formats.masks import write_mask16, write_mask8, write_labels8
from blendgen.formats.pfm import write_pfm
from blendgen.formats.sintel_disparity import write_sintel_disparity


@dataclass
class _Frame:
    """What one frame's EXRs give, read once and kept while a neighbouring frame needs it."""
    left: Samples  # the left view's pixel-centre samples
    fine: Samples | None  # the left view's super-resolved samples (supersample > 1); dropped once used
    right_depth: np.ndarray | None  # the right view's planar depth (stereo occlusions)
    ids: np.ndarray  # (H,W) drone id per pixel, 0 = none
    parts: np.ndarray  # (H,W) part label per pixel (conventions PART_*)


class _Layout:
    """Paths of one sequence's files under the dataset root."""

    def __init__(self, root: Path, sequence: str):
        self.root, self.sequence = root, sequence
        self.spring = SpringLayout(root, sequence)
        self.labels = root / "training" / "objects" / f"{sequence}.json"
        self.calibration = root / "training" / "calibration" / f"{sequence}.yaml"
        self.corridor = root / "training" / "corridor" / f"{sequence}.csv"
        self.mot = sequence_folder(root / "mot", sequence)
        self.visdrone = root / "visdrone" / f"{sequence}.txt"
        self.localisation = root / "localisation" / f"{sequence}.csv"
        self.video = root / "video" / sequence

    def training(self, product: str, frame: int, suffix: str) -> Path:
        return self.root / "training" / product / self.sequence / f"{frame_name(frame)}{suffix}"

    def existing(self) -> list[Path]:
        """Every file and folder (or link) of this sequence's export that exists (COCO, YOLO and torchvision/
        span the dataset)."""
        folders = [p for p in (self.root / "training").glob(f"*/{self.sequence}") if p.is_dir() or p.is_symlink()]
        files = [self.labels, self.calibration, self.corridor, self.mot, self.visdrone, self.localisation,
                 self.spring.folder, self.video]
        return sorted(folders) + [p for p in files if p.exists() or p.is_symlink()]

    def remove_temporaries(self) -> None:
        """Delete what writers of this sequence's export that were killed mid-write left (its files stay)."""
        for path in self.existing():
            if path.is_dir() and not path.is_symlink():
                remove_temporaries(path)
        for path in (self.labels, self.calibration, self.corridor, self.visdrone, self.localisation):
            remove_temporaries_of(path)


def sequence_files(root: str | Path, sequence: str) -> list[Path]:
    """Every file of one sequence's export under the dataset ``root``, sorted."""
    found = []
    for path in _Layout(Path(root), sequence).existing():
        found += sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
    return found


def remove_sequence_export(root: str | Path, sequence: str) -> None:
    """Delete what an earlier export of ``sequence`` wrote (so no stale frame outlives a shorter one)."""
    for path in _Layout(Path(root), sequence).existing():
        remove(path)


def _read_frame(seq: RenderedSequence, index: int, flags: dict) -> _Frame:
    left, fine = read_samples(seq, "left", index, flags["flow"])
    right = None
    if seq.stereo and flags["disparity"]:
        right = read_samples(seq, "right", index, False, keep_fine=False)[0].depth
    drone_of, part_of = seq.object_tables
    return _Frame(left, fine, right, drone_of[left.objects], part_of[left.objects])


def _write_flow_npy(path: Path, forward: np.ndarray, backward: np.ndarray) -> None:
    write_npy(path, np.concatenate([forward, backward], axis=-1))


def _write_invalid(path: Path, forward: np.ndarray) -> None:
    write_mask8(path, ~known_flow(forward))


def _moved_depth(seq: RenderedSequence, frame: _Frame, index: int, to_index: int) -> np.ndarray:
    """Depth at ``to_index`` of the frame's surface points, moved with their parts (occlusion.moved_depth)."""
    here = frame.left
    return moved_depth(here.depth, here.objects, seq.rays("left"), seq.camera_pose(index), seq.camera_pose(to_index),
                       seq.object_motions(index, to_index))


def _write_flow_occlusions(unmatched_path: Path, out_of_frame_path: Path, flow: np.ndarray, z_there: np.ndarray,
                           other: _Frame) -> np.ndarray:
    """Pixels not seen in the ``other`` frame (occluded or out of frame), and those out of frame alone;
    returns the former."""
    occluded, out_of_frame = flow_occlusions(flow, z_there, other.left.depth)
    write_mask8(unmatched_path, occluded | out_of_frame)
    write_mask8(out_of_frame_path, out_of_frame)
    return occluded | out_of_frame


def _write_backward_occlusions(out: _Layout, seq: RenderedSequence, index: int, frame: _Frame,
                               previous: _Frame) -> None:
    _write_flow_occlusions(out.training("occlusions_backward", index + 1, ".png"),
                           out.training("outofframe_flow_backward", index + 1, ".png"), frame.left.backward,
                           _moved_depth(seq, frame, index, index - 1), previous)


def _write_forward_geometry(out: _Layout, seq: RenderedSequence, flags: dict, index: int, frame: _Frame,
                            following: _Frame) -> None:
    """What the frame's surface points moved to the next frame give (one moved_depth for all): the forward
    flow's occlusion masks and KITTI's flow_noc (flow valid where seen at t+1), and KITTI's disp_occ_1,
    the disparity at t+1 of each pixel's point at its frame-t position (stereo)."""
    number = index + 1
    z = _moved_depth(seq, frame, index, index + 1)
    if flags["flow"]:
        forward = frame.left.forward
        unseen = _write_flow_occlusions(out.training("occlusions", number, ".png"),
                                        out.training("outofframe_flow", number, ".png"), forward, z, following)
        write_kitti_flow(out.training("flow_kitti_noc", number, ".png"), forward, ~unseen)
    if seq.stereo and flags["disparity"]:
        # 0 (invalid) on the sky and for points behind the next camera
        next_disparity = ground_truth_disparity(z, seq.K("left"), seq.metadata["baseline"])
        write_kitti_disparity(out.training("disparities_kitti_next", number, ".png"), next_disparity)


def _write_stereo_occlusions(out: _Layout, seq: RenderedSequence, index: int, frame: _Frame) -> None:
    """Left pixels hidden in the right view, and those out of its frame. Through a distorting lens a point
    does not stay on its row: it is reprojected into the right camera (the flow occlusions' z-test)."""
    lens, here = seq.lens("left"), frame.left
    if lens.distorted:
        pose, right = seq.camera_pose(index, "left"), seq.camera_pose(index, "right")
        z = moved_depth(here.depth, here.objects, seq.rays("left"), pose, right, {})
        landing = reprojected_flow(here.depth, here.objects, lens, seq.rays("left"), pose, right, {})
        occluded, out_of_frame = flow_occlusions(landing, z, frame.right_depth)
    else:
        occluded, out_of_frame = stereo_occlusions(here.depth, frame.right_depth, float(lens.K[0, 0]),
                                                   seq.metadata["baseline"])
    frame_number = index + 1
    write_mask8(out.training("occlusions_stereo", frame_number, ".png"), occluded)
    write_mask8(out.training("outofframe", frame_number, ".png"), out_of_frame)


def _write_radial_depth(path: Path, planar: np.ndarray, rays: np.ndarray) -> None:
    write_dpt(path, depth_products.radial_depth(planar, rays))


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


def _write_scene_maps(out: _Layout, frame: int, samples: Samples) -> None:
    """Rigid (every sub-pixel shows the static scene: camera-only motion) and sky (every sub-pixel
    shows the background) maps."""
    k = samples.scale
    write_mask8(out.training("rigid", frame, ".png"), all_subsamples(samples.objects == 0, k))
    write_mask8(out.training("sky", frame, ".png"), all_subsamples(np.isinf(samples.depth), k))


def _flow_jobs(out: _Layout, seq: RenderedSequence, flags: dict, index: int, current: _Frame,
               previous: _Frame | None, following: _Frame | None) -> list[Callable[[], None]]:
    frame = index + 1
    forward, backward = current.left.forward, current.left.backward
    jobs = [partial(_write_flow_npy, out.training("flow_npy", frame, ".npy"), forward, backward),
            partial(_write_scene_maps, out, frame, current.left if current.fine is None else current.fine)]
    if previous is not None and flags["backward_flow"]:  # the first frame has no backward flow
        jobs += [
            partial(write_flo, out.training("flow_backward", frame, ".flo"), backward),
            partial(_write_backward_occlusions, out, seq, index, current, previous),
        ]
    if following is not None:  # the last frame has no forward flow
        jobs += [
            partial(write_flo, out.training("flow", frame, ".flo"), forward),
            partial(write_kitti_flow, out.training("flow_kitti", frame, ".png"), forward),  # valid = finite
            partial(_write_invalid, out.training("invalid", frame, ".png"), forward),
        ]
    return jobs


def _frame_jobs(out, seq, flags, index, current: _Frame, previous: _Frame | None,
                following: _Frame | None) -> list[Callable[[], None]]:
    """Every file write of the frame at 0-based ``index`` but its final pass, as independent jobs."""
    frame = index + 1
    K = seq.K("left")
    jobs = [partial(place_rgb_png, seq.png("left", frame), out.training("clean", frame, ".png"))]
    if seq.stereo:
        jobs += [partial(place_rgb_png, seq.png("left", frame), out.training("clean_left", frame, ".png")),
                 partial(place_rgb_png, seq.png("right", frame), out.training("clean_right", frame, ".png"))]
    if flags["flow"]:
        jobs += _flow_jobs(out, seq, flags, index, current, previous, following)
    if flags["depth"]:
        jobs += [partial(write_dpt, out.training("depth", frame, ".dpt"), current.left.depth),
                 partial(write_cam, out.training("camdata_left", frame, ".cam"), K, seq.camera_pose(index))]
    if flags["radial_depth"]:
        jobs.append(partial(_write_radial_depth, out.training("depth_radial", frame, ".dpt"), current.left.depth,
                            seq.rays("left")))
    baseline = seq.metadata["baseline"]
    if seq.stereo and flags["disparity"]:
        jobs += [partial(_write_true_disparities, out, frame, current.left.depth, K, baseline),
                 partial(_write_stereo_occlusions, out, seq, index, current)]
    if following is not None and (flags["flow"] or seq.stereo and flags["disparity"]):
        jobs.append(partial(_write_forward_geometry, out, seq, flags, index, current, following))
    if seq.stereo and flags["stereo_matching"]:
        jobs.append(partial(_write_matched_disparity, out.training("disparities_sgbm", frame, ".pfm"),
                            seq.png("left", frame), seq.png("right", frame), current.left.depth, K, baseline))
    if flags["masks"]:
        jobs += [partial(write_mask16, out.training("instance_masks", frame, ".png"), current.ids),
                 partial(write_labels8, out.training("parts", frame, ".png"), current.parts)]
    if current.fine is not None:
        jobs += superres_jobs(seq, flags, index, current.fine, out.training, out.spring,
                              forward=following is not None, backward=previous is not None)
    return jobs


@dataclass
class ExportedFrame:
    """A frame's export: the files it wrote, and ``state``, what the sequence's own files need of the frame
    (JSON: its label records as text, its forward flow's colour-scale counts, its auto-exposure meter), so
    that a resumed export makes them without reading the frame again."""
    files: list[Path]
    state: dict


def _collected(job: Callable[[], None], files: list[Path]) -> None:
    with collect_written(files):
        job()


def export_sequence(source: str | Path | RenderedSequence, root: str | Path, outputs: dict | None = None,
                    log: Callable[[str], None] = print,
                    on_frame: Callable[[int, float, ExportedFrame], None] | None = None,
                    done: dict[int, dict] | None = None, frames: tuple[int, int] | None = None) -> None:
    """Export ``source`` (a ``renders/<seq>/`` folder, or the RenderedSequence loaded from one) into the
    dataset at ``root``; ``on_frame(frame, seconds, exported)`` follows progress, once each frame's files
    are written.

    ``outputs`` overrides some of the recipe's ``outputs`` flags (see blendgen.export.outputs). Writes the
    per-frame ``training/`` products, then the sequence's own files: the canonical labels, the per-sequence
    annotation files (MOT, VisDrone, localisation), the flow colour images (one scale per sequence), the
    videos; COCO and YOLO span all sequences, as do torchvision's layouts (see
    blendgen.export.dataset.write_annotations). ``done`` ({frame: its ExportedFrame.state}) resumes an
    export of the same renders and outputs: those frames' files are in place and are not written again
    (their neighbours are read where a frame left to write needs them); without it, what an earlier export
    of the sequence wrote is removed first. ``frames`` (first, last) exports those frames alone, ahead of
    the renders of the others, which need not be there (only these frames and their neighbours are read),
    and not the sequence's own files.
    """
    seq = source if isinstance(source, RenderedSequence) else \
        RenderedSequence.load(source, None if frames is None else range(frames[0] - 1, frames[1] + 2))
    flags = resolve_outputs(seq.metadata, outputs)
    out = _Layout(Path(root), seq.name)
    done = done or {}
    count = seq.frame_count
    first, last = frames or (1, count)
    if done or frames:
        out.remove_temporaries()
    else:
        remove_sequence_export(root, seq.name)
    final = FinalPass(seq, out.training, out.video, {f: s["meter"] for f, s in done.items() if "meter" in s}, last)
    meshes = load_meshes(seq.directory / "meshes.npz")
    width, height = seq.size
    states = dict(done)
    write = {f for f in range(first, last + 1) if f not in done}
    # the frames to read: those to write and their neighbours (occlusions test against t-1 and t+1)
    read = {g for f in write for g in (f - 1, f, f + 1) if 1 <= g <= count}
    # a final pass through a video codec is made whole, by the whole export: finish() codes it as one video
    whole_final = final.videos() and frames is None
    # Files are encoded and written on worker threads (PNG encoding and NumPy release the GIL)
    # while the main thread reads the next EXRs; a frame's writes are awaited after the next
    # frame's are submitted, so at most three frames of arrays are held (the previous, the current
    # and the next one, whose depths the occlusion tests read), super-resolved samples of two.
    clock = time.monotonic()

    def written(frame, futures, files, state, scale):
        nonlocal clock
        for future in futures:
            future.result()  # re-raises a failed write
        if frame not in write:
            return
        if scale is not None:
            state["flow_scale"] = scale.counts.tolist()
        states[frame] = state
        now = time.monotonic()
        if on_frame is not None:
            on_frame(frame, now - clock, ExportedFrame(sorted(files), state))
        clock = now

    with ThreadPoolExecutor(max_workers=len(os.sched_getaffinity(0))) as pool:
        pending = None
        span = range(max(first - 1, 1), min(last + 1, count) + 1)
        previous, current = None, _read_frame(seq, span[0] - 1, flags) if span[0] in read else None
        for frame in span:
            index = frame - 1
            following = _read_frame(seq, index + 1, flags) if frame + 1 in read else None
            futures = [pool.submit(job) for job in final.jobs(frame)] if whole_final else []
            files: list[Path] = []
            state, scale = {}, None
            if frame in write:
                jobs = _frame_jobs(out, seq, flags, index, current, previous, following)
                jobs += [] if final.videos() else final.jobs(frame)
                futures += [pool.submit(_collected, job, files) for job in jobs]
                if flags["flow"] and following is not None:  # the sequence's flow colour scale, frame by frame
                    scale = FlowScale()
                    futures.append(pool.submit(scale.add, current.left.forward))
                records = frame_records(seq.metadata["frames"][index], seq.drones(), current.ids, meshes,
                                        seq.lens("left"), width, height)
                state = {"labels": json.dumps(records, allow_nan=False), **final.state(frame)}
            if pending is not None:
                written(*pending)  # the previous frame's
            if current is not None:
                current.fine = None  # the jobs hold what they need of it
            pending, previous, current = (frame, futures, files, state, scale), current, following
        written(*pending)
    if frames is not None:
        return
    final.finish()
    if flags["flow"]:  # one colour scale for the whole sequence: once all its flow is written
        scale = FlowScale()
        for frame in range(1, count):
            scale.counts += np.asarray(states[frame]["flow_scale"], np.int64)
        write_sequence_flow_viz([(out.training("flow", f, ".flo"), out.training("flow_viz", f, ".png"))
                                 for f in range(1, count)], scale.value())
    if flags["preview"]:  # opt-in: its video and colour-map libraries load only when asked for
        from blendgen.export.preview import write_preview

        write_preview(out.video / "preview.mp4", out.training, count, seq.size, seq.metadata["fps"], flags,
                      final.final is not None)
    if seq.supersample > 1:
        link_spring_tree(seq, out.spring, out.training)
    records = [r for frame in range(1, count + 1) for r in json.loads(states[frame]["labels"])]
    labels = labels_document(seq.name, width, height, seq.metadata["fps"], count, records)
    write_text(out.labels, labels_json(labels))
    write_calibration(out.calibration, seq.lens("left"), width, height,
                      seq.metadata["baseline"] if seq.stereo else None)
    clean = [out.training("clean", frame, ".png") for frame in range(1, count + 1)]
    if flags["mot"]:
        write_mot(out.mot, labels, clean)
    if flags["visdrone"]:
        write_text(out.visdrone, visdrone_text(labels))
    if flags["localisation"]:
        write_text(out.localisation, localisation_csv(labels))
    if seq.metadata.get("scene") == "corridor":
        write_text(out.corridor, corridor_csv(seq.metadata))
    log(f"exported {seq.name}: {count} frames -> {out.root}")
