"""``corridor``: floor, walls, ceiling and end walls of a closed corridor along y (centred on x = 0),
doors on both walls, ceiling lights, and a painted centre line on the floor (x = 0, z = 0) whose image
the camera pose labels describe (blendgen/export/corridor.py)."""

from blendgen.blender.scenes.geometry import noise_material, plain_material, plane, room, standing_box
from blendgen.blender.scenes.lights import ceiling_light, fixture_material

LINE_COLOUR = (0.9, 0.7, 0.05)  # yellow: stands out from the grey floor in the test renders
LIGHT_SPACING = 4.0  # m
LIGHT_POWER = 15.0   # W per ceiling light at light_strength 1
DOOR = (0.05, 0.9, 2.0)  # proud of the wall, wide, high; m
DOOR_COLOURS = [(0.45, 0.28, 0.15), (0.3, 0.35, 0.45), (0.55, 0.55, 0.5)]


def build(scene, spec, rng):
    collection = scene.collection
    width, height, length = spec["width"], spec["height"], spec["length"]
    room("corridor", (width, length, height), [noise_material("corridor_floor", (0.4, 0.4, 0.38), 3.0),
                                               noise_material("corridor_walls", (0.7, 0.7, 0.66), 2.0),
                                               plain_material("corridor_ceiling", (0.8, 0.8, 0.8))], collection)
    if spec["line_width"] > 0:
        # 2 mm above the floor against z-fighting; the labels' line is z = 0 (0.002 m is far below 1 px)
        plane("centre_line", (spec["line_width"], length), plain_material("centre_line", LINE_COLOUR, 0.5),
              collection, (0.0, 0.0, 0.002))
    doors = [noise_material(f"door_{i}", colour, 4.0) for i, colour in enumerate(DOOR_COLOURS)]
    door_height = min(DOOR[2], height - 0.1)
    for side in (-1, 1):
        y = -length / 2 + spec["door_spacing"] * rng.uniform(0.3, 1.0)
        while y + DOOR[1] / 2 < length / 2:
            standing_box(f"door_{side:+d}_{y:+07.2f}", (DOOR[0], DOOR[1], door_height), rng.choice(doors),
                         collection, side * (width / 2 - DOOR[0] / 2), y)
            y += spec["door_spacing"] * rng.uniform(0.8, 1.2)
    fixture = fixture_material()
    count = max(1, round(length / LIGHT_SPACING))
    for index in range(count):
        ceiling_light(f"light_{index:03d}", (0.0, (index + 0.5) * length / count - length / 2, height),
                      (min(1.2, width * 0.6), 0.3), LIGHT_POWER * spec["light_strength"], fixture, collection)
