"""Worlds and lights: flat-colour and HDRI worlds, ceiling lights (the outdoor sky: ``sky.py``).

Every world is a background at infinite depth (no geometry, no motion vectors), so the exporter's
rotation-only background flow holds for the sky and for an HDRI alike.
"""

import math

import bpy

from blendgen.blender.render import DATA
from blendgen.blender.scenes.geometry import box, plain_material, plane
from blendgen.blender.scenes.sky import new_world
from blendgen.recipe.hdri import BUILT_IN, WORLDS, built_in_file

HDRI_GROUND_SIZE = 2000.0  # m, the shadow-catching ground under an HDRI

def flat_world(scene, colour, strength=1.0):
    background = new_world(scene).nodes["Background"]
    background.inputs["Color"].default_value = (*colour, 1.0)
    background.inputs["Strength"].default_value = strength


def hdri_world(scene, hdri, strength, rotation):
    """An equirectangular image (a .hdr/.exr path, or the name of one of this Blender's own) as the world,
    turned ``rotation`` degrees about +z (counter-clockwise seen from above): lights the scene and fills
    the background."""
    if hdri in BUILT_IN:
        hdri = built_in_file(bpy.utils.system_resource("DATAFILES", path=WORLDS), hdri)
    tree = new_world(scene)
    coordinates = tree.nodes.new("ShaderNodeTexCoord")
    mapping = tree.nodes.new("ShaderNodeMapping")
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, -math.radians(rotation))  # turns the look-up back
    texture = tree.nodes.new("ShaderNodeTexEnvironment")
    texture.image = bpy.data.images.load(str(hdri), check_existing=True)
    tree.links.new(coordinates.outputs["Generated"], mapping.inputs["Vector"])
    tree.links.new(mapping.outputs["Vector"], texture.inputs["Vector"])
    tree.links.new(texture.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    tree.nodes["Background"].inputs["Strength"].default_value = strength


def shadow_catcher(scene):
    """A ground at z = 0 that shows the world behind it and only adds the shadows cast on it. Its pixels
    show the HDRI, so it stays out of the data layer: there they are background (infinite depth,
    rotation-only flow), as what the image shows there."""
    collection = bpy.data.collections.new("hdri_ground")
    scene.collection.children.link(collection)
    ground = plane("hdri_ground", (HDRI_GROUND_SIZE, HDRI_GROUND_SIZE), plain_material("hdri_ground", (0.8,) * 3),
                   collection)
    ground.is_shadow_catcher = True
    scene.view_layers[DATA].layer_collection.children[collection.name].exclude = True


def fixture_material():
    return plain_material("light_fixture", (1.0, 0.97, 0.9), emission=3.0)


def ceiling_light(name, location, size, power, fixture, collection):
    """A downward area light just below a glowing ``fixture`` (material) on the ceiling at ``location``."""
    x, y, z = location
    box(f"{name}_fixture", (size[0], size[1], 0.04), fixture, collection, (x, y, z - 0.02))
    light = bpy.data.lights.new(name, type="AREA")
    light.shape, light.size, light.size_y = "RECTANGLE", size[0], size[1]
    light.energy = power
    lamp = bpy.data.objects.new(name, light)
    lamp.location = (x, y, z - 0.05)  # an area light shines down its -Z: no rotation needed
    collection.objects.link(lamp)
