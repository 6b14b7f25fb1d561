"""Built-in environments (recipe ``scene.kind``): ``field`` and ``empty``, plus ``scene.objects``.

``field``: a ground plane with a procedural texture (so stereo matching and flow have something to lock
on to), a few seeded blocks for parallax, a sun and a sky-coloured world. ``empty``: a neutral grey world
and nothing else. ``scene.objects`` adds static textured boxes and planes (occluders, calibration
targets) to either.
"""

import math
import random

import bpy

from blendgen.blender.compat import node_material, use_world_nodes


def _world(scene, colour, strength):
    world = bpy.data.worlds.new("world")
    use_world_nodes(world)
    background = world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = (*colour, 1.0)
    background.inputs["Strength"].default_value = strength
    scene.world = world


def _textured_material(name, colour, scale):
    """Noise texture in object space (``scale`` features per metre): aperiodic, so stereo matches are unique."""
    material = node_material(name)
    nodes, links = material.node_tree.nodes, material.node_tree.links
    nodes["Principled BSDF"].inputs["Roughness"].default_value = 0.9
    coordinates = nodes.new("ShaderNodeTexCoord")
    noise = nodes.new("ShaderNodeTexNoise")
    links.new(coordinates.outputs["Object"], noise.inputs["Vector"])
    noise.inputs["Scale"].default_value = scale
    noise.inputs["Detail"].default_value = 8.0
    ramp = nodes.new("ShaderNodeValToRGB")
    # noise values gather around 0.5: stretch 0.3..0.7 over the whole ramp for contrast
    ramp.color_ramp.elements[0].position, ramp.color_ramp.elements[1].position = 0.3, 0.7
    ramp.color_ramp.elements[0].color = (*[c * 0.4 for c in colour], 1.0)
    ramp.color_ramp.elements[1].color = (*[min(1.0, c * 1.6) for c in colour], 1.0)
    links.new(noise.outputs["Fac"], ramp.inputs["Fac"])
    links.new(ramp.outputs["Color"], nodes["Principled BSDF"].inputs["Base Color"])
    return material


def _mesh_object(name, corners, faces, material, collection):
    """A mesh built at its real size (object scale 1), so Object texture coordinates are metres."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(corners, [], faces)
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    return obj


def _plane(name, size, material, collection):
    hx, hy = size[0] / 2, size[1] / 2
    return _mesh_object(name, [(-hx, -hy, 0), (hx, -hy, 0), (hx, hy, 0), (-hx, hy, 0)], [(0, 1, 2, 3)],
                        material, collection)


def _box(name, size, material, collection):
    hx, hy, hz = (v / 2 for v in size)
    corners = [(x, y, z) for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return _mesh_object(name, corners, faces, material, collection)


def _sun(scene, spec):
    light = bpy.data.lights.new("sun", type="SUN")
    light.energy = spec["sun_strength"]
    light.angle = math.radians(1.0)
    sun = bpy.data.objects.new("sun", light)
    # a sun light shines down its local -Z: tilt it to the elevation, turn it to the azimuth
    sun.rotation_euler = (math.radians(90.0 - spec["sun_elevation"]), 0.0, math.radians(spec["sun_azimuth"]))
    scene.collection.objects.link(sun)


def _blocks(scene, spec, rng):
    material = _textured_material("blocks", (0.35, 0.33, 0.3), 6.0)
    extent = spec["ground_size"] / 2 * 0.8
    for index in range(12):
        size = (rng.uniform(1, 6), rng.uniform(1, 6), rng.uniform(1, 8))
        block = _box(f"block_{index:02d}", size, material, scene.collection)
        # keep blocks out of the 30 m around the origin where the recipes fly
        radius, angle = rng.uniform(30.0, max(31.0, extent)), rng.uniform(0, 2 * math.pi)
        block.location = (radius * math.cos(angle), radius * math.sin(angle), size[2] / 2)


def _plain_material(name, colour):
    material = node_material(name)
    material.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (*colour, 1.0)
    return material


def _objects(scene, specs):
    for index, spec in enumerate(specs):
        name = f"object_{index:02d}_{spec['shape']}"
        material = (_textured_material(name, spec["color"], spec["texture_scale"]) if spec["texture"] == "noise"
                    else _plain_material(name, spec["color"]))
        make = _box if spec["shape"] == "box" else _plane
        obj = make(name, spec["size"], material, scene.collection)
        obj.location = spec["position"]
        obj.rotation_euler = [math.radians(a) for a in spec["rotation"]]


def build_environment(scene, recipe):
    spec = recipe["scene"]
    _objects(scene, spec["objects"])
    if spec["kind"] == "empty":
        _world(scene, (0.5, 0.5, 0.5), 1.0)
        return
    _world(scene, (0.45, 0.6, 0.85), spec["sky_strength"])
    ground = _textured_material("ground", spec["ground_color"], 0.8)
    _plane("ground", (spec["ground_size"], spec["ground_size"]), ground, scene.collection)
    _sun(scene, spec)
    _blocks(scene, spec, random.Random(recipe["seed"]))
