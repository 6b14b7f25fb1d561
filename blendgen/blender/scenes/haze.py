"""Haze on surfaces (aerial perspective): what a camera ray hits at distance d keeps exp(-3.912 d / V) of
its light (V: the visibility, where contrast falls to 2 %) and the rest is the haze's colour.

It is a blend in each material, for camera rays only (light bouncing between surfaces is unhazed), not a
volume: the data layer's override material never sees it, so depth, flow and object ids stay those of
the surface. The world thickens towards the horizon with the same colour (``sky.py``).

The veil's emission shines on camera rays alone, so a material that did not glow before is no light
(``emission_sampling`` none): Cycles would otherwise sample every hazed triangle (terrain, each tree) as
a mesh light that never lights anything, which doubled a landscape's render time.
"""

import bpy

from blendgen.blender.scenes.nodes import Graph
from blendgen.blender.scenes.sky import KOSCHMIEDER, haze_colour


def _glows(tree):
    """Whether a material's own nodes emit light (then Cycles keeps sampling it as a light)."""
    for node in tree.nodes:
        if node.bl_idname in ("ShaderNodeEmission", "ShaderNodeBackground"):
            return True
        if node.bl_idname == "ShaderNodeBsdfPrincipled":
            strength = node.inputs["Emission Strength"]
            if strength.is_linked or strength.default_value > 0:
                return True
    return False


def add_haze(spec, skip):
    """Veil every local material of the file (scene and flyers alike) but those in ``skip``."""
    colour = haze_colour(spec)
    for material in list(bpy.data.materials):
        if material.library is not None or material.name in skip or material.node_tree is None:
            continue
        tree = material.node_tree
        output = next((n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial" and n.is_active_output),
                      None)
        if output is None or not output.inputs["Surface"].is_linked:
            continue
        glows = _glows(tree)
        g = Graph(tree)
        surface = output.inputs["Surface"].links[0].from_socket
        distance = g.node("ShaderNodeCameraData").outputs["View Distance"]
        veil = g.math("SUBTRACT", 1.0, g.math("EXPONENT", g.math("MULTIPLY", distance,
                                                                  -KOSCHMIEDER / spec["haze"]["visibility"])))
        veil = g.math("MULTIPLY", veil, g.node("ShaderNodeLightPath").outputs["Is Camera Ray"])
        air = g.node("ShaderNodeEmission", {"Color": colour, "Strength": 1.0})
        blend = g.node("ShaderNodeMixShader", {"Fac": veil})
        g.set(blend.inputs[1], surface)
        g.set(blend.inputs[2], air.outputs[0])
        g.set(output.inputs["Surface"], blend.outputs[0])
        if not glows:
            material.cycles.emission_sampling = "NONE"
