"""Procedural birds, the distractors drone detectors most often mistake drones for: the design keys of a
bird, its presets with real-world sizes and each species' habits (standard library only;
blendgen.blender.drone_models builds the geometry, blendgen.blender.wings flaps the wings).

A bird's ``model`` names a preset; its ``design`` keys override the preset's. Every distinct design
becomes one collection of the generated library (``family.collection_name``), as drones' do.
"""

from __future__ import annotations

from . import family
from .validate import Map, Num, Str, check

DESIGN = Map({
    "kind": Str(choices=["bird"]),
    "wingspan": Num(0.1, 3, doc="m, tip to tip with the wings spread level"),
    "length": Num(0.05, 1.5, doc="m, beak tip to tail tip"),
    "chord": Num(0.01, 0.6, doc="m, the wing's width at the body"),
    "tip": Str(choices=["rounded", "pointed", "slotted"], doc="rounded hand, pointed swept-back hand, or "
               "slotted: five separated primary feathers (a soaring raptor's fingers)"),
    "tail": Str(choices=["square", "forked", "fan"]),
}, what="a bird design mapping")


def _bird(wingspan, length, chord, tip, tail):
    return {"kind": "bird", "wingspan": wingspan, "length": length, "chord": chord, "tip": tip, "tail": tail}


# Complete designs at real sizes (wingspan x length), as documented in docs/recipe.md ("Birds") and
# checked by tests/test_birds.py.
PRESETS = {
    "sparrow": _bird(0.24, 0.15, 0.065, "rounded", "square"),  # house sparrow
    "swallow": _bird(0.33, 0.18, 0.05, "pointed", "forked"),  # barn swallow
    "pigeon": _bird(0.66, 0.32, 0.14, "pointed", "square"),  # rock dove
    "gull": _bird(1.40, 0.60, 0.20, "pointed", "square"),  # herring gull
    "raptor": _bird(1.20, 0.52, 0.30, "slotted", "fan"),  # common buzzard
}
MODELS = list(PRESETS)

# Per model: the wing-beat frequency (Hz) and amplitude (deg, each side's arm from level) in flapping
# flight, and the plumage colour and accent (wing tips, beak, tail band), the defaults of a bird's keys.
HABITS = {
    "sparrow": {"flap_hz": 14.0, "flap_amplitude": 50.0, "color": [0.42, 0.30, 0.20], "accent": [0.12, 0.09, 0.07]},
    "swallow": {"flap_hz": 8.0, "flap_amplitude": 40.0, "color": [0.08, 0.10, 0.22], "accent": [0.55, 0.25, 0.15]},
    "pigeon": {"flap_hz": 6.0, "flap_amplitude": 45.0, "color": [0.48, 0.50, 0.56], "accent": [0.16, 0.16, 0.18]},
    "gull": {"flap_hz": 3.0, "flap_amplitude": 35.0, "color": [0.88, 0.89, 0.90], "accent": [0.04, 0.04, 0.04]},
    "raptor": {"flap_hz": 3.0, "flap_amplitude": 30.0, "color": [0.36, 0.25, 0.16], "accent": [0.16, 0.11, 0.07]},
}


def shape(design):
    """The proportions every part of a bird follows, in metres: body width and height, the shoulders' x
    offset and each wing's arm (inner wing) and hand (outer wing) lengths along it."""
    length = design["length"]
    width = 0.2 * length
    shoulder = 0.3 * width  # inside the body: the wing root is hidden in it
    reach = design["wingspan"] / 2 - shoulder
    return {"width": width, "height": 0.2 * length, "shoulder": shoulder, "arm": 0.45 * reach, "hand": 0.55 * reach}


def resolve_design(model, given, path, ctx):
    """The complete design of a bird of ``model`` with the ``given`` design keys (or None)."""
    given = dict(given or {})
    design = check(DESIGN, {**PRESETS[model], **given}, path, ctx)
    if design["wingspan"] < 0.8 * design["length"]:
        raise ctx.expected(path + ("wingspan",), f"a wingspan of at least 0.8 x the length "
                           f"({0.8 * design['length']:.3f} m; real birds span more than they are long)",
                           design["wingspan"])
    wing = shape(design)
    reach = wing["arm"] + wing["hand"]
    if design["chord"] > reach:
        raise ctx.expected(path + ("chord",), f"a chord of at most the wing's length ({reach:.3f} m from the "
                           "shoulder to the tip)", design["chord"])
    return design


def collection_name(model, design):
    return family.collection_name(model, design, PRESETS)
