"""``wind_turbines``: rows of three-bladed turbines, towers and nacelles static, the rotors turning.

A row stands across the direction ``azimuth`` at ``distance``, ``count`` turbines evenly spaced along
``length`` (jittered), hub heights drawn in ``hub_height``; all rotors face ``facing`` (the wind's side).
Each rotor (hub and blades) is an object of its own marked as a moving part of the world (movers.py):
it turns clockwise seen from the front at ``rpm`` from a seeded phase, has its own Object Index, and
its pose per frame is in the metadata, so its flow and occlusion are exact and it is not static world.
"""

import math

from mathutils import Vector

from blendgen.blender import movers
from blendgen.blender.scenes import materials
from blendgen.blender.scenes.pieces import Pieces, compass
from blendgen.blender.scenes.trees import SINK


def _rotor(name, diameter, collection):
    """Hub and three blades in the local XY plane, the axis along local Z (the front)."""
    rotor = Pieces()
    hub = 0.035 * diameter
    rotor.tube((0, 0, -hub), (0, 0, hub), hub, hub * 0.4, 8)
    for k in range(3):
        a = 2 * math.pi * k / 3
        along, across = Vector((math.cos(a), math.sin(a), 0.0)), Vector((-math.sin(a), math.cos(a), 0.0))
        corners, faces = [], []
        for r, chord in ((hub, 0.04), (0.2 * diameter, 0.045), (0.5 * diameter, 0.008)):  # chord / diameter
            chord *= diameter
            for c, z in ((-0.5, -0.3), (0.5, -0.15), (0.5, 0.15), (-0.5, 0.3)):  # an aerofoil-ish section
                corners.append(along * r + across * c * chord + Vector((0, 0, z * chord * 0.4)))
        for ring in range(2):
            first = 4 * ring
            faces += [(first + i, first + (i + 1) % 4, first + 4 + (i + 1) % 4, first + 4 + i) for i in range(4)]
        faces.append((8, 9, 10, 11))
        rotor.add(corners, faces)
    return rotor.object(name, [materials.white], collection)


def build(specs, heights, rng, collection):
    """Every row of ``specs`` (the recipe's ``wind_turbines``)."""
    static = Pieces()
    number = 0
    for spec in specs:
        ahead = compass(spec["azimuth"])
        across = Vector((ahead.y, -ahead.x, 0.0))
        front = compass(spec["facing"] if spec["facing"] is not None else (spec["azimuth"] + 180.0) % 360.0)
        diameter, count = spec["rotor_diameter"], spec["count"]
        for index in range(count):
            along = (index + 0.5) / count - 0.5 + rng.uniform(-0.2, 0.2) / count
            place = ahead * (spec["distance"] + rng.uniform(-0.05, 0.05) * diameter) + across * along * spec["length"]
            base = Vector((place.x, place.y, float(heights(place.x, place.y))))
            hub = base + Vector((0.0, 0.0, rng.uniform(*spec["hub_height"])))
            static.tube(base - Vector((0, 0, SINK)), hub, 0.025 * diameter, 0.014 * diameter, 16)
            nacelle = (0.12 * diameter, 0.04 * diameter, 0.042 * diameter)
            static.box(hub - front * 0.03 * diameter, nacelle, math.atan2(front.y, front.x))
            rotor = _rotor(f"turbine_rotor_{number:03d}", diameter, collection)
            rotor.location = hub + front * 0.055 * diameter
            movers.mark(rotor, spec["rpm"])
            # local Z onto ``front``: Euler ZYX is R = Rx(90) Ry(180 - facing) Rz(spin)
            facing = math.degrees(math.atan2(front.x, front.y))
            rotor.rotation_euler = (math.pi / 2, math.radians(180.0 - facing), rng.uniform(0, 2 * math.pi))
            number += 1
    static.object("turbines", [materials.white], collection)
