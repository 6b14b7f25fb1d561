"""Procedural trees, instanced: a few seeded variants of each species are built once as real meshes (every
twig and leaf is geometry, so depth, flow and occlusion stay exact at thin branches against the sky) and
placed as collection instances, so a forest of thousands costs the memory of the variants alone.

Species: ``leafless`` (a broadleaf in early spring: recursive branches down to twigs of ~2 cm),
``broadleaf`` (the same with clusters of leaves at the branch tips), ``conifer`` (a trunk with jagged
tiers of needles). Cycles gives an instance the pass index of its source objects: 0, the static world.
"""

import math

import bpy
from mathutils import Matrix, Vector

from blendgen.blender.scenes.geometry import plain_material
from blendgen.blender.scenes.pieces import Pieces, compass

REFERENCE_HEIGHT = 14.0  # m, variants are built this tall and scaled to each tree's height
VARIANTS = 4
SIDES = 5  # of a branch's cross-section
SINK = 0.5  # m of trunk below the ground, for ground that is not flat under the tree


class _Mesh(Pieces):
    """A variant's wood or crown: tubes of SIDES sides, and leaf quads."""

    def quad(self, centre, size, rng):
        frame = Matrix.Rotation(rng.uniform(0, math.pi), 3, "X") @ Matrix.Rotation(rng.uniform(0, 2 * math.pi), 3, "Z")
        self.add([centre + frame @ Vector((x * size / 2, y * size / 2, 0.0))
                  for x, y in ((-1, -0.6), (1, -0.6), (1, 0.6), (-1, 0.6))], [(0, 1, 2, 3)])


def _turn(direction, rng, low, high):
    """``direction`` turned by low..high degrees towards a random side, bent a little upwards."""
    axis = direction.orthogonal().normalized()
    axis.rotate(Matrix.Rotation(rng.uniform(0, 2 * math.pi), 3, direction))
    turned = Matrix.Rotation(math.radians(rng.uniform(low, high)), 3, axis) @ direction
    return (turned + Vector((0, 0, 0.2))).normalized()


def _branches(wood, crown, rng, levels, leaves):
    """A broadleaf skeleton: each branch forks into 2-3 shorter, thinner ones; ``leaves`` leaf quads (into
    ``crown``) around each tip."""
    trunk_top = Vector((rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), REFERENCE_HEIGHT * rng.uniform(0.3, 0.42)))
    wood.tube(Vector((0, 0, -SINK)), trunk_top, 0.28, 0.22, SIDES)
    stack = [(trunk_top, _turn(Vector((0, 0, 1)), rng, 0, 10), REFERENCE_HEIGHT * 0.24, 0.2, 1)]
    while stack:
        start, direction, length, radius, level = stack.pop()
        end = start + direction * length
        wood.tube(start, end, radius, radius * 0.7, SIDES)
        if level == levels:
            for _ in range(leaves):
                crown.quad(end + Vector([rng.uniform(-0.5, 0.5) for _ in range(3)]), rng.uniform(0.5, 0.9), rng)
            continue
        for _ in range(rng.choice((2, 3, 3))):
            stack.append((end, _turn(direction, rng, 18, 48), length * rng.uniform(0.68, 0.82), radius * 0.68,
                          level + 1))


def _conifer(wood, mesh, rng):
    """A spruce-like trunk with tiers of jagged needle cones, narrowing upwards."""
    height = REFERENCE_HEIGHT
    wood.tube(Vector((0, 0, -SINK)), Vector((0, 0, height)), 0.25, 0.03, SIDES)
    tiers = 9
    for tier in range(tiers):
        t = tier / tiers
        bottom = height * (0.12 + 0.8 * t)
        top = bottom + height * 0.2
        radius = height * 0.24 * (1 - t) + 0.3
        ring, corners = 11, []
        for k in range(ring):
            angle = 2 * math.pi * (k + rng.random() * 0.5) / ring
            r = radius * rng.uniform(0.75, 1.1)
            corners.append((r * math.cos(angle), r * math.sin(angle), bottom - rng.uniform(0, 0.4)))
        corners.append((0.0, 0.0, min(top, height + 0.5)))  # the apex
        mesh.add(corners, [(k, (k + 1) % ring, ring) for k in range(ring)]
                 + [tuple(range(ring - 1, -1, -1))])  # the underside


# broadleaves: levels of forking, leaf quads per twig
BROADLEAVES = {"leafless": (7, 0), "broadleaf": (5, 7)}
SPECIES = [*BROADLEAVES, "conifer"]


def materials():
    """Per species: (wood, crown) materials."""
    bark = plain_material("bark", (0.2, 0.17, 0.14), 0.9)  # plain: crowns are hit by many rays per pixel
    return {"leafless": (bark, None), "broadleaf": (bark, plain_material("leaves", (0.12, 0.25, 0.06), 0.7)),
            "conifer": (bark, plain_material("needles", (0.05, 0.13, 0.06), 0.8))}


def variants(species, rng, materials):
    """VARIANTS collections of one species (in no scene: instanced only)."""
    out = []
    for number in range(VARIANTS):
        name = f"tree_{species}_{number}"
        wood, crown = _Mesh(), _Mesh()
        if species == "conifer":
            _conifer(wood, crown, rng)
        else:
            _branches(wood, crown, rng, *BROADLEAVES[species])
        collection = bpy.data.collections.new(name)
        for part, mesh, material in ((0, wood, materials[0]), (1, crown, materials[1])):
            if mesh.faces:
                data = bpy.data.meshes.new(f"{name}_{part}")
                data.from_pydata(mesh.corners, [], mesh.faces)
                data.materials.append(material)
                collection.objects.link(bpy.data.objects.new(f"{name}_{part}", data))
        out.append(collection)
    return out


def places(group, rng):
    """(x, y) of each tree of a ``trees`` group: a ``line`` across the direction ``azimuth`` at ``distance``
    (trees evenly spaced along ``length``, jittered within ``depth``), a ``forest`` filling the band
    ``length`` wide from ``distance`` to ``distance + depth``, or ``scattered`` single trees all around in
    the ring from ``distance`` to ``distance + depth``."""
    count, distance, depth, length = group["count"], group["distance"], group["depth"], group["length"]
    ahead = compass(group["azimuth"])
    across = Vector((ahead.y, -ahead.x, 0.0))
    out = []
    for index in range(count):
        if group["layout"] == "scattered":
            radius = math.sqrt(rng.uniform(distance**2, (distance + depth)**2))
            point = compass(rng.uniform(0, 360)) * radius
        else:
            along = (index + 0.5) / count + rng.uniform(-0.3, 0.3) / count if group["layout"] == "line" \
                else rng.random()
            point = ahead * (distance + rng.uniform(0, depth)) + across * (along - 0.5) * length
        out.append((point.x, point.y))
    return out


def plant(scene, groups, heights, rng):
    """Every tree of ``groups`` as an instance of a seeded variant of its species, standing on ``heights``."""
    collection = bpy.data.collections.new("trees")
    scene.collection.children.link(collection)
    shared, species_variants = materials(), {}
    for number, group in enumerate(groups):
        species = group["species"]
        if species not in species_variants:
            species_variants[species] = variants(species, rng, shared[species])
        low, high = group["height"]
        for index, (x, y) in enumerate(places(group, rng)):
            tree = bpy.data.objects.new(f"tree_{number:02d}_{index:05d}", None)
            tree.instance_type, tree.instance_collection = "COLLECTION", rng.choice(species_variants[species])
            tree.location = (x, y, float(heights(x, y)))
            tree.rotation_euler = (0.0, 0.0, rng.uniform(0, 2 * math.pi))
            tree.scale = (rng.uniform(low, high) / REFERENCE_HEIGHT,) * 3
            collection.objects.link(tree)
