"""Drones, birds and aircraft in the scene: a collection linked from a library .blend, one library override
per flying object (a "drone" here and in the metadata, whatever its class).

Linking keeps the mesh data in the library (scene.blend stays small and the library stays the single
source of each model); the per-drone override gives every drone its own objects, so each can carry its
own Object Index (two plain instances of one collection would share it), colour and material, flight
constraint and propeller or wing animation.

Object Index: every mesh part of every drone gets its own ``pass_index`` (1, 2, ... over the whole
scene; 0 = not a drone), and the metadata's ``objects`` list maps each to its drone and part. A pixel's
index thus names the rigid part whose surface it shows: its drone id (masks, boxes) and its exact
motion (occlusions) both follow.
"""

from dataclasses import dataclass, field

import bpy

from blendgen.blender.drone_models import FLAP_PROPERTY, SPIN_PROPERTY, set_accent, set_material
from blendgen.errors import UserError


MAX_OBJECT_INDEX = 32767  # Object.pass_index is a short
FEATHERS = "matte"  # the finish of a bird (blendgen.blender.drone_models.MATERIALS)


class SceneError(UserError):
    """A recipe that validated but cannot be built (e.g. a library without the named collection)."""


@dataclass
class Drone:
    spec: dict
    id: int
    object_class: str  # drone, bird or an aircraft kind (blendgen/export/classes.py)
    root: bpy.types.Object  # the empty that flies; the linked objects hang below it
    library: str  # as written in the metadata: relative to the render folder when inside it
    collection: str
    parts: dict = field(default_factory=dict)  # library object name -> override object (meshes)
    propellers: list = field(default_factory=list)  # (override object, spin sign)
    wings: list = field(default_factory=list)  # override objects with a flap (blendgen.blender.wings)

    def objects(self):
        """The metadata's ``objects`` entries of this drone's mesh parts."""
        spinning = {obj.name for obj, _ in self.propellers}
        flapping = {obj.name for obj in self.wings}
        return [{"index": obj.pass_index, "drone": self.id, "part": part, "propeller": obj.name in spinning,
                 "wing": obj.name in flapping} for part, obj in self.parts.items()]


def link_collection(library_path, name):
    with bpy.data.libraries.load(str(library_path), link=True) as (source, target):
        if name not in source.collections:
            raise SceneError(f"{library_path}: no collection '{name}' (it has: {', '.join(source.collections)})")
        target.collections = [name]
    return target.collections[0]


def override_collection(scene, linked):
    """A fully editable library override of the linked collection and its objects, in the scene.

    Blender overrides only directly linked data; 5.1 and later count a collection that nothing local uses
    yet as indirectly linked and make nothing of it. The scene holds the linked collection meanwhile."""
    scene.collection.children.link(linked)
    override = linked.override_hierarchy_create(scene, bpy.context.view_layer, do_fully_editable=True)
    scene.collection.children.unlink(linked)
    return override


def library_name(obj):
    return obj.override_library.reference.name


def add_drone(scene, spec, drone_id, object_class, first_index, library_path, collection_name, library_label):
    """Link ``collection_name`` from ``library_path`` as drone ``drone_id`` (of ``object_class``, which
    names its flying root empty ``<class>_<name>``) under a flying root empty; its mesh parts get the
    Object Indices first_index, first_index + 1, ..."""
    linked = link_collection(library_path, collection_name)
    override = override_collection(scene, linked)
    root = bpy.data.objects.new(f"{object_class}_{spec['name']}", None)
    root.empty_display_size = 0.1
    scene.collection.objects.link(root)
    drone = Drone(spec, drone_id, object_class, root, library_label, collection_name)
    colour = (*spec["color"], 1.0)
    objects = sorted(override.all_objects, key=library_name)
    for index, obj in enumerate(o for o in objects if "prop" in library_name(o).lower()):
        drone.propellers.append((obj, obj.get(SPIN_PROPERTY, 1 if index % 2 == 0 else -1)))
    drone.wings = [obj for obj in objects if FLAP_PROPERTY in obj]
    if first_index + sum(obj.type == "MESH" for obj in objects) - 1 > MAX_OBJECT_INDEX:
        raise SceneError(f"{library_path}: the drones have more than {MAX_OBJECT_INDEX} mesh parts in all "
                         "(Blender's Object Index limit)")
    for obj in objects:
        obj.pass_index = 0
        obj.color = colour
        set_material(obj, spec.get("material", FEATHERS))
        set_accent(obj, spec["accent"])
        if obj.parent is None:
            obj.parent = root
        if obj.type == "MESH":
            obj.pass_index = first_index + len(drone.parts)
            drone.parts[library_name(obj)] = obj
    return drone
