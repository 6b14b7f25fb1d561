"""Flight along a path: a curve plus a Follow Path constraint with a keyframed offset factor.

The constraint uses a fixed location on the path (``use_fixed_location``), so the keyed offset factor is
the share of the path's arc length travelled; constant speed is a linear key pair, an eased flight a
Bezier one, and a speed profile (encounters, recorded flights) one linear key per frame. A level flyer
follows the curve's direction (or a keyed yaw); ``orient`` keys a dynamic attitude instead, frame by
frame, from the motion as Blender evaluates it (blendgen.blender.attitude).
"""

import math
from dataclasses import dataclass

import bpy
import numpy as np
from mathutils import Matrix

from blendgen.blender import attitude
from blendgen.blender.compat import fcurves
from blendgen.blender.drones import SceneError
from blendgen.errors import recipe_key

PATH_TOLERANCE = 1e-4  # m: Blender's float32 curve points shorten or lengthen a path by far less
CURVE_RESOLUTION = 64  # evaluated points per Bezier segment; keeps the path within 1 mm of the smooth curve


def make_path(name, points, smooth, collection):
    curve = bpy.data.curves.new(name, type="CURVE")
    curve.dimensions = "3D"
    curve.resolution_u = CURVE_RESOLUTION
    curve.use_path = True
    curve.twist_mode = "Z_UP"  # keep drones and the observer upright along the path
    if smooth:
        spline = curve.splines.new("BEZIER")
        spline.bezier_points.add(len(points) - 1)
        for bp, co in zip(spline.bezier_points, points):
            bp.co = co
            bp.handle_left_type = bp.handle_right_type = "AUTO"
    else:
        spline = curve.splines.new("POLY")
        spline.points.add(len(points) - 1)
        for pt, co in zip(spline.points, points):
            pt.co = (*co, 1.0)
    obj = bpy.data.objects.new(name, curve)
    collection.objects.link(obj)
    return obj


def path_polyline(path_obj):
    """The evaluated path as an (N,3) polyline in world coordinates."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = path_obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    points = np.array([path_obj.matrix_world @ v.co for v in mesh.vertices])
    evaluated.to_mesh_clear()
    return points


def _length(polyline):
    return float(np.linalg.norm(np.diff(polyline, axis=0), axis=1).sum())


def path_length(path_obj):
    return _length(path_polyline(path_obj))


def _measured(path_obj):
    """(length, tolerance) of the evaluated path: Blender's float32 points are each off by up to a float32
    step at their coordinates, which a long path far from the origin adds up to more than PATH_TOLERANCE."""
    polyline = path_polyline(path_obj)
    return _length(polyline), PATH_TOLERANCE + len(polyline) * float(np.spacing(np.float32(np.abs(polyline).max())))


def _offset_factors(obj, path_obj, flight, fps, frame_count):
    """{frame: offset factor}: the per-frame ``profile`` (metres along the path), or the start/end
    pair (with ``speed``, the end from the evaluated path length)."""
    if flight["profile"] is not None:
        length, tolerance = _measured(path_obj)
        if max(flight["profile"]) > length + tolerance:
            raise SceneError(f"flight of '{obj.name}': its profile reaches {max(flight['profile']):.3f} m along "
                             f"the path, but the path is {length:.3f} m long")
        # a path shorter than float32 can tell from a point (a crawl of micrometres) holds its start
        return {frame: min(d / length, 1.0) if length else 0.0 for frame, d in enumerate(flight["profile"], start=1)}
    start, end = flight["start"], flight["end"]
    if flight["speed"] is not None:
        length, tolerance = _measured(path_obj)
        distance = flight["speed"] * (frame_count - 1) / fps
        if start * length + distance > length + tolerance:
            raise SceneError(
                f"flight of '{obj.name}': {flight['speed']} m/s for {(frame_count - 1) / fps:.2f} s needs "
                f"{distance:.2f} m of path from start={start}, but the path is {length:.2f} m long"
            )
        end = min(start + distance / length, 1.0) if length else start
    return {1: start, frame_count: end}


def fly(obj, path_obj, flight, fps, frame_count, forward_axis="FORWARD_Y", up_axis="UP_Z", turn=True):
    """Constrain ``obj`` to ``path_obj`` and key its offset factor for frames 1..frame_count; with a
    per-frame ``yaw``, key its Z rotation (``turn``; else ``orient`` keys it) instead of following the
    curve's direction."""
    constraint = obj.constraints.new("FOLLOW_PATH")
    constraint.target = path_obj
    constraint.use_fixed_location = True
    constraint.use_curve_follow = flight["yaw"] is None
    constraint.forward_axis = forward_axis
    constraint.up_axis = up_axis
    for frame, value in _offset_factors(obj, path_obj, flight, fps, frame_count).items():
        constraint.offset_factor = value
        constraint.keyframe_insert("offset_factor", frame=frame)
    for frame, yaw in enumerate(flight["yaw"] if turn and flight["yaw"] else (), start=1):
        obj.rotation_euler.z = math.radians(yaw)
        obj.keyframe_insert("rotation_euler", index=2, frame=frame)
    interpolation = "BEZIER" if flight["easing"] == "ease_in_out" else "LINEAR"
    for curve in fcurves(obj):
        if curve.data_path.endswith("offset_factor") or curve.data_path == "rotation_euler":
            for key in curve.keyframe_points:
                key.interpolation = interpolation
    return constraint


@dataclass
class Attitude:
    """How ``obj`` (flying with ``fly(..., turn=False)``) is oriented: see blendgen.blender.attitude."""
    obj: bpy.types.Object
    dynamics: str  # thrust | bank
    yaw: list | None  # per-frame degrees, or None: along the path
    max_tilt: float  # deg
    jitter: float  # deg
    seed: str
    key: str  # where the flyer is in the recipe, e.g. drones[0]


def orient(scene, attitudes, fps, frame_count):
    """Key the rotation of every flyer at every frame from its positions (and the path's direction) as
    Blender evaluates them; the metadata, read back from the same scene, holds exactly these poses."""
    if not attitudes:
        return
    positions, tangents = [[] for _ in attitudes], [[] for _ in attitudes]
    for frame in range(1, frame_count + 1):
        scene.frame_set(frame)
        for k, flyer in enumerate(attitudes):
            matrix = flyer.obj.matrix_world  # following the curve's direction unless it has a yaw
            positions[k].append(tuple(matrix.translation))
            tangents[k].append(tuple(matrix.col[1][:3]))
    for flyer, points, directions in zip(attitudes, positions, tangents):
        with recipe_key(flyer.key):
            rotations = attitude.rotations(flyer.dynamics, points, directions, flyer.yaw, fps, flyer.max_tilt,
                                           flyer.jitter, flyer.seed)
        next(c for c in flyer.obj.constraints if c.type == "FOLLOW_PATH").use_curve_follow = False
        flyer.obj.rotation_mode = "QUATERNION"
        previous = None
        for frame, rotation in enumerate(rotations, start=1):
            quaternion = Matrix(rotation.tolist()).to_quaternion()
            if previous is not None and previous.dot(quaternion) < 0:
                quaternion.negate()  # the shorter way from the last frame's
            flyer.obj.rotation_quaternion = previous = quaternion
            flyer.obj.keyframe_insert("rotation_quaternion", frame=frame)
        for curve in fcurves(flyer.obj):
            if curve.data_path == "rotation_quaternion":
                for key in curve.keyframe_points:
                    key.interpolation = "LINEAR"
