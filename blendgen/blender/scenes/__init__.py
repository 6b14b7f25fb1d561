"""Environments (recipe ``scene``): one module per ``scene.kind``, each ``build(scene, spec, rng)``;
then ``scene.objects`` and, with ``scene.hdri``, an HDRI world instead of the scene's own (with
``hdri_ground`` a shadow catcher under it); ``finish_environment`` once the flyers are in.

Indoor scenes are closed rooms; outdoor skies and HDRIs are world backgrounds (infinite depth), so no
pixel ever shows background with the wrong flow. Random choices come from the recipe's ``seed``.
"""

import random

from blendgen.blender.scenes import blend_file, corridor, field, lab, landscape, urban
from blendgen.blender.scenes.haze import add_haze
from blendgen.blender.scenes.lights import flat_world, hdri_world, shadow_catcher
from blendgen.blender.scenes.objects import add_objects


def _empty(scene, spec, rng):
    flat_world(scene, (0.5, 0.5, 0.5))


BUILDERS = {"field": field.build, "urban": urban.build, "landscape": landscape.build, "lab": lab.build, "corridor": corridor.build,
            "blend": blend_file.build, "empty": _empty}


def build_environment(scene, recipe):
    spec = recipe["scene"]
    BUILDERS[spec["kind"]](scene, spec, random.Random(recipe["seed"]))
    add_objects(scene, spec["objects"])
    if spec["hdri"] is not None:
        hdri_world(scene, spec["hdri"], spec["hdri_strength"], spec["hdri_rotation"])
        if spec["hdri_ground"]:
            shadow_catcher(scene)


def finish_environment(recipe, skip):
    """What the scene does to everything in it, flyers included: the haze veils all but the ``skip``
    materials (the data layer's)."""
    spec = recipe["scene"]
    if spec.get("haze") and spec["haze"]["visibility"] is not None:
        add_haze(spec, skip)
