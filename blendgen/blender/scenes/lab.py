"""``lab``: a closed room (tiled floor, noise-textured walls) with seeded tables and wall shelves holding
boxes, and a grid of ceiling area lights. An aisle along the room's y axis (|x| < AISLE) stays clear
where the room is wide enough (x >= 7 m)."""

from blendgen.blender.scenes.geometry import noise_material, pattern_material, plain_material, room, standing_box
from blendgen.blender.scenes.lights import ceiling_light, fixture_material

AISLE = 1.5         # m either side of x = 0
LIGHT_POWER = 30.0  # W per ceiling light at light_strength 1
CLUTTER = [(0.7, 0.2, 0.15), (0.2, 0.35, 0.6), (0.8, 0.7, 0.2), (0.3, 0.5, 0.3), (0.85, 0.85, 0.82)]


def _table(collection, name, x, y, rng, top, metal, boxes):
    w, d = rng.uniform(1.2, 2.0), rng.uniform(0.6, 0.9)
    standing_box(f"{name}_top", (w, d, 0.04), top, collection, x, y, 0.72)
    for i, (sx, sy) in enumerate([(-1, -1), (-1, 1), (1, -1), (1, 1)]):
        standing_box(f"{name}_leg{i}", (0.05, 0.05, 0.72), metal, collection, x + sx * (w / 2 - 0.05),
                     y + sy * (d / 2 - 0.05))
    for i in range(rng.randint(0, 3)):
        size = (rng.uniform(0.1, 0.4), rng.uniform(0.1, 0.4), rng.uniform(0.05, 0.35))
        standing_box(f"{name}_item{i}", size, rng.choice(boxes), collection,
                     x + rng.uniform(-w / 3, w / 3), y + rng.uniform(-d / 4, d / 4), 0.76)


def _shelf(collection, name, x, y, rng, wood, boxes):
    width, depth, height = rng.uniform(1.0, 2.0), 0.4, rng.uniform(1.6, 2.2)
    for side in (-1, 1):
        standing_box(f"{name}_side{side:+d}", (depth, 0.03, height), wood, collection, x,
                     y + side * width / 2)
    for level in range(4):
        z = 0.1 + level * (height - 0.1) / 3.5
        standing_box(f"{name}_board{level}", (depth, width, 0.025), wood, collection, x, y, z)
        for i in range(rng.randint(0, 3)):
            size = (rng.uniform(0.15, 0.35), rng.uniform(0.1, 0.3), rng.uniform(0.1, 0.3))
            standing_box(f"{name}_box{level}_{i}", size, rng.choice(boxes), collection,
                         x, y + rng.uniform(-width / 3, width / 3), z + 0.025)


def build(scene, spec, rng):
    collection = scene.collection
    sx, sy, sz = spec["size"]
    room("lab", spec["size"], [pattern_material("lab_floor", "ShaderNodeTexChecker",
                                                [(0.35, 0.35, 0.33), (0.42, 0.42, 0.4)], 1.7),
                               noise_material("lab_walls", (0.75, 0.74, 0.7), 2.0),
                               plain_material("lab_ceiling", (0.85, 0.85, 0.85))], collection)
    top, metal = noise_material("table_top", (0.55, 0.5, 0.42), 5.0), plain_material("metal", (0.6, 0.6, 0.62), 0.3)
    wood = noise_material("shelf_wood", (0.5, 0.35, 0.2), 6.0)
    boxes = [noise_material(f"clutter_{i}", colour, 12.0) for i, colour in enumerate(CLUTTER)]
    inner = sx / 2 - 1.05  # the farthest a table's centre may be from x = 0 (tables are up to 2 m long)
    for index in range(spec["tables"]):
        x = rng.choice((-1, 1)) * min(inner, AISLE + 1.0 + rng.uniform(0, max(0.0, inner - AISLE - 1.0)))
        _table(collection, f"table_{index:02d}", x, rng.uniform(-sy / 2 + 1, sy / 2 - 1), rng, top, metal, boxes)
    for index in range(spec["shelves"]):
        side = 1 if index % 2 else -1
        _shelf(collection, f"shelf_{index:02d}", side * (sx / 2 - 0.25), rng.uniform(-sy / 2 + 1.2, sy / 2 - 1.2),
               rng, wood, boxes)
    fixture = fixture_material()
    columns, rows = max(1, round(sx / 4)), max(1, round(sy / 4))
    for i in range(columns):
        for j in range(rows):
            ceiling_light(f"light_{i}_{j}", ((i + 0.5) * sx / columns - sx / 2, (j + 0.5) * sy / rows - sy / 2, sz),
                          (1.2, 0.3), LIGHT_POWER * spec["light_strength"], fixture, collection)
