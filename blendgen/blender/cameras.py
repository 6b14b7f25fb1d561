"""The observer: a camera rig carrying a left camera and, for stereo, a parallel right camera.

Two plain cameras on one rig give a rectified pair by construction (the right camera sits ``baseline``
metres along the left camera's +x with the same orientation), and each view renders as an ordinary mono
camera (with ``camera.lens``, a custom camera casting the lens's rays: lens_camera.py). The rig is placed
like a Blender camera (looks down its local -Z, +Y up).
"""

import math

import bpy
from mathutils import Euler, Vector

from blendgen.blender import flight
from blendgen.blender.lens_camera import use_lens
from blendgen.lens import recipe_lens


def _camera(name, cam_spec, resolution, collection, rig, offset_x):
    data = bpy.data.cameras.new(name)
    data.lens = cam_spec["focal_length"]
    data.sensor_width = cam_spec["sensor_width"]
    data.sensor_fit = "HORIZONTAL"
    data.clip_start, data.clip_end = cam_spec["clip"]
    lens = recipe_lens(cam_spec, resolution)
    if lens.distorted:
        use_lens(data, lens, *resolution)
    obj = bpy.data.objects.new(name, data)
    obj.parent = rig
    obj.location.x = offset_x
    collection.objects.link(obj)
    return obj


def _look_rotation(position, target):
    return (Vector(target) - Vector(position)).to_track_quat("-Z", "Y").to_euler()


def add_observer(scene, recipe):
    """Build the rig; returns {view name: camera object}, left first."""
    cam = recipe["camera"]
    rig = bpy.data.objects.new("observer", None)
    scene.collection.objects.link(rig)
    look_at = cam.get("look_at")
    path = cam.get("flight")
    rotation = cam.get("rotation")
    if path:
        curve = flight.make_path("observer_path", path["points"], path["smooth"], scene.collection)
        follow = flight.fly(rig, curve, path, recipe["fps"], recipe["frames"],
                            forward_axis="TRACK_NEGATIVE_Z", up_axis="UP_Y")
        # looking along the path unless a target (Track To), a fixed rotation or a recorded yaw is given
        follow.use_curve_follow = look_at is None and rotation is None and path["yaw"] is None
        if path["yaw"] is not None:
            rig.rotation_euler.x = math.pi / 2  # level; fly() keys the heading (Z)
        if look_at is not None:
            target = bpy.data.objects.new("observer_target", None)
            target.location = look_at
            scene.collection.objects.link(target)
            track = rig.constraints.new("TRACK_TO")
            track.target = target
            track.track_axis, track.up_axis = "TRACK_NEGATIVE_Z", "UP_Y"
    else:
        rig.location = cam["position"]
        if look_at is not None:
            rig.rotation_euler = _look_rotation(cam["position"], look_at)
    if rotation is not None:
        rig.rotation_euler = Euler([math.radians(a) for a in rotation], "XYZ")
    resolution = recipe["resolution"]
    views = {"left": _camera("camera_left", cam, resolution, scene.collection, rig, 0.0)}
    if cam["baseline"]:
        views["right"] = _camera("camera_right", cam, resolution, scene.collection, rig, cam["baseline"])
    return views
