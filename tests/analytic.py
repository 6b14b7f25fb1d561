"""Ground truth predicted from geometry alone: every (sub-)pixel's surface point, from its depth along
the (sub-)pixel-centre ray, moved with the part its Object Index names (poses from the metadata) and
projected again; background points (infinite depth) turn with the camera only. Also the projected
rectangle of a box target, for pixel-centre coverage rules."""

import numpy as np

from blendgen import conventions


def _moved_points(seq, depth, objects, index, to_index, K):
    """Each sample's surface point moved to frame ``to_index``, in that frame's camera coordinates (n,3),
    with the sample rays (n,3) and which depths are finite (n,)."""
    h, w = depth.shape
    pose_t, pose_s = seq.camera_pose(index), seq.camera_pose(to_index)
    rays = conventions.pixel_rays(K, w, h).reshape(-1, 3)
    finite = np.isfinite(depth).reshape(-1)
    points = rays * np.where(finite, depth.reshape(-1), 1.0)[:, None]
    world = points @ pose_t[:3, :3].T + pose_t[:3, 3]
    flat = objects.reshape(-1)
    for number, motion in seq.object_motions(index, to_index).items():
        mine = flat == number
        world[mine] = world[mine] @ motion[:3, :3].T + motion[:3, 3]
    return conventions.world_to_camera(pose_s, world), rays, finite


def predicted_flow(seq, depth, objects, index, to_index, scale=1):
    """Flow (h,w,2) in standard-resolution px from frame ``index`` to ``to_index`` (0-based) of samples
    on the grid ``scale`` times finer than the image."""
    K = conventions.supersampled_intrinsics(seq.K("left"), scale)
    h, w = depth.shape
    seen, rays, finite = _moved_points(seq, depth, objects, index, to_index, K)
    pose_t, pose_s = seq.camera_pose(index), seq.camera_pose(to_index)
    directions = (rays @ pose_t[:3, :3].T) @ pose_s[:3, :3]  # background: rotation only
    seen[~finite] = directions[~finite]
    grid = np.stack(np.meshgrid(np.arange(w), np.arange(h)), -1)
    return (conventions.project(K, seen).reshape(h, w, 2) - grid) / scale


def predicted_depth(seq, depth, objects, index, to_index):
    """Planar depth (H,W) in the camera of frame ``to_index`` of each pixel's moved surface point (inf for
    the background; <= 0 behind that camera)."""
    seen, _, finite = _moved_points(seq, depth, objects, index, to_index, seq.K("left"))
    return np.where(finite, seen[:, 2], np.inf).reshape(depth.shape)


def box_rectangle(seq, frame_index, drone_id, size):
    """(left, right, top, bottom) image coordinates (pixel-centre convention) bounding the projection of
    the box target ``drone_id`` (``size`` in its body frame, centred) at ``frame_index``. For a thin plate
    facing the camera this is its silhouette up to ~0.1 px at the corners (the back face peeks out)."""
    drone = next(d for d in seq.metadata["frames"][frame_index]["drones"] if d["id"] == drone_id)
    body = np.asarray(drone["world_from_body"])
    half = np.asarray(size) / 2
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * half
    world = corners @ body[:3, :3].T + body[:3, 3]
    pixels = conventions.project(seq.K("left"), conventions.world_to_camera(seq.camera_pose(frame_index), world))
    return pixels[:, 0].min(), pixels[:, 0].max(), pixels[:, 1].min(), pixels[:, 1].max()


def inside(rectangle, width, height, scale=1, margin=0.0):
    """(H,W) bool: (sub-)pixel centres inside the rectangle (pixel-centre rule), shrunk by ``margin`` px
    (negative: grown); ``scale`` > 1 tests the centres of the finer grid."""
    left, right, top, bottom = rectangle
    offsets = (np.arange(scale) + 0.5) / scale - 0.5
    x = (np.arange(width)[:, None] + offsets[None, :]).reshape(-1)
    y = (np.arange(height)[:, None] + offsets[None, :]).reshape(-1)
    cols = (x >= left + margin) & (x <= right - margin)
    rows = (y >= top + margin) & (y <= bottom - margin)
    return rows[:, None] & cols[None, :]


def near_edge(rectangle, width, height, distance):
    """(H,W) bool: pixel centres within ``distance`` px of the rectangle's outline."""
    return inside(rectangle, width, height, margin=-distance) & ~inside(rectangle, width, height, margin=distance)
