"""Worlds and lights: flat-colour and HDRI worlds, the outdoor sun and physical sky, ceiling lights.

Every world is a background at infinite depth (no geometry, no motion vectors), so the exporter's
rotation-only background flow holds for the sky and for an HDRI alike.
"""

import math

import bpy
from mathutils import Vector

from blendgen.blender import compat
from blendgen.blender.scenes.geometry import box, plain_material

SKY_SCALE = 0.12  # physical sky radiance -> a daylight sky of about the old flat sky's brightness
NIGHT_SKY = (0.002, 0.003, 0.008)  # dark blue added to the sky: the sky at night is not black
MOON_STRENGTH = 0.02  # moonlight relative to sun_strength


def _new_world(scene):
    world = bpy.data.worlds.new("world")
    compat.use_world_nodes(world)
    scene.world = world
    return world.node_tree


def flat_world(scene, colour, strength=1.0):
    background = _new_world(scene).nodes["Background"]
    background.inputs["Color"].default_value = (*colour, 1.0)
    background.inputs["Strength"].default_value = strength


def hdri_world(scene, path, strength):
    """An equirectangular image (.hdr/.exr) as the world: lights the scene and fills the background."""
    tree = _new_world(scene)
    texture = tree.nodes.new("ShaderNodeTexEnvironment")
    texture.image = bpy.data.images.load(str(path), check_existing=True)
    tree.links.new(texture.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    tree.nodes["Background"].inputs["Strength"].default_value = strength


def _direction(elevation, azimuth):
    """Unit vector towards compass ``azimuth`` (0 = +y, 90 = +x) at ``elevation`` (degrees)."""
    e, a = math.radians(elevation), math.radians(azimuth)
    return Vector((math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e)))


def _sun_lamp(scene, name, towards, energy, colour):
    light = bpy.data.lights.new(name, type="SUN")
    light.energy, light.color, light.angle = energy, colour, math.radians(1.0)
    lamp = bpy.data.objects.new(name, light)
    lamp.rotation_euler = (-towards).to_track_quat("-Z", "Y").to_euler()  # a sun lamp shines down its -Z
    scene.collection.objects.link(lamp)


def _smoothstep(lo, hi, x):
    t = min(1.0, max(0.0, (x - lo) / (hi - lo)))
    return t * t * (3 - 2 * t)


def sun_and_sky(scene, spec):
    """Physical sky (Sky Texture, no sun disc: the lamp is the sun) plus a sun lamp that dims and reddens
    towards the horizon; with the sun below the horizon a dim moon opposite it and a dark blue sky."""
    elevation, azimuth = spec["sun_elevation"], spec["sun_azimuth"]
    tree = _new_world(scene)
    nodes, links = tree.nodes, tree.links
    sky = nodes.new("ShaderNodeTexSky")
    brightness = compat.use_physical_sky(sky)
    sky.sun_disc = False
    sky.sun_elevation, sky.sun_rotation = math.radians(elevation), math.radians(azimuth)
    day = nodes["Background"]
    links.new(sky.outputs["Color"], day.inputs["Color"])
    day.inputs["Strength"].default_value = spec["sky_strength"] * SKY_SCALE * brightness
    night = nodes.new("ShaderNodeBackground")
    night.inputs["Color"].default_value = (*NIGHT_SKY, 1.0)
    night.inputs["Strength"].default_value = spec["sky_strength"]
    both = nodes.new("ShaderNodeAddShader")
    links.new(day.outputs["Background"], both.inputs[0])
    links.new(night.outputs["Background"], both.inputs[1])
    links.new(both.outputs["Shader"], nodes["World Output"].inputs["Surface"])
    if elevation > -1.0:  # the lamp fades out from 8 deg above to 1 deg below the horizon
        warm = _smoothstep(0.0, 30.0, elevation)
        energy = spec["sun_strength"] * _smoothstep(-1.0, 8.0, elevation)
        _sun_lamp(scene, "sun", _direction(elevation, azimuth), energy, (1.0, 0.55 + 0.45 * warm, 0.3 + 0.7 * warm))
    if elevation < 0:
        _sun_lamp(scene, "moon", _direction(max(20.0, -elevation), (azimuth + 180.0) % 360.0),
                  spec["sun_strength"] * MOON_STRENGTH, (0.7, 0.8, 1.0))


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
