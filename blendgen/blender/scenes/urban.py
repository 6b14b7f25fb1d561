"""``urban``: a street along y: road with lane marks, kerbs and pavements, seeded buildings with window
facades on both sides, street lamps (lit at night), benches and bollards; sun and physical sky."""

import bpy

from blendgen.blender.scenes.geometry import (noise_material, pattern_material, plain_material, plane,
                                              standing_box)
from blendgen.blender.scenes.sky import sun_and_sky

PAVEMENT = 3.5   # m, kerb to facade
KERB = 0.15      # m high
LAMP_SPACING = 20.0
FACADES = [(0.55, 0.45, 0.38), (0.7, 0.68, 0.62), (0.45, 0.4, 0.42), (0.62, 0.52, 0.4)]


def _street(collection, spec):
    length, road = spec["street_length"], spec["road_width"]
    plane("ground", (length * 3, length * 3), noise_material("ground", (0.3, 0.3, 0.27), 0.5), collection,
          (0, 0, -0.01))
    plane("road", (road, length), noise_material("asphalt", (0.12, 0.12, 0.13), 3.0), collection)
    paint = plain_material("lane_marks", (0.85, 0.85, 0.8))
    for index in range(int(length // 6)):
        plane(f"lane_mark_{index:03d}", (0.15, 3.0), paint, collection, (0, -length / 2 + 3 + 6 * index, 0.003))
    kerb = plain_material("kerb", (0.5, 0.5, 0.48))
    pavement = pattern_material("pavement", "ShaderNodeTexChecker", [(0.42, 0.41, 0.38), (0.5, 0.49, 0.45)], 2.0)
    for side in (-1, 1):
        x = side * (road / 2 + PAVEMENT / 2)
        standing_box(f"pavement_{side:+d}", (PAVEMENT, length, KERB), pavement, collection, x, 0)
        standing_box(f"kerb_{side:+d}", (0.2, length, KERB + 0.01), kerb, collection, side * (road / 2 + 0.1), 0)


def _buildings(collection, spec, rng):
    length, road = spec["street_length"], spec["road_width"]
    low, high = spec["building_height"]
    windows = [pattern_material(f"facade_{i}", "ShaderNodeTexBrick",
                                [colour, [c * 0.8 for c in colour], (0.08, 0.1, 0.12)], 0.3)
               for i, colour in enumerate(FACADES)]
    for side in (-1, 1):
        y = -length / 2
        while y < length / 2:
            width, depth = rng.uniform(8, 20), rng.uniform(10, 16)
            size = (depth, min(width, length / 2 - y), rng.uniform(low, high))
            x = side * (road / 2 + PAVEMENT + depth / 2)
            standing_box(f"building_{side:+d}_{y:+07.1f}", size, rng.choice(windows), collection,
                         x, y + size[1] / 2)
            y += size[1] + rng.uniform(0.0, 2.0)


def _furniture(collection, spec, rng, night):
    length, road = spec["street_length"], spec["road_width"]
    metal = plain_material("street_metal", (0.15, 0.16, 0.17), roughness=0.4)
    bulb = plain_material("lamp_bulb", (1.0, 0.85, 0.6), emission=8.0 if night else 0.5)
    wood = noise_material("bench_wood", (0.45, 0.3, 0.18), 8.0)
    for side in (-1, 1):
        edge = side * (road / 2 + 0.5)
        for index in range(int(length // LAMP_SPACING)):
            y = -length / 2 + LAMP_SPACING / 2 + LAMP_SPACING * index + (side > 0) * LAMP_SPACING / 2
            name = f"lamp_{side:+d}_{index:02d}"
            standing_box(f"{name}_pole", (0.14, 0.14, 6.0), metal, collection, edge, y)
            standing_box(f"{name}_arm", (1.2, 0.1, 0.1), metal, collection, edge - side * 0.6, y, 5.9)
            standing_box(f"{name}_head", (0.5, 0.25, 0.12), bulb, collection, edge - side * 1.1, y, 5.85)
            if night:
                _lamp_light(collection, name, (edge - side * 1.1, y, 5.8))
            bench_y = y + rng.uniform(3, LAMP_SPACING - 3)
            if bench_y < length / 2 and rng.random() < 0.6:
                bench_x = side * (road / 2 + PAVEMENT - 0.6)
                standing_box(f"bench_{side:+d}_{index:02d}", (0.5, 1.8, 0.08), wood, collection, bench_x, bench_y,
                             KERB + 0.42)
                standing_box(f"bench_{side:+d}_{index:02d}_legs", (0.4, 1.6, 0.42), metal, collection,
                             bench_x, bench_y, KERB)
            standing_box(f"bollard_{side:+d}_{index:02d}", (0.15, 0.15, 0.9), metal, collection,
                         edge, y + LAMP_SPACING / 4, KERB)


def _lamp_light(collection, name, location):
    light = bpy.data.lights.new(name, type="POINT")
    light.energy, light.color, light.shadow_soft_size = 400.0, (1.0, 0.8, 0.55), 0.2
    lamp = bpy.data.objects.new(f"{name}_light", light)
    lamp.location = location
    collection.objects.link(lamp)


def build(scene, spec, rng):
    sun_and_sky(scene, spec, rng)
    _street(scene.collection, spec)
    _buildings(scene.collection, spec, rng)
    _furniture(scene.collection, spec, rng, night=spec["sun_elevation"] < 0)
