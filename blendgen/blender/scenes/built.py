"""The built world of a landscape: blocks of buildings with their streets (``buildings``), then ``lines``
(lines.py) and ``wind_turbines`` (turbines.py).

A block lies across the direction ``azimuth``, from ``distance`` to ``distance + depth``: rows of plots
back to back between streets that run across it, cut by cross streets into blocks. A ``town`` fills
its plots with terraced buildings, a ``suburb`` with detached houses set back in gardens, a ``harbour``
with a terraced front of narrow gabled houses on a paved quay whose first street is the quay's edge.
Plots are taken nearest the origin first until ``count``. Walls are whole storeys of 3 m and
footprints whole bays of 3 m, so the window grid of the facade material (a UV map in metres, see
pieces.py) fits every wall; facade and roof colours are drawn per building from the palettes.
Everything here is static world (pass index 0) but the turbines' rotors.
"""

import math

import bpy
from mathutils import Vector

from blendgen.blender.scenes import lines, materials, turbines
from blendgen.blender.scenes.pieces import Pieces, compass, heading_axes
from blendgen.blender.scenes.trees import SINK

STOREY = BAY = 3.0  # m
QUAY = 1.5  # m, a harbour quay's top above the ground (the water)
LIFT = 0.03  # m, streets above the ground
FACADE, GABLE, ROOF = 0, 1, 2  # material slots of the buildings
EAVES = 0.4  # m a detached house's roof reaches past its walls (a terraced one's would cut its neighbours')

PALETTES = {
    "town": [(0.55, 0.45, 0.38), (0.7, 0.68, 0.62), (0.45, 0.4, 0.42), (0.62, 0.52, 0.4), (0.48, 0.24, 0.17),
             (0.74, 0.7, 0.58), (0.35, 0.34, 0.33)],
    "suburb": [(0.8, 0.8, 0.77), (0.8, 0.7, 0.45), (0.45, 0.11, 0.07), (0.6, 0.62, 0.62), (0.5, 0.6, 0.68),
               (0.4, 0.28, 0.18), (0.65, 0.6, 0.5)],
    "harbour": [(0.6, 0.12, 0.08), (0.78, 0.56, 0.2), (0.85, 0.76, 0.38), (0.82, 0.82, 0.8), (0.2, 0.45, 0.45),
                (0.16, 0.22, 0.36), (0.7, 0.35, 0.2)],
}
ROOF_COLOURS = {"pitched": [(0.35, 0.12, 0.07), (0.13, 0.13, 0.14), (0.27, 0.17, 0.1), (0.07, 0.07, 0.08),
                            (0.3, 0.31, 0.3)],
                "flat": [(0.2, 0.2, 0.2), (0.3, 0.29, 0.27), (0.16, 0.16, 0.17)]}
# per layout: plot depth (m, street to back), bays of a building's width and depth, setback (m), terraced,
# block length (m between cross streets), ridge along the street (else towards it)
LAYOUTS = {
    "town": (14.0, (3, 7), (4, 4), (0.0, 0.0), True, 90.0, True),
    "suburb": (30.0, (3, 4), (3, 3), (5.0, 8.0), False, 130.0, True),
    "harbour": (14.0, (2, 3), (4, 4), (0.0, 0.0), True, 70.0, False),
}
SUBURB_PLOT = (20.0, 26.0)  # m, width of a suburb's plots


class _Block:
    """The frame of a building group: ``point(s, t)`` is s m across and t m ahead of the origin."""

    def __init__(self, group):
        self.ahead = compass(group["azimuth"])
        self.across = Vector((self.ahead.y, -self.ahead.x, 0.0))
        self.heading = math.atan2(self.across.y, self.across.x)

    def point(self, s, t):
        return self.across * s + self.ahead * t


def _plots(group, rng):
    """(s0, s1, front, into, street) of every plot: across from s0 to s1, its street front at t = front, the
    plot lying ``into`` (+1 ahead, -1 back) from there, ``street`` the index of its street; and the streets
    (t of the centre, width), the harbour's first (its quay edge) at least 15 m wide."""
    depth_plot, width_bays, _, _, terraced, block, _ = LAYOUTS[group["layout"]]
    width, far, half = group["street_width"], group["distance"] + group["depth"], group["length"] / 2
    street = max(width, 15.0) if group["layout"] == "harbour" else width
    plots, streets, t = [], [], group["distance"]
    while True:
        streets.append((t + street / 2, street))
        t += street
        if t + depth_plot > far:
            break
        rows = [(t, 1, len(streets) - 1)]
        if t + 2 * depth_plot + width <= far:  # a back row, with the next street behind it
            rows.append((t + 2 * depth_plot, -1, len(streets)))
        for front, into, number in rows:
            plots += [(s0, s1, front, into, number)
                      for s0, s1 in _split(-half, half, block, width, terraced and width_bays, rng)]
        if len(rows) == 1:
            break
        t += 2 * depth_plot
        street = width
    return plots, streets


def _split(s0, s1, block, width, bays, rng):
    """The plots (s0, s1) along a row: blocks between cross streets ``block`` m apart, each cut into
    terraced buildings of ``bays`` (min, max) whole bays wide, or (no bays) into suburb plots."""
    count = max(1, round((s1 - s0) / block))
    step = (s1 - s0) / count
    out = []
    for k in range(count):
        a = s0 + k * step + (width / 2 if k else 0.0)
        b = s0 + (k + 1) * step - (width / 2 if k < count - 1 else 0.0)
        while b - a >= 2 * BAY:
            if bays:
                size = min(rng.randint(*bays) * BAY, math.floor((b - a) / BAY) * BAY)
            else:
                size = min(rng.uniform(*SUBURB_PLOT), b - a)
            out.append((a, a + size))
            a += size
    return out


def cross_streets(group):
    """The s centres of a group's cross streets."""
    block, half = LAYOUTS[group["layout"]][5], group["length"] / 2
    count = max(1, round(group["length"] / block))
    return [-half + k * group["length"] / count for k in range(1, count)]


def _building(pieces, frame, ground, centre, size, height, roof, along_street, over, wall, tile, rng):
    """Walls of ``size`` (across, ahead) and ``height`` on the lowest ground under them, with a flat roof
    (and up to two plant rooms or stair housings on it) or a gabled one (the ridge along the street when
    ``along_street``) reaching ``over`` m beyond the walls."""
    heading = frame.heading if along_street else frame.heading + math.pi / 2
    if not along_street:
        size = size[::-1]
    x, y = heading_axes(heading)
    w, d = size[0] / 2, size[1] / 2
    footprint = [centre + x * sx * w + y * sy * d for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    base = min(ground(p.x, p.y) for p in footprint)
    bottom, top = base - SINK, base + height
    up = Vector((0, 0, 1))
    lengths = [2 * w, 2 * d, 2 * w, 2 * d]
    for k in range(4):  # four walls, u along each from its first corner, v above the base
        a, b = footprint[k], footprint[(k + 1) % 4]
        pieces.add([a + up * bottom, b + up * bottom, b + up * top, a + up * top], [(0, 1, 2, 3)], FACADE, wall,
                   [[(0.0, -SINK), (lengths[k], -SINK), (lengths[k], height), (0.0, height)]])
    eaves = [p + up * top for p in footprint]
    if roof == "flat":
        pieces.add(eaves, [(0, 1, 2, 3)], ROOF, tile)
        for _ in range(rng.randint(0, 2)):
            a, b, h = rng.uniform(1.2, 3.0), rng.uniform(1.2, 3.0), rng.uniform(1.0, 2.5)
            where = x * rng.uniform(-1, 1) * (w - a / 2 - 0.5) + y * rng.uniform(-1, 1) * max(0.0, d - b / 2 - 0.5)
            pieces.box(centre + where + up * (top + h / 2), (a, b, h), heading, ROOF, (0.42, 0.42, 0.41))
        return
    rise = d * math.tan(math.radians(32.0))
    ridge = [centre + x * sx * (w + over) + up * (top + rise) for sx in (-1, 1)]
    for sy in (-1, 1):  # the two slopes, past the walls by ``over``
        lo = [centre + x * sx * (w + over) + y * sy * (d + over) + up * (top - over * rise / d) for sx in (-1, 1)]
        pieces.add([lo[0], lo[1], ridge[1], ridge[0]], [(0, 1, 2, 3)], ROOF, tile)
    for sx in (-1, 1):  # the gables
        apex = centre + x * sx * w + up * (top + rise)
        pieces.add([centre + x * sx * w + y * sy * d + up * top for sy in (-1, 1)] + [apex], [(0, 1, 2)], GABLE,
                   wall)


def _roof_kind(group, rng):
    return group["roof"] if group["roof"] != "mixed" else rng.choice(("flat", "pitched"))


def _lay_out(group, frame, ground, rng, houses, streets, fences):
    """The group's buildings into ``houses``, streets and lamp posts into ``streets``, fences into ``fences``."""
    layout = group["layout"]
    depth_plot, width_bays, depth_bays, setback, terraced, _, along = LAYOUTS[layout]
    plots, rows = _plots(group, rng)
    plots.sort(key=lambda p: frame.point((p[0] + p[1]) / 2, p[2] + p[3] * depth_plot / 2).length)
    plots = plots[:group["count"]]
    if not plots:
        return
    palette = group["colors"] or PALETTES[layout]
    low, high = group["height"]
    for s0, s1, front, into, _ in plots:
        if terraced:
            width = s1 - s0
        else:
            width = min(rng.randint(*width_bays) * BAY, math.floor((s1 - s0 - 4) / BAY) * BAY)
        if width < 2 * BAY:
            continue
        depth = rng.randint(*depth_bays) * BAY
        back = rng.uniform(*setback)
        s = (s0 + s1) / 2 + (0.0 if terraced else rng.uniform(-1, 1) * (s1 - s0 - width - 4) / 2)
        centre = frame.point(s, front + into * (back + depth / 2))
        storeys = max(1, round(rng.uniform(low, high) / STOREY))
        roof = _roof_kind(group, rng)
        _building(houses, frame, ground, centre, (width, depth), storeys * STOREY, roof,
                  along if layout != "suburb" else width >= depth, 0.0 if terraced else EAVES, rng.choice(palette),
                  rng.choice(ROOF_COLOURS[roof]), rng)
        if group["fences"]:
            gate, t = (s0 + s1) / 2, front + into * 0.5
            for a, b in ((s0 + 0.3, gate - 1.5), (gate + 1.5, s1 - 0.3)):
                if b - a > 1.0:
                    lines.fence(fences, [frame.point(a, t), frame.point(b, t)], ground, 2.5, 1.1)
    near = group["distance"]
    far = max(p[2] + max(p[3], 0) * depth_plot for p in plots)
    half = group["length"] / 2
    for number in sorted({p[4] for p in plots}):  # the streets of the plots taken
        t, w = rows[number]
        _strip(streets, frame.point(-half, t), frame.point(half, t), w, ground, 1 if layout == "harbour" and not number
               else 0)
        _lamps(streets, group, ground, frame.point(-half, t), frame.point(half, t), w)
    for s in cross_streets(group):
        _strip(streets, frame.point(s, near), frame.point(s, far), group["street_width"], ground, 0)
        _lamps(streets, group, ground, frame.point(s, near), frame.point(s, far), group["street_width"])
    if layout == "harbour":  # the quay: a slab under the block, its front at the near edge
        centre = frame.point(0.0, (near + far) / 2)
        streets.box((centre.x, centre.y, QUAY / 2 - 1.0), (group["length"], far - near, QUAY + 2.0), frame.heading, 1)


def _strip(pieces, a, b, width, ground, slot):
    """A street ``width`` wide from ``a`` to ``b`` (x, y), draped on the ground in pieces of <= 5 m."""
    direction = (b - a).normalized()
    side = Vector((-direction.y, direction.x, 0.0)) * (width / 2)
    steps = max(1, math.ceil((b - a).length / 5.0))
    corners = []
    for k in range(steps + 1):
        p = a + (b - a) * (k / steps)
        corners += [(q.x, q.y, ground(q.x, q.y) + LIFT) for q in (p - side, p + side)]
    pieces.add(corners, [(2 * k, 2 * k + 1, 2 * k + 3, 2 * k + 2) for k in range(steps)], slot)


def _lamps(pieces, group, ground, a, b, width):
    """Lamp posts every ``lamp_spacing`` m along a street, on alternating sides, arms over the road."""
    spacing = group["lamp_spacing"]
    if not spacing:
        return
    length = (b - a).length
    direction = (b - a) / length
    side = Vector((-direction.y, direction.x, 0.0))
    for k in range(int(length // spacing)):
        sign = 1 if k % 2 else -1
        p = a + direction * (spacing * (k + 0.5)) + side * sign * (width / 2 + 0.4)
        lines.lamp_post(pieces, p, ground, -side * sign, 6.0, slot=2)


def build(scene, spec, heights, rng):
    """The landscape's buildings, streets, lines and wind turbines, standing on ``heights``."""
    if not (spec["buildings"] or spec["lines"] or spec["wind_turbines"]):
        return
    collection = bpy.data.collections.new("built")
    scene.collection.children.link(collection)
    houses, streets, fences = Pieces(), Pieces(), Pieces()
    for group in spec["buildings"]:
        harbour = group["layout"] == "harbour"
        ground = (lambda x, y: float(heights(x, y)) + QUAY) if harbour else (lambda x, y: float(heights(x, y)))
        _lay_out(group, _Block(group), ground, rng, houses, streets, fences)
    houses.object("buildings", [materials.windowed_facade, materials.gable, materials.roof], collection)
    streets.object("streets", [materials.street, materials.paving, materials.metal], collection)
    fences.object("fences", [materials.wood], collection)
    lines.build(spec["lines"], heights, collection)
    turbines.build(spec["wind_turbines"], heights, rng, collection)
