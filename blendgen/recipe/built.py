"""The built world of a landscape: its recipe keys (blendgen/blender/scenes/built.py, lines.py and
turbines.py build it). Groups of buildings laid out as a town, a suburb or a harbour front with their
streets; lines of things along a polyline on the ground (power lines, pylons, fences, lamp posts); rows
of wind turbines whose rotors turn."""

from __future__ import annotations

from .validate import Bool, Int, List, Map, Num, Str, Vec

LAYOUTS = ["town", "suburb", "harbour"]
ROOFS = ["flat", "pitched", "mixed"]
# per kind of line: (m between its poles or posts, their height in m)
LINE_KINDS = {"power_line": (45.0, 9.0), "pylons": (250.0, 32.0), "fence": (2.5, 1.2), "lamps": (25.0, 6.0)}


def _min_max(out, key, path, ctx):
    low, high = out[key]
    if low > high:
        raise ctx.expected(path + (key,), "[min, max] with min <= max", out[key])


def finish_buildings(out, given, path, ctx):
    _min_max(out, "height", path, ctx)
    return out


def finish_line(out, given, path, ctx):
    points = out["points"]
    for i in range(1, len(points)):
        if points[i] == points[i - 1]:
            raise ctx.expected(path + ("points", i), "a point different from the previous one", points[i])
    spacing, height = LINE_KINDS[out["kind"]]
    out["spacing"] = spacing if out["spacing"] is None else out["spacing"]
    out["height"] = height if out["height"] is None else out["height"]
    return out


def finish_turbines(out, given, path, ctx):
    _min_max(out, "hub_height", path, ctx)
    if out["rotor_diameter"] / 2 + 5 > out["hub_height"][0]:
        raise ctx.expected(path + ("rotor_diameter",), "a diameter whose blades clear the ground by 5 m at the "
                           f"lowest hub_height ({out['hub_height'][0]:g} m)", out["rotor_diameter"])
    return out


# A block of buildings (blendgen/blender/scenes/built.py): plots along streets across the direction `azimuth`.
BUILDINGS = Map({
    "layout": Str(choices=LAYOUTS, default="suburb", doc="town: terraced blocks; suburb: detached houses in "
                  "gardens; harbour: a terraced quay front on a paved quay, streets behind"),
    "count": Int(1, 5000, default=30, doc="buildings"),
    "distance": Num(0, 20000, default=80.0, doc="m from the origin to the block's near edge"),
    "azimuth": Num(0, 360, default=0.0, doc="compass deg of the block's direction (0 = +y)"),
    "length": Num(20, 20000, default=300.0, doc="m across the direction, along the near edge"),
    "depth": Num(20, 20000, default=150.0, doc="m from the near edge outwards"),
    "height": Vec(Num(2, 300), 2, default=[5.0, 9.0], doc="[min, max] m of the walls (roofs on top)"),
    "roof": Str(choices=ROOFS, default="mixed", doc="flat, pitched (gabled) or either at random"),
    "colors": List(Vec(Num(0, 1), 3), min_len=1, max_len=32, what="[r, g, b] colours",
                   doc="facade colours drawn from; default the layout's palette"),
    "street_width": Num(2, 60, default=8.0, doc="m, the streets between the rows of plots"),
    "lamp_spacing": Num(0, 1000, default=30.0, doc="m between lamp posts along the streets; 0: none"),
    "fences": Bool(default=False, doc="a fence along each plot's street front"),
}, finish=finish_buildings, what="a building group mapping (layout:, count:, ...)")

LINE = Map({
    "kind": Str(choices=list(LINE_KINDS), default="power_line", doc="wooden poles with three wires, steel "
                "lattice pylons with four and an earth wire, a post-and-rail fence, or lamp posts"),
    "points": List(Vec(Num(-20000, 20000), 2), min_len=2, max_len=256, what="[x, y] points",
                   default=[[-300.0, 100.0], [300.0, 100.0]],
                   doc="[x, y] m: the polyline it stands along, on the ground (default across +y, 100 m out)"),
    "spacing": Num(1, 2000, doc="m between poles or posts; default the kind's"),
    "height": Num(0.5, 120, doc="m of the poles or posts; default the kind's"),
    "sag": Num(0, 0.2, default=0.03, doc="of the span: how far the wires hang at mid-span (catenaries)"),
}, finish=finish_line, what="a line mapping (kind:, points:, ...)")

WIND_TURBINES = Map({
    "count": Int(1, 500, default=5),
    "distance": Num(0, 20000, default=800.0, doc="m from the origin to the row"),
    "azimuth": Num(0, 360, default=0.0, doc="compass deg of the row's direction (0 = +y)"),
    "length": Num(0, 50000, default=1500.0, doc="m, the row across that direction"),
    "hub_height": Vec(Num(10, 250), 2, default=[80.0, 100.0], doc="[min, max] m"),
    "rotor_diameter": Num(5, 240, default=90.0, doc="m"),
    "rpm": Num(0, 60, default=14.0, doc="rotor turns per minute (0: stopped)"),
    "facing": Num(0, 360, doc="compass deg the rotors face (into the wind); default back along azimuth, "
                  "towards the origin"),
}, finish=finish_turbines, what="a wind turbine row mapping (count:, distance:, ...)")

# the landscape's keys of its built world
KEYS = {
    "buildings": List(BUILDINGS, max_len=64, default=[], what="building groups",
                      doc="towns, suburbs, harbour fronts with their streets"),
    "lines": List(LINE, max_len=256, default=[], what="lines", doc="power lines, pylons, fences, lamp posts"),
    "wind_turbines": List(WIND_TURBINES, max_len=64, default=[], what="wind turbine rows"),
}
