"""Flight along a path: a curve plus a Follow Path constraint with a keyframed offset factor.

The constraint uses a fixed location on the path (``use_fixed_location``), so the keyed offset factor is
the share of the path's arc length travelled; constant speed is a linear key pair, an eased flight a
Bezier one.
"""

import bpy
import numpy as np

from blendgen.blender.compat import fcurves
from blendgen.blender.drones import SceneError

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


def path_length(path_obj):
    return float(np.linalg.norm(np.diff(path_polyline(path_obj), axis=0), axis=1).sum())


def fly(obj, path_obj, flight, fps, frame_count, forward_axis="FORWARD_Y", up_axis="UP_Z"):
    """Constrain ``obj`` to ``path_obj`` and key its offset factor for frames 1..frame_count."""
    constraint = obj.constraints.new("FOLLOW_PATH")
    constraint.target = path_obj
    constraint.use_fixed_location = True
    constraint.use_curve_follow = True
    constraint.forward_axis = forward_axis
    constraint.up_axis = up_axis
    start, end = flight["start"], flight["end"]
    if flight["speed"] is not None:
        length = path_length(path_obj)
        end = start + flight["speed"] * (frame_count - 1) / fps / length
        if end > 1.0 + 1e-9:
            raise SceneError(
                f"flight of '{obj.name}': {flight['speed']} m/s for {(frame_count - 1) / fps:.2f} s needs "
                f"{(end - start) * length:.2f} m of path from start={start}, but the path is {length:.2f} m long"
            )
    for frame, value in ((1, start), (frame_count, end)):
        constraint.offset_factor = value
        constraint.keyframe_insert("offset_factor", frame=frame)
    interpolation = "LINEAR" if flight["easing"] == "linear" else "BEZIER"
    curve = next(c for c in fcurves(obj) if c.data_path.endswith("offset_factor"))
    for key in curve.keyframe_points:
        key.interpolation = interpolation
    return constraint
