"""A user drone library for analytic tests: a textured box (collection ``target``), built with bpy."""

from pathlib import Path


def write_target_library(path: Path, size=(1.0, 1.0, 1.0)) -> Path:
    """A box of ``size`` metres centred on its origin (+Y is the flight direction)."""
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    hx, hy, hz = (v / 2 for v in size)
    corners = [(x, y, z) for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    mesh = bpy.data.meshes.new("target_mesh")
    mesh.from_pydata(corners, [], faces)
    from blendgen.blender.compat import node_material

    material = node_material("target_noise")
    nodes, links = material.node_tree.nodes, material.node_tree.links
    noise = nodes.new("ShaderNodeTexNoise")
    noise.inputs["Scale"].default_value = 12.0
    links.new(nodes.new("ShaderNodeTexCoord").outputs["Object"], noise.inputs["Vector"])
    links.new(noise.outputs["Color"], nodes["Principled BSDF"].inputs["Base Color"])
    mesh.materials.append(material)
    collection = bpy.data.collections.new("target")
    collection.objects.link(bpy.data.objects.new("target_body", mesh))
    bpy.data.libraries.write(str(path), {collection}, fake_user=True)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    return path
