"""Write an imported drone (blendgen.meshes.DroneMeshes) as a library .blend that recipes link.

One collection ``name`` holds a ``<name>_body`` object and one ``<name>_prop_<k>`` object per propeller,
parented to the body with its origin on its own spin axis, exactly like the built-in models: the file's
materials are not kept, the body gets the built-in body material (recipe ``color`` and ``material``),
the propellers a dark one.
"""

import bpy

from blendgen.atomic import atomic_write
from blendgen.blender.drone_models import (SPIN_PROPERTY, add_material_properties, body_material,
                                           propeller_material)


def _object(name, part, material):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(part.vertices.tolist(), [], part.faces.tolist())
    mesh.validate()
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    obj.location = part.origin.tolist()
    return obj


def write_library(drone, name, path):
    """Write ``drone`` into the library file ``path`` as collection ``name``."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    collection = bpy.data.collections.new(name)
    body = _object(f"{name}_body", drone.body, body_material(f"{name}_body"))
    add_material_properties(body)
    collection.objects.link(body)
    prop_material = propeller_material(f"{name}_prop")
    for k, part in enumerate(drone.propellers, start=1):
        prop = _object(f"{name}_prop_{k}", part, prop_material)
        prop.parent = body
        prop[SPIN_PROPERTY] = part.spin
        collection.objects.link(prop)
    with atomic_write(path) as temp:
        bpy.data.libraries.write(str(temp), {collection}, fake_user=True)
