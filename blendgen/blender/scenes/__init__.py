"""Environments (recipe ``scene``): one module per ``scene.kind``, each ``build(scene, spec, rng)``;
then ``scene.objects`` and, with ``scene.hdri``, an HDRI world instead of the scene's own.

Indoor scenes are closed rooms; outdoor skies and HDRIs are world backgrounds (infinite depth), so no
pixel ever shows background with the wrong flow. Random choices come from the recipe's ``seed``.
"""

import random

from blendgen.blender.scenes import blend_file, corridor, field, lab, urban
from blendgen.blender.scenes.lights import flat_world, hdri_world
from blendgen.blender.scenes.objects import add_objects


def _empty(scene, spec, rng):
    flat_world(scene, (0.5, 0.5, 0.5))


BUILDERS = {"field": field.build, "urban": urban.build, "lab": lab.build, "corridor": corridor.build,
            "blend": blend_file.build, "empty": _empty}


def build_environment(scene, recipe):
    spec = recipe["scene"]
    BUILDERS[spec["kind"]](scene, spec, random.Random(recipe["seed"]))
    add_objects(scene, spec["objects"])
    if spec["hdri"] is not None:
        hdri_world(scene, spec["hdri"], spec["hdri_strength"])
