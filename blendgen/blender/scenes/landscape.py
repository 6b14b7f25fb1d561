"""``landscape``: height-field terrain kilometres wide with a ground material, tree lines, forests and single
trees, a built world (built.py), under the physical sky with clouds and haze."""

from blendgen.blender.compat import node_material
from blendgen.blender.scenes import built
from blendgen.blender.scenes.nodes import Graph
from blendgen.blender.scenes.sky import sun_and_sky
from blendgen.blender.scenes.terrain import Heights, terrain
from blendgen.blender.scenes.trees import plant

# per ground: two colours (mottled by noise at two scales, metres and tens of metres), roughness, features
# per metre of the fine noise, stripes (ploughed or sown rows) per metre or 0
GROUNDS = {
    "grass": ((0.09, 0.17, 0.05), (0.2, 0.26, 0.09), 0.9, 3.0, 0.0),
    "meadow": ((0.12, 0.2, 0.06), (0.3, 0.3, 0.12), 0.9, 2.0, 0.0),
    "soil": ((0.12, 0.08, 0.05), (0.22, 0.16, 0.1), 0.95, 4.0, 0.0),
    "field": ((0.14, 0.1, 0.06), (0.2, 0.22, 0.09), 0.95, 3.0, 2.0),
    "gravel": ((0.25, 0.24, 0.22), (0.4, 0.38, 0.35), 0.9, 12.0, 0.0),
    "rock": ((0.2, 0.19, 0.18), (0.38, 0.36, 0.33), 0.8, 1.0, 0.0),
    "sand": ((0.45, 0.38, 0.26), (0.6, 0.52, 0.38), 0.9, 6.0, 0.0),
    "snow": ((0.7, 0.72, 0.76), (0.9, 0.9, 0.92), 0.6, 2.0, 0.0),
    "asphalt": ((0.07, 0.07, 0.08), (0.16, 0.16, 0.17), 0.85, 10.0, 0.0),
    "water": ((0.02, 0.05, 0.07), (0.04, 0.09, 0.11), 0.06, 0.5, 0.0),
}


def ground_material(kind):
    """A ground of ``kind`` with structure at every scale: fine noise, large patches, optional rows."""
    dark, light, roughness, scale, rows = GROUNDS[kind]
    material = node_material(f"ground_{kind}")
    g = Graph(material.node_tree)
    bsdf = material.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Roughness"].default_value = roughness
    where = g.node("ShaderNodeTexCoord").outputs["Object"]
    fine = g.node("ShaderNodeTexNoise", {"Vector": where, "Scale": scale, "Detail": 4.0}).outputs["Fac"]
    patches = g.node("ShaderNodeTexNoise", {"Vector": where, "Scale": 0.02, "Detail": 2.0}).outputs["Fac"]
    mottle = g.math("ADD", g.math("MULTIPLY", fine, 0.5), g.math("MULTIPLY", patches, 0.8))
    if rows:
        stripes = g.node("ShaderNodeTexWave", {"Vector": where, "Scale": rows / 6.0, "Distortion": 0.5}).outputs["Fac"]
        mottle = g.math("ADD", mottle, g.math("MULTIPLY", stripes, 0.15))
    factor = g.smoothstep(0.45, 0.95, mottle)
    g.set(bsdf.inputs["Base Color"], g.mix(factor, dark, light))
    return material


def build(scene, spec, rng):
    sun_and_sky(scene, spec, rng)
    heights = Heights(spec, rng)
    terrain("terrain", spec, heights, ground_material(spec["ground"]), scene.collection)
    plant(scene, spec["trees"], heights, rng)
    built.build(scene, spec, heights, rng)
