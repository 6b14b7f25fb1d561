"""Moving parts of the world that are no flying object: a wind turbine's rotor.

A scene builder marks such an object with ``RPM_PROPERTY`` (turns per minute about its local Z, its phase
in its Z angle, Euler order ZYX). Once the flyers are in, each gets the next Object Index after theirs
and its endless spin (propellers.spin); the metadata lists it in ``objects`` with drone 0 and gives its
pose in every frame (``frames[i].world``). So its pixels are not static world (the rigid map, the
reprojection of static points), their flow and occlusion follow its own motion, and no label counts it
as a drone (drone 0 is nobody's).
"""

from blendgen.blender import propellers
from blendgen.blender.drones import MAX_OBJECT_INDEX, SceneError

RPM_PROPERTY = "blendgen_world_rpm"
CLOCKWISE = -1  # seen from the tip of the local Z axis (a wind turbine's rotor, seen from upwind)


def moving_parts(scene):
    """The scene's moving world objects, by name."""
    return sorted((o for o in scene.objects if RPM_PROPERTY in o), key=lambda o: o.name)


def start(scene, first_index, fps):
    """Give every moving world object its Object Index (from ``first_index`` on) and its spin."""
    parts = moving_parts(scene)
    if first_index + len(parts) - 1 > MAX_OBJECT_INDEX:
        raise SceneError(f"the drones and the moving parts of the scene have more than {MAX_OBJECT_INDEX} "
                         "mesh parts in all (Blender's Object Index limit)")
    for offset, part in enumerate(parts):
        part.pass_index = first_index + offset
        propellers.spin(part, part[RPM_PROPERTY], fps, CLOCKWISE, part.rotation_euler.z)


def mark(obj, rpm):
    """Mark ``obj`` as turning at ``rpm`` about its local Z (Euler order ZYX: set its tilt after this)."""
    obj.rotation_mode = "ZYX"
    obj[RPM_PROPERTY] = float(rpm)

