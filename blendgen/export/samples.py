"""The point-sampled data passes of one frame and view as ground-truth fields.

A render's data layer gives, per sample, the planar depth, the Object Index and the Vector pass of
one ray through a (sub-)pixel centre (conventions, "Point samples"). Here they become depth (inf on
the background), object indices and forward/backward flow in pixels of the standard resolution, the
background's flow being the camera-rotation flow at infinity. Through a distorting lens (``camera.lens``)
the depth pass holds the distance along each pixel's ray, made planar here, and the flow is that of each
pixel's surface point reprojected through the lens (flow.reprojected_flow). The standard-resolution samples come
from the frame EXR, or for odd supersample k > 1 from the super-resolved ones' central sub-pixels.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from blendgen.conventions import central_subsample, standard_data_rendered
from blendgen.exr import read_passes
from blendgen.export.depth import planar_depth
from blendgen.export.flow import frame_flows, reprojected_flow
from blendgen.export.source import ExportError, RenderedSequence


@dataclass
class Samples:
    """Fields of one view and frame, on the standard grid (scale 1) or the k-times finer one (scale k)."""

    scale: int
    depth: np.ndarray  # (h,w) float32 planar depth, m; inf = background
    objects: np.ndarray  # (h,w) int32 Object Index: 0 = no drone, else metadata "objects" index
    forward: np.ndarray | None  # (h,w,2) float32 flow to t+1, standard-resolution px; NaN = unknown
    backward: np.ndarray | None  # (h,w,2) the same to t-1

    def central(self) -> Samples:
        """The pixel-centre samples of a super-resolved field (odd scale)."""
        def pick(a):
            return None if a is None else np.ascontiguousarray(central_subsample(a, self.scale))

        return replace(self, scale=1, depth=pick(self.depth), objects=pick(self.objects),
                       forward=pick(self.forward), backward=pick(self.backward))


def _read(seq: RenderedSequence, view: str, index: int, scale: int, with_flow: bool) -> Samples:
    frame = index + 1
    path = seq.superres(view, frame) if scale > 1 else seq.exr(view, frame)
    passes = read_passes(path)
    expected = (seq.size[1] * scale, seq.size[0] * scale)
    if passes.depth.shape != expected:
        raise ExportError(f"{path}: {passes.depth.shape[1]}x{passes.depth.shape[0]} px, expected "
                          f"{expected[1]}x{expected[0]} (resolution {seq.size[0]}x{seq.size[1]} x {scale})")
    objects = passes.index
    known = len(seq.object_tables[0])
    if objects.min() < 0 or objects.max() >= known:
        raise ExportError(f"{path}: Object Index {int(objects.max())} is not in the metadata's objects")
    depth = planar_depth(passes.depth)
    lens = seq.lens(view, scale)
    if lens.distorted:  # Cycles' custom camera stores the distance along the ray: radial depth
        depth /= np.linalg.norm(seq.rays(view, scale), axis=-1).astype(np.float32)
    forward = backward = None
    if with_flow:
        last = seq.frame_count - 1
        pose = seq.camera_pose(index, view)
        pose_prev = seq.camera_pose(index - 1, view) if index > 0 else None
        pose_next = seq.camera_pose(index + 1, view) if index < last else None
        if lens.distorted:
            rays = seq.rays(view, scale)
            forward = reprojected_flow(depth, objects, lens, rays, pose, pose_next,
                                       seq.object_motions(index, index + 1) if pose_next is not None else {})
            backward = reprojected_flow(depth, objects, lens, rays, pose, pose_prev,
                                        seq.object_motions(index, index - 1) if pose_prev is not None else {})
        else:
            forward, backward = frame_flows(passes.vector, np.isinf(depth), lens.K, pose, pose_prev, pose_next)
        if scale > 1:  # sub-pixels -> pixels of the standard resolution
            forward /= scale
            backward /= scale
    return Samples(scale, depth, objects, forward, backward)


def read_samples(seq: RenderedSequence, view: str, index: int, with_flow: bool,
                 keep_fine: bool = True) -> tuple[Samples, Samples | None]:
    """(standard-resolution samples, super-resolved samples) of the frame at 0-based ``index``; the
    latter is None when supersample is 1 or ``keep_fine`` is false."""
    k = seq.supersample
    standard = _read(seq, view, index, 1, with_flow) if standard_data_rendered(k) else None
    fine = _read(seq, view, index, k, with_flow) if k > 1 and (keep_fine or standard is None) else None
    if standard is None:
        standard = fine.central()
    return standard, fine if keep_fine else None
