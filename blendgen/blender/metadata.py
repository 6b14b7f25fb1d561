"""Exact per-frame metadata read back from the evaluated scene: poses, relative positions, velocities."""

import math

import bpy
import numpy as np

from blendgen import __version__, conventions
from blendgen.blender.compat import BLENDER_VERSION
from blendgen.blender.drones import library_name
from blendgen.blender.movers import moving_parts
from blendgen.lens import lens_metadata, recipe_lens

VELOCITY_STEP = 0.05  # frames; finite-difference step for velocities


def _set_time(scene, frame_float):
    whole = math.floor(frame_float)
    scene.frame_set(whole, subframe=frame_float - whole)


def _matrix(obj):
    return np.array(obj.matrix_world, dtype=float)


def _camera_poses(views):
    return {view: conventions.opencv_from_blender_camera(_matrix(obj)) for view, obj in views.items()}


def _relative_positions(scene, views, drones, frame_float):
    _set_time(scene, frame_float)
    left = _camera_poses(views)["left"]
    origins = np.array([_matrix(d.root)[:3, 3] for d in drones])
    return conventions.world_to_camera(left, origins)


def _velocities(scene, views, drones, frame, frame_count, fps):
    # central differences inside the sequence, one-sided at its ends (keys hold still outside it)
    before = frame - VELOCITY_STEP if frame > 1 else frame
    after = frame + VELOCITY_STEP if frame < frame_count else frame
    delta = _relative_positions(scene, views, drones, after) - _relative_positions(scene, views, drones, before)
    return delta / ((after - before) / fps)


def intrinsics(recipe):
    return recipe_lens(recipe["camera"], recipe["resolution"]).K


def collect(scene, recipe, views, drones):
    """The sequence's metadata dictionary (see README, "Metadata")."""
    fps, frame_count = recipe["fps"], recipe["frames"]
    K = intrinsics(recipe).tolist()
    world = moving_parts(scene)
    frames = []
    for frame in range(conventions.FRAME_START, frame_count + 1):
        velocities = _velocities(scene, views, drones, frame, frame_count, fps)
        scene.frame_set(frame)
        cameras = _camera_poses(views)
        positions = conventions.world_to_camera(cameras["left"], [_matrix(d.root)[:3, 3] for d in drones])
        frames.append({
            "frame": frame,
            "time": (frame - conventions.FRAME_START) / fps,
            "cameras": {view: {"world_from_camera": pose.tolist()} for view, pose in cameras.items()},
            "drones": [{
                "id": drone.id,
                "world_from_body": _matrix(drone.root).tolist(),
                "position": position.tolist(),
                "velocity": velocity.tolist(),
                "propeller_angles": [prop.rotation_euler.z % (2 * math.pi) for prop, _ in drone.propellers],
                "parts": {name: _matrix(obj).tolist() for name, obj in drone.parts.items()},
            } for drone, position, velocity in zip(drones, positions, velocities)],
            "world": {obj.name: _matrix(obj).tolist() for obj in world},
        })
    return {
        "blendgen_version": __version__,
        "blender_version": BLENDER_VERSION,
        "recipe": recipe,
        "sequence": recipe["name"],
        "scene": recipe["scene"]["kind"],
        "fps": fps,
        "frame_start": conventions.FRAME_START,
        "frame_count": frame_count,
        "resolution": recipe["resolution"],
        "views": list(views),
        "baseline": recipe["camera"]["baseline"],
        "intrinsics": {view: K for view in views},
        "lens": lens_metadata(recipe_lens(recipe["camera"], recipe["resolution"])),
        "supersample": recipe["ground_truth"]["supersample"],
        "objects": [entry for d in drones for entry in d.objects()] + [  # drone 0: the world's moving parts
            {"index": obj.pass_index, "drone": 0, "part": obj.name, "propeller": False, "wing": False}
            for obj in world],
        "drones": [{
            "id": d.id, "name": d.spec["name"], "class": d.object_class, "model": d.spec.get("model"),
            "library": d.library, "collection": d.collection,
            "parts": list(d.parts), "propellers": [library_name(p) for p, _ in d.propellers],
            "wings": [library_name(w) for w in d.wings],
        } for d in drones],
        "frames": frames,
    }


def mesh_arrays(drones):
    """Every drone part's evaluated mesh in part-local coordinates, keyed "<id>/<part>/vertices|faces"."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    arrays = {}
    for drone in drones:
        for name, obj in drone.parts.items():
            evaluated = obj.evaluated_get(depsgraph)
            mesh = evaluated.to_mesh()
            mesh.calc_loop_triangles()
            arrays[f"{drone.id}/{name}/vertices"] = np.array([v.co for v in mesh.vertices], dtype=np.float32)
            arrays[f"{drone.id}/{name}/faces"] = np.array([t.vertices for t in mesh.loop_triangles], dtype=np.int32)
            evaluated.to_mesh_clear()
    return arrays
