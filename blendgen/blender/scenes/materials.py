"""Materials of the built world, one of each per scene (made on first use): facades whose colour is each
building's (the ``colour`` attribute, pieces.py) with a window grid laid out on the ``facade`` UV map in
metres, roofs, streets, paving, metal, wood, the white of wind turbines."""

import bpy

from blendgen.blender.compat import node_material
from blendgen.blender.scenes.geometry import noise_material, pattern_material, plain_material
from blendgen.blender.scenes.nodes import Graph
from blendgen.blender.scenes.pieces import COLOUR, UV_MAP

BAY, STOREY = 3.0, 3.0  # m, the window grid: one window per bay and storey
WINDOW = (0.28, 0.72), (0.32, 0.78)  # its share of the bay (across) and of the storey (up)
GLASS = (0.03, 0.045, 0.06), (0.2, 0.22, 0.24)  # dark to pale (reflections, curtains), per window


def _once(name, make):
    return bpy.data.materials.get(name) or make(name)


def _between(g, x, interval):
    lo, hi = interval
    return g.math("MULTIPLY", g.math("GREATER_THAN", x, lo), g.math("LESS_THAN", x, hi))


def _coloured(name, roughness, scale=None, windows=False):
    """The ``colour`` attribute, mottled by noise of ``scale`` features per metre (a roof's tiles and moss;
    walls are plain: a facade fills much of a town's frame, and every noise octave costs render time);
    with ``windows`` the window grid."""
    material = node_material(name)
    g = Graph(material.node_tree)
    bsdf = material.node_tree.nodes["Principled BSDF"]
    surface = colour = g.node("ShaderNodeAttribute", attribute_name=COLOUR).outputs["Color"]
    if scale:
        where = g.node("ShaderNodeTexCoord").outputs["Object"]
        mottle = g.node("ShaderNodeTexNoise", {"Vector": where, "Scale": scale, "Detail": 2.0}).outputs["Fac"]
        surface = g.mix(g.smoothstep(0.3, 0.7, mottle), g.scale(colour, 0.75), g.scale(colour, 1.15))
    if not windows:
        g.set(bsdf.inputs["Base Color"], surface)
        bsdf.inputs["Roughness"].default_value = roughness
        return material
    u, v, _ = g.xyz(g.node("ShaderNodeUVMap", uv_map=UV_MAP).outputs["UV"])
    column, row = g.math("DIVIDE", u, BAY), g.math("DIVIDE", v, STOREY)
    window = g.math("MULTIPLY", _between(g, g.math("FRACT", column), WINDOW[0]),
                    _between(g, g.math("FRACT", row), WINDOW[1]))
    cell = g.node("ShaderNodeCombineXYZ", {"X": g.math("FLOOR", column), "Y": g.math("FLOOR", row),
                                           "Z": g.math("MULTIPLY", g.xyz(colour)[0], 97.0)}).outputs[0]
    shade = g.node("ShaderNodeTexWhiteNoise", {"Vector": cell}).outputs["Value"]
    glass = g.mix(g.math("MULTIPLY", shade, shade), *GLASS)
    g.set(bsdf.inputs["Base Color"], g.mix(window, surface, glass))
    g.set(bsdf.inputs["Roughness"], g.math("ADD", roughness, g.math("MULTIPLY", window, 0.08 - roughness)))
    return material


def windowed_facade():
    """Walls in the building's colour with the window grid."""
    return _once("facade", lambda name: _coloured(name, 0.85, windows=True))


def gable():
    """Walls in the building's colour without windows (above the eaves)."""
    return _once("gable", lambda name: _coloured(name, 0.85))


def roof():
    return _once("roof", lambda name: _coloured(name, 0.8, scale=5.0))


def street():
    return _once("street", lambda name: noise_material(name, (0.1, 0.1, 0.11), 6.0))


def paving():
    return _once("paving", lambda name: pattern_material(name, "ShaderNodeTexChecker",
                                                         [(0.36, 0.35, 0.33), (0.43, 0.42, 0.39)], 1.5))


def metal():
    return _once("metal", lambda name: plain_material(name, (0.42, 0.44, 0.46), 0.45))


def wire():
    return _once("wire", lambda name: plain_material(name, (0.12, 0.12, 0.13), 0.4))


def wood():
    return _once("wood", lambda name: noise_material(name, (0.36, 0.27, 0.18), 6.0))


def white():
    return _once("turbine_white", lambda name: plain_material(name, (0.78, 0.79, 0.8), 0.35))
