"""Meshes at real size and procedural materials shared by the scenes.

Meshes are built at their real size (object scale 1), so Object texture coordinates are metres and a
texture's scale is features per metre. Textures are aperiodic noise where stereo matching and flow need
something unique to lock on to; bricks and checkers only where they read as such (facades, tiles).
"""

import bpy

from blendgen.blender.compat import node_material


def _principled(material):
    return material.node_tree.nodes["Principled BSDF"]


def plain_material(name, colour, roughness=0.6, emission=0.0):
    material = node_material(name)
    bsdf = _principled(material)
    bsdf.inputs["Base Color"].default_value = (*colour, 1.0)
    bsdf.inputs["Roughness"].default_value = roughness
    if emission:
        bsdf.inputs["Emission Color"].default_value = (*colour, 1.0)
        bsdf.inputs["Emission Strength"].default_value = emission
    return material


def _texture_material(name, node_type, scale):
    """A material whose base colour comes from a ``node_type`` texture in object space (metres)."""
    material = node_material(name)
    nodes, links = material.node_tree.nodes, material.node_tree.links
    _principled(material).inputs["Roughness"].default_value = 0.9
    coordinates, texture = nodes.new("ShaderNodeTexCoord"), nodes.new(node_type)
    links.new(coordinates.outputs["Object"], texture.inputs["Vector"])
    texture.inputs["Scale"].default_value = scale
    return material, texture


def noise_material(name, colour, scale):
    """Noise darkened and brightened around ``colour``, ``scale`` features per metre."""
    material, noise = _texture_material(name, "ShaderNodeTexNoise", scale)
    nodes, links = material.node_tree.nodes, material.node_tree.links
    noise.inputs["Detail"].default_value = 8.0
    ramp = nodes.new("ShaderNodeValToRGB")
    # noise values gather around 0.5: stretch 0.3..0.7 over the whole ramp for contrast
    ramp.color_ramp.elements[0].position, ramp.color_ramp.elements[1].position = 0.3, 0.7
    ramp.color_ramp.elements[0].color = (*[c * 0.4 for c in colour], 1.0)
    ramp.color_ramp.elements[1].color = (*[min(1.0, c * 1.6) for c in colour], 1.0)
    links.new(noise.outputs["Fac"], ramp.inputs["Fac"])
    links.new(ramp.outputs["Color"], _principled(material).inputs["Base Color"])
    return material


def pattern_material(name, node_type, colours, scale):
    """Checker (``ShaderNodeTexChecker``) or brick (``ShaderNodeTexBrick``, colours = brick, brick, mortar)."""
    material, texture = _texture_material(name, node_type, scale)
    for socket, colour in zip(("Color1", "Color2", "Mortar"), colours):
        texture.inputs[socket].default_value = (*colour, 1.0)
    material.node_tree.links.new(texture.outputs["Color"], _principled(material).inputs["Base Color"])
    return material


def mesh_object(name, corners, faces, material, collection, location=(0.0, 0.0, 0.0)):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(corners, [], faces)
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    obj.location = location
    collection.objects.link(obj)
    return obj


def plane(name, size, material, collection, location=(0.0, 0.0, 0.0)):
    """A plane in its local XY, normal +z."""
    hx, hy = size[0] / 2, size[1] / 2
    return mesh_object(name, [(-hx, -hy, 0), (hx, -hy, 0), (hx, hy, 0), (-hx, hy, 0)], [(0, 1, 2, 3)],
                       material, collection, location)


def box(name, size, material, collection, location=(0.0, 0.0, 0.0)):
    """A box of ``size`` centred on ``location``."""
    hx, hy, hz = (v / 2 for v in size)
    corners = [(x, y, z) for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return mesh_object(name, corners, faces, material, collection, location)


def standing_box(name, size, material, collection, x, y, z=0.0):
    """A box of ``size`` standing on height ``z`` at (x, y)."""
    return box(name, size, material, collection, (x, y, z + size[2] / 2))


def room(name, size, materials, collection, centre=(0.0, 0.0)):
    """Floor, ceiling and four walls facing inwards, ``size`` = [x, y, z], floor at z = 0 centred on
    ``centre``; ``materials`` = floor, walls, ceiling. A closed room: no world background is seen."""
    (sx, sy, sz), (cx, cy) = size, centre
    floor, walls, ceiling = materials
    plane(f"{name}_floor", (sx, sy), floor, collection, (cx, cy, 0.0))
    plane(f"{name}_ceiling", (sx, sy), ceiling, collection, (cx, cy, sz))
    hx, hy = sx / 2, sy / 2
    for side, (x0, y0, x1, y1) in {"west": (-hx, -hy, -hx, hy), "east": (hx, hy, hx, -hy),
                                   "south": (hx, -hy, -hx, -hy), "north": (-hx, hy, hx, hy)}.items():
        corners = [(cx + x0, cy + y0, 0), (cx + x1, cy + y1, 0), (cx + x1, cy + y1, sz), (cx + x0, cy + y0, sz)]
        mesh_object(f"{name}_wall_{side}", corners, [(0, 1, 2, 3)], walls, collection)
