"""``blend``: a user's .blend environment. The chosen scene (``scene_name``, default the file's first by
name) is appended: its collections and objects go into an ``environment`` collection of the blendgen
scene and its world becomes the world; drones are linked into it as in any scene.

Appended, not linked, so that blendgen can clear every environment object's ``pass_index`` (the
Object Index pass holds drone ids only) and drop the file's cameras (blendgen's rig is the camera)."""

import bpy

from blendgen.blender.drones import SceneError
from blendgen.blender.scenes.lights import flat_world


def _append_scene(path, name):
    with bpy.data.libraries.load(str(path), link=False) as (source, target):
        if not source.scenes:
            raise SceneError(f"{path}: no scene in the file")
        if name is None:
            name = source.scenes[0]
        elif name not in source.scenes:
            raise SceneError(f"{path}: no scene {name!r} (scenes: {', '.join(source.scenes)})")
        target.scenes = [name]
    return target.scenes[0]


def build(scene, spec, rng):
    before = set(bpy.data.objects)
    appended = _append_scene(spec["file"], spec["scene_name"])
    environment = bpy.data.collections.new("environment")
    scene.collection.children.link(environment)
    for child in appended.collection.children:
        environment.children.link(child)
    for obj in appended.collection.objects:
        environment.objects.link(obj)
    for obj in set(bpy.data.objects) - before:
        if obj.type == "CAMERA":
            bpy.data.objects.remove(obj)
        else:
            obj.pass_index = 0
    if appended.world is not None:
        scene.world = appended.world
    else:
        flat_world(scene, (0.5, 0.5, 0.5))
    bpy.data.scenes.remove(appended)
