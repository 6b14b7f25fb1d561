"""Procedural aircraft, the distractors beside birds that drone detectors meet in the sky: airplanes
(an airliner at altitude, a light aircraft), helicopters, gliders, hot-air balloons and kites. Their
design keys, presets at real-world sizes and each model's habits (standard library only;
blendgen.blender.drone_models builds the geometry, blendgen.blender.propellers spins the rotors).

An aircraft's ``model`` names a preset; its ``design`` keys override the preset's. A design's ``kind``
is the aircraft's object class (blendgen/export/classes.py): airplane, helicopter, glider, balloon or
kite. Every distinct design becomes one collection of the generated library (``family.collection_name``),
as drones' and birds' do.
"""

from __future__ import annotations

from . import family
from .validate import Int, Map, Num, Str

AIRPLANE = Map({
    "kind": Str(choices=["airplane"]),
    "wingspan": Num(2, 90, doc="m, tip to tip"),
    "length": Num(2, 90, doc="m, nose to tail"),
    "chord": Num(0.2, 15, doc="m, the wing's chord at the fuselage"),
    "engines": Str(choices=["jets", "propeller"], doc="jets: two turbofans under a swept low wing; propeller: "
                   "one in the nose, a straight high wing"),
    "prop_diameter": Num(0.3, 5, doc="m, the nose propeller's disc (engines: propeller)"),
    "blades": Int(2, 6, doc="of the nose propeller"),
}, what="an airplane design mapping")

HELICOPTER = Map({
    "kind": Str(choices=["helicopter"]),
    "rotor_diameter": Num(2, 25, doc="m, the main rotor's disc"),
    "length": Num(2, 30, doc="m, fuselage nose to tail fin"),
    "blades": Int(2, 8, doc="of the main rotor"),
    "tail_rotor_diameter": Num(0.2, 5, doc="m"),
    "tail_blades": Int(2, 8),
    "tail_ratio": Num(1, 10, doc="tail rotor turns per main rotor turn"),
}, what="a helicopter design mapping")

GLIDER = Map({
    "kind": Str(choices=["glider"]),
    "wingspan": Num(5, 40, doc="m, tip to tip"),
    "length": Num(2, 15, doc="m, nose to tail"),
    "chord": Num(0.2, 3, doc="m, the wing's chord at the fuselage"),
}, what="a glider design mapping")

BALLOON = Map({
    "kind": Str(choices=["balloon"]),
    "diameter": Num(3, 40, doc="m, the envelope at its widest"),
    "height": Num(4, 60, doc="m, envelope crown to basket floor; at least 1.3 x the diameter"),
    "gores": Int(4, 48, doc="vertical panels of the envelope, alternately colour and accent (an even count)"),
}, what="a balloon design mapping")

KITE = Map({
    "kind": Str(choices=["kite"]),
    "span": Num(0.2, 5, doc="m, the spar across the sail"),
    "height": Num(0.2, 5, doc="m, the spine from nose to tail"),
}, what="a kite design mapping")

KINDS = {"airplane": AIRPLANE, "helicopter": HELICOPTER, "glider": GLIDER, "balloon": BALLOON, "kite": KITE}


def _airplane(wingspan, length, chord, engines, prop_diameter, blades):
    return {"kind": "airplane", "wingspan": wingspan, "length": length, "chord": chord, "engines": engines,
            "prop_diameter": prop_diameter, "blades": blades}


# Complete designs at real sizes, as documented in docs/recipe.md ("Aircraft") and checked by
# tests/test_aircraft.py.
PRESETS = {
    "airliner": _airplane(35.8, 37.6, 6.0, "jets", 1.0, 2),  # Airbus A320
    "light_aircraft": _airplane(11.0, 8.28, 1.5, "propeller", 1.9, 2),  # Cessna 172
    "helicopter": {"kind": "helicopter", "rotor_diameter": 10.16, "length": 9.5, "blades": 2,  # Bell 206
                   "tail_rotor_diameter": 1.65, "tail_blades": 2, "tail_ratio": 6.5},
    "glider": {"kind": "glider", "wingspan": 17.0, "length": 8.35, "chord": 1.0},  # Schleicher ASK 21
    "balloon": {"kind": "balloon", "diameter": 17.0, "height": 24.0, "gores": 16},  # a 2,500 m3 envelope
    "kite": {"kind": "kite", "span": 0.8, "height": 1.0},  # a diamond kite
}
MODELS = list(PRESETS)

# Per model: the colour and accent of its paint and the rotor or propeller speed (rpm; 0: none turns),
# the defaults of an aircraft's keys.
HABITS = {
    "airliner": {"color": [0.92, 0.93, 0.95], "accent": [0.05, 0.15, 0.45], "rpm": 0.0},
    "light_aircraft": {"color": [0.95, 0.95, 0.93], "accent": [0.6, 0.05, 0.05], "rpm": 2400.0},
    "helicopter": {"color": [0.55, 0.05, 0.05], "accent": [0.08, 0.08, 0.09], "rpm": 394.0},
    "glider": {"color": [0.97, 0.97, 0.97], "accent": [0.85, 0.1, 0.05], "rpm": 0.0},
    "balloon": {"color": [0.85, 0.15, 0.1], "accent": [0.95, 0.8, 0.1], "rpm": 0.0},
    "kite": {"color": [0.1, 0.35, 0.85], "accent": [0.9, 0.9, 0.1], "rpm": 0.0},
}


def has_rotors(design):
    """Whether the design has propellers or rotors that turn at the aircraft's rpm."""
    return design["kind"] == "helicopter" or design.get("engines") == "propeller"


def helicopter_shape(design):
    """A helicopter's proportions along y (body +Y forward, origin at the fuselage's centre), metres: the
    main rotor mast, the tail rotor's axis, and the tail boom's end."""
    length = design["length"]
    return {"mast": 0.2 * length, "tail": -0.44 * length, "end": -0.5 * length}


def balloon_shape(design):
    """A balloon's proportions along z (origin at the middle of its height), metres."""
    d, h = design["diameter"], design["height"]
    basket = 0.075 * d
    mouth = -h / 2 + basket + 0.12 * d  # the cables' top: the envelope's mouth
    return {"basket": basket, "mouth": mouth, "radius": d / 2, "crown": h / 2}


def resolve_design(model, given, path, ctx):
    """The complete design of an aircraft of ``model`` with the ``given`` design keys (or None)."""
    design = family.preset_design(model, dict(given or {}), PRESETS, KINDS, path, ctx)
    kind = design["kind"]
    if kind == "helicopter":
        shape = helicopter_shape(design)
        reach = shape["mast"] - shape["tail"]
        if design["rotor_diameter"] / 2 + design["tail_rotor_diameter"] / 2 > reach:
            raise ctx.expected(path + ("rotor_diameter",), f"a main rotor that clears the tail rotor: radii of at "
                               f"most {reach:.3f} m together (0.64 x the length)", design["rotor_diameter"])
    elif kind == "balloon":
        if design["height"] < 1.3 * design["diameter"]:
            raise ctx.expected(path + ("height",), f"a height of at least 1.3 x the diameter "
                               f"({1.3 * design['diameter']:.3f} m: envelope, cables and basket)", design["height"])
        if design["gores"] % 2:
            raise ctx.expected(path + ("gores",), "an even count (the panels alternate colour and accent)",
                               design["gores"])
    elif kind in ("airplane", "glider") and design["chord"] > design["length"] / 2:
        raise ctx.expected(path + ("chord",), f"a chord of at most half the length ({design['length'] / 2:.3f} m)",
                           design["chord"])
    return design


def collection_name(model, design):
    return family.collection_name(model, design, PRESETS)
