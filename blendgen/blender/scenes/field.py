"""``field``: a noise-textured ground plane, a few seeded blocks for parallax, sun and physical sky."""

import math

from blendgen.blender.scenes.geometry import noise_material, plane, standing_box
from blendgen.blender.scenes.sky import sun_and_sky

CLEAR_RADIUS = 30.0  # m around the origin, where the recipes fly, kept free of blocks


def build(scene, spec, rng):
    sun_and_sky(scene, spec, rng)
    plane("ground", (spec["ground_size"], spec["ground_size"]),
          noise_material("ground", spec["ground_color"], 0.8), scene.collection)
    material = noise_material("blocks", (0.35, 0.33, 0.3), 6.0)
    extent = spec["ground_size"] / 2 * 0.8
    for index in range(12):
        size = (rng.uniform(1, 6), rng.uniform(1, 6), rng.uniform(1, 8))
        radius, angle = rng.uniform(CLEAR_RADIUS, max(CLEAR_RADIUS + 1, extent)), rng.uniform(0, 2 * math.pi)
        standing_box(f"block_{index:02d}", size, material, scene.collection,
                     radius * math.cos(angle), radius * math.sin(angle))
