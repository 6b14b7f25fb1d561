"""Synthetic ``renders/<seq>/`` directories built analytically (no Blender): box-shaped drones
ray-cast exactly per pixel centre, written as Blender-like multilayer EXRs, PNGs, metadata.json
and meshes.npz. Used by the export tests and benchmarks/export_speed.py."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
import OpenEXR

from blendgen.conventions import frame_name, intrinsics, pixel_rays, world_to_camera

BLENDER_BACKGROUND = 1e10  # what Blender's Depth pass holds for the world

# A camera looking along world +y with OpenCV axes: x = world +x, y = world -z (down), z = world +y.
FORWARD_Y = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def pose(rotation: np.ndarray, translation) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = rotation, translation
    return m


def camera_pose(position=(0.0, 0.0, 0.0), yaw: float = 0.0) -> np.ndarray:
    """world_from_camera of a level camera looking along +y, turned right by ``yaw`` radians."""
    return pose(rot_z(-yaw) @ FORWARD_Y, position)


def box_mesh(half_extents) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned box centred on the origin: 8 vertices, 12 outward-wound triangles."""
    hx, hy, hz = half_extents
    v = np.array([[x, y, z] for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)], dtype=np.float32)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return v, np.array(faces, dtype=np.int32)


@dataclass
class Drone:
    id: int
    half_extents: tuple[float, float, float]
    positions: list  # world position of the box centre per frame
    name: str = ""
    object_class: str = "drone"  # a class of blendgen/export/classes.py


@dataclass
class Setup:
    width: int = 48
    height: int = 33
    focal: float = 40.0
    cameras: list = field(default_factory=lambda: [camera_pose()] * 3)  # left world_from_camera per frame
    drones: list = field(default_factory=list)
    scenery: list = field(default_factory=list)  # static boxes (centre, half_extents): depth, no drone index
    baseline: float | None = None  # metres; stereo when set
    fps: float = 24.0
    outputs: dict | None = None
    # hooks: vector(frame_index, index, depth) -> (H,W,4); edit_index(frame_index, index) in place
    vector: Callable | None = None
    edit_index: Callable | None = None
    # right image from the left one (default: the left image, shifted by the integer disparity 8 px)
    right_image: Callable | None = None

    @property
    def K(self) -> np.ndarray:
        return intrinsics(self.width, self.height, self.focal)


def raycast(setup: Setup, world_from_camera: np.ndarray, frame_index: int) -> tuple[np.ndarray, np.ndarray]:
    """(planar depth with BLENDER_BACKGROUND for the world, drone index) through every pixel centre."""
    rays = pixel_rays(setup.K, setup.width, setup.height)  # z = 1: ray parameter = planar depth
    directions = rays @ world_from_camera[:3, :3].T
    origin = world_from_camera[:3, 3]
    depth = np.full((setup.height, setup.width), BLENDER_BACKGROUND)
    index = np.zeros((setup.height, setup.width), np.int32)
    boxes = [(d.positions[frame_index], d.half_extents, d.id) for d in setup.drones]
    for centre, half, drone_id in [(c, h, 0) for c, h in setup.scenery] + boxes:
        o = origin - np.asarray(centre, dtype=float)
        half = np.asarray(half, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (-half - o) / directions, (half - o) / directions
        near = np.minimum(t1, t2).max(axis=-1)
        far = np.maximum(t1, t2).min(axis=-1)
        hit = (far >= near) & (near > 0) & (near < depth)
        depth[hit], index[hit] = near[hit], drone_id
    return depth, index


def relative_position(setup: Setup, drone: Drone, frame_index: int) -> np.ndarray:
    """The drone's centre in the left camera frame."""
    centre = np.asarray([drone.positions[frame_index]], dtype=float)
    return world_to_camera(setup.cameras[frame_index], centre)[0]


def write_exr(path: Path, rgb: np.ndarray, depth: np.ndarray, vector: np.ndarray, index: np.ndarray) -> None:
    """Blender's layout: the beauty layer's linear image (half float), the data layer's passes (float32)
    and its black Combined."""
    channels = {f"beauty.Combined.{c}": rgb[..., i].astype(np.float16) for i, c in enumerate("RGB")}
    channels["beauty.Combined.A"] = np.ones(depth.shape, np.float16)
    channels.update({f"data.Combined.{c}": np.zeros(depth.shape, np.float16) for c in "RGBA"})
    channels["data.Depth.Z"] = depth.astype(np.float32)
    channels.update({f"data.Vector.{c}": vector[..., i].astype(np.float32) for i, c in enumerate("XYZW")})
    channels["data.Object Index.X"] = index.astype(np.float32)
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    OpenEXR.File(header, channels).write(str(path))


def texture(height: int, width: int, seed: int = 0) -> np.ndarray:
    """Smooth random texture (H,W,3) uint8 that stereo matching can lock onto."""
    rng = np.random.default_rng(seed)
    coarse = rng.integers(0, 256, (height // 3 + 2, width // 3 + 2, 3), dtype=np.uint8)
    return cv2.resize(coarse, (width, height), interpolation=cv2.INTER_LINEAR)


def shifted_right_view(left: np.ndarray, disparity: int = 8) -> np.ndarray:
    """Right image of a fronto-parallel scene at constant disparity: right(x) = left(x + d)."""
    return np.concatenate([left[:, disparity:], left[:, -1:].repeat(disparity, axis=1)], axis=1)


def build(root: Path, name: str, setup: Setup) -> Path:
    """Write ``root/renders/<name>/`` for ``setup`` and return that directory."""
    out = root / "renders" / name
    views = ["left", "right"] if setup.baseline is not None else ["left"]
    for view in views:
        (out / view).mkdir(parents=True, exist_ok=True)
    n = len(setup.cameras)
    frames = []
    for k, left_pose in enumerate(setup.cameras):
        frame = k + 1
        depth, index = raycast(setup, left_pose, k)
        if setup.edit_index is not None:
            setup.edit_index(k, index)
        vector = np.zeros(depth.shape + (4,), np.float32)
        if setup.vector is not None:
            vector[:] = setup.vector(k, index, depth)
        left_rgb = texture(setup.height, setup.width, seed=frame)
        write_exr(out / "left" / f"{frame_name(frame)}.exr", left_rgb / 255.0, depth, vector, index)
        cv2.imwrite(str(out / "left" / f"{frame_name(frame)}.png"), left_rgb[..., ::-1])
        cameras = {"left": {"world_from_camera": left_pose.tolist()}}
        if setup.baseline is not None:
            right_pose = left_pose.copy()
            right_pose[:3, 3] += left_pose[:3, 0] * setup.baseline
            cameras["right"] = {"world_from_camera": right_pose.tolist()}
            right_rgb = (setup.right_image or shifted_right_view)(left_rgb)
            right_depth, right_index = raycast(setup, right_pose, k)
            write_exr(out / "right" / f"{frame_name(frame)}.exr", right_rgb / 255.0, right_depth, vector,
                      right_index)
            cv2.imwrite(str(out / "right" / f"{frame_name(frame)}.png"), right_rgb[..., ::-1])
        drones = []
        for d in setup.drones:
            body = pose(np.eye(3), d.positions[k])
            before, after = max(k - 1, 0), min(k + 1, n - 1)  # finite differences of camera-frame positions
            velocity = (relative_position(setup, d, after) - relative_position(setup, d, before)) * setup.fps
            drones.append({"id": d.id, "world_from_body": body.tolist(),
                           "position": relative_position(setup, d, k).tolist(),
                           "velocity": (velocity / max(after - before, 1)).tolist(), "propeller_angles": [],
                           "parts": {"body": body.tolist()}})
        frames.append({"frame": frame, "time": k / setup.fps, "cameras": cameras, "drones": drones})
    recipe = {"name": name, "seed": 0, "camera": {"baseline": setup.baseline}, "ground_truth": {"supersample": 1},
              "render": {"final": {"enabled": False}}, "drones": [{"library": "boxes.blend"} for _ in setup.drones]}
    if setup.outputs is not None:
        recipe["outputs"] = setup.outputs
    metadata = {
        "blendgen_version": "0.1.0", "blender_version": "synthetic", "recipe": recipe,
        "sequence": name, "scene": "synthetic", "fps": setup.fps, "frame_start": 1, "frame_count": n,
        "resolution": [setup.width, setup.height], "views": views, "baseline": setup.baseline,
        "intrinsics": {view: setup.K.tolist() for view in views},
        "supersample": 1,
        "objects": [{"index": d.id, "drone": d.id, "part": "body", "propeller": False, "wing": False}
                    for d in setup.drones],
        "drones": [{"id": d.id, "name": d.name or f"drone{d.id}", "class": d.object_class, "model": "box",
                    "library": None, "collection": None, "parts": ["body"], "propellers": [], "wings": []}
                   for d in setup.drones],
        "frames": frames,
    }
    (out / "metadata.json").write_text(json.dumps(metadata))
    meshes = {}
    for d in setup.drones:
        meshes[f"{d.id}/body/vertices"], meshes[f"{d.id}/body/faces"] = box_mesh(d.half_extents)
    np.savez(out / "meshes.npz", **meshes)  # Object Index = drone id: each box drone is one part
    return out
