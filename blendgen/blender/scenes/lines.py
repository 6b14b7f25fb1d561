"""``lines``: things standing in a row along a polyline on the ground, the thin structures drone detectors
mistake for drones. ``power_line``: wooden poles with a cross-arm and three wires; ``pylons``: steel
lattice towers with two cross-arms a side, four conductors and an earth wire on top; ``fence``: posts and two
rails; ``lamps``: lamp posts, arms to the left of the line's direction.

Wires hang between their attachment points as catenaries whose mid-span sag is ``sag`` of the span.
Poles, lattice bars and wires are real geometry two centimetres or more thick, so like twigs they keep
exact depth, flow and occlusion where they are thinner than a pixel (the super-resolved ground truth
shows their coverage). All static world.
"""

import math

from mathutils import Vector

from blendgen.blender.scenes import materials
from blendgen.blender.scenes.pieces import Pieces
from blendgen.blender.scenes.trees import SINK

WIRE_SEGMENTS = 24  # per span
UP = Vector((0.0, 0.0, 1.0))


def stations(points, spacing):
    """(position, unit direction) every ``spacing`` m along the polyline ``points`` (x, y), both ends included."""
    points = [Vector((x, y, 0.0)) for x, y in points]
    lengths = [(b - a).length for a, b in zip(points, points[1:])]
    total = sum(lengths)
    count = max(1, round(total / spacing))
    out, segment, start = [], 0, 0.0
    for k in range(count + 1):
        at = total * k / count
        while segment < len(lengths) - 1 and at > start + lengths[segment]:
            start += lengths[segment]
            segment += 1
        a, b = points[segment], points[segment + 1]
        direction = (b - a).normalized()
        out.append((a + direction * min(at - start, lengths[segment]), direction))
    return out


def catenary(a, b, sag):
    """Points of a wire hanging from ``a`` to ``b``: the chord plus a catenary of a level span whose sag at
    mid-span is ``sag`` times the span."""
    span = (b - a).xy.length
    depth = sag * span
    if depth <= 0:
        return [a, b]
    lo, hi = span / 1e4, span * 1e4  # the catenary parameter c: c (cosh(span / 2c) - 1) = depth
    for _ in range(100):
        c = math.sqrt(lo * hi)
        lo, hi = (c, hi) if c * (math.cosh(min(span / (2 * c), 700.0)) - 1) > depth else (lo, c)
    c = math.sqrt(lo * hi)
    return [a + (b - a) * t + UP * (c * (math.cosh((t - 0.5) * span / c) - math.cosh(span / (2 * c))))
            for t in (k / WIRE_SEGMENTS for k in range(WIRE_SEGMENTS + 1))]


def _wires(pieces, tops, sag, radius):
    """Wires from each pole's attachment points to the next pole's."""
    for here, there in zip(tops, tops[1:]):
        for a, b in zip(here, there):
            pieces.polyline(catenary(a, b, sag), radius)


def _pole(pieces, base, direction, height):
    """A wooden pole with a cross-arm across the line; returns its three attachment points."""
    side = Vector((-direction.y, direction.x, 0.0))
    top = base + UP * height
    pieces.tube(base - UP * SINK, top, 0.14, 0.11, 6)
    arm = top - UP * 0.45
    pieces.box(arm, (0.12, 2.4, 0.12), math.atan2(direction.y, direction.x))
    return [arm + side * 1.05 + UP * 0.2, top + UP * 0.15, arm - side * 1.05 + UP * 0.2]


def _pylon(pieces, base, direction, height):
    """A steel lattice tower: four legs tapering upwards, braced panel by panel, two cross-arms each side;
    returns its five attachment points (four conductors under the arms' tips, the earth wire on top)."""
    side = Vector((-direction.y, direction.x, 0.0))
    half_base, half_top, panels = 0.13 * height, 0.035 * height, 8

    def corner(k, z):  # the legs' corners at height z
        half = half_base + (half_top - half_base) * z / height
        sx, sy = ((1, 1), (1, -1), (-1, -1), (-1, 1))[k]
        return base + direction * sx * half + side * sy * half + UP * z

    for k in range(4):
        pieces.tube(corner(k, -SINK), corner(k, height), 0.14, 0.1, 4)
        for p in range(panels):  # a ring and a diagonal on each face of each panel
            z0, z1 = height * p / panels, height * (p + 1) / panels
            pieces.tube(corner(k, z1), corner((k + 1) % 4, z1), 0.05, 0.05, 4)
            ends = (corner(k, z0), corner((k + 1) % 4, z1)) if p % 2 else (corner((k + 1) % 4, z0), corner(k, z1))
            pieces.tube(*ends, 0.04, 0.04, 4)
    points = []
    for level, reach in ((0.72, 0.32), (0.86, 0.26)):
        z = height * level
        for sign in (1, -1):
            root = base + UP * z
            tip = root + side * sign * reach * height
            pieces.tube(root + side * sign * half_top, tip, 0.12, 0.08, 4)
            pieces.tube(root + side * sign * half_top + UP * 1.6, tip, 0.06, 0.06, 4)
            pieces.tube(tip, tip - UP * 2.2, 0.08, 0.08, 5)  # the insulator string
            points.append(tip - UP * 2.2)
    peak = base + UP * (height + 3.0)
    pieces.tube(base + UP * height, peak, 0.1, 0.06, 4)
    return points + [peak]


def lamp_post(pieces, base, ground, toward, height, slot=0):
    """A lamp post at ``base`` (x, y) standing on ``ground``, its arm and head reaching ``toward``."""
    foot = Vector((base.x, base.y, ground(base.x, base.y)))
    top = foot + UP * height
    pieces.tube(foot - UP * SINK, top, 0.09, 0.06, 6, slot)
    head = top + toward * 1.3 - UP * 0.1
    pieces.tube(top - UP * 0.1, head, 0.04, 0.04, 4, slot)
    pieces.box(head - UP * 0.08, (0.55, 0.25, 0.12), math.atan2(toward.y, toward.x), slot)


def fence(pieces, points, ground, spacing, height):
    """Posts every ``spacing`` m along ``points`` and two rails between them, following the ground."""
    posts = [(p, d, Vector((p.x, p.y, ground(p.x, p.y)))) for p, d in stations([q.xy for q in points], spacing)]
    for _, direction, foot in posts:
        pieces.box(foot + UP * (height - SINK) / 2, (0.1, 0.1, height + SINK), math.atan2(direction.y, direction.x))
    for (_, _, a), (_, _, b) in zip(posts, posts[1:]):
        for level in (0.45, 0.9):
            pieces.tube(a + UP * height * level, b + UP * height * level, 0.035, 0.035, 4)


def build(specs, heights, collection):
    """Every line of ``specs`` (the recipe's ``lines``), one object per kind of part."""
    ground = lambda x, y: float(heights(x, y))  # noqa: E731
    poles, steel, wires, fences, lamps = Pieces(), Pieces(), Pieces(), Pieces(), Pieces()
    for spec in specs:
        kind, spacing, height = spec["kind"], spec["spacing"], spec["height"]
        if kind == "fence":
            fence(fences, [Vector((x, y, 0.0)) for x, y in spec["points"]], ground, spacing, height)
            continue
        tops = []
        for position, direction in stations(spec["points"], spacing):
            base = Vector((position.x, position.y, ground(position.x, position.y)))
            if kind == "lamps":
                lamp_post(lamps, base, ground, Vector((-direction.y, direction.x, 0.0)), height)
            elif kind == "power_line":
                tops.append(_pole(poles, base, direction, height))
            else:
                tops.append(_pylon(steel, base, direction, height))
        _wires(wires, tops, spec["sag"], 0.012 if kind == "power_line" else 0.02)
    poles.object("poles", [materials.wood], collection)
    steel.object("pylons", [materials.metal], collection)
    wires.object("wires", [materials.wire], collection)
    fences.object("line_fences", [materials.wood], collection)
    lamps.object("lamp_posts", [materials.metal], collection)
