"""The procedural drone family: the design keys of a drone, its presets, seeded random members and the
rotor layout (standard library only; blendgen.blender.drone_models builds the geometry from a design).

A design is a flat mapping of one ``kind``: ``multirotor`` (3, 4, 6 or 8 rotors in an X, + or H frame)
or ``fixed_wing`` (a wing, a tail and one puller or pusher propeller). A drone's ``model`` names a
preset (a complete design with a documented real-world size) or ``random`` (a seeded multirotor);
its ``design`` keys override the preset's or fix the random draw. Every distinct design becomes one
collection of the generated library; drones with equal designs link the same one.
"""

from __future__ import annotations

import hashlib
import json
import math
import random

from .validate import Bool, Int, Map, Num, Spec, Str, Vec, check

ROTOR_COUNTS = (3, 4, 6, 8)

MULTIROTOR = Map({
    "kind": Str(choices=["multirotor"]),
    "rotors": Int(3, 8, doc="3, 4, 6 or 8"),
    "frame": Str(choices=["x", "plus", "h"], doc="x: no rotor straight ahead; plus: one; h: arms sideways "
                 "from a spine (even rotor counts)"),
    "arm_length": Num(0.03, 2, doc="m from the centre to each motor axis (before stretch)"),
    "arm_width": Num(0.002, 0.3, doc="m, the arms' width (their thickness is 0.7 x it)"),
    "stretch": Num(0.5, 2, doc="scales the rotor layout along y (1: regular)"),
    "body": Str(choices=["box", "shell", "open"], doc="box, rounded shell or open frame (two plates on standoffs)"),
    "body_size": Vec(Num(0.01, 1), 3, doc="[x, y, z] m"),
    "prop_diameter": Num(0.02, 1.5, doc="m, rotor disc"),
    "blades": Int(2, 6),
    "guards": Bool(doc="ring guards around the rotors"),
    "landing_gear": Str(choices=["none", "legs", "skids"]),
    "gear_height": Num(0.005, 0.5, doc="m below the body"),
    "gimbal": Bool(doc="an under-slung gimbal camera at the front"),
    "battery": Bool(doc="a battery box on top"),
    "payload": Bool(doc="a payload box underneath"),
    "leds": Bool(doc="navigation LEDs under the motors: red on the left, green on the right"),
}, what="a multirotor design mapping")

FIXED_WING = Map({
    "kind": Str(choices=["fixed_wing"]),
    "wingspan": Num(0.3, 5, doc="m, tip to tip"),
    "length": Num(0.2, 4, doc="m, nose to tail"),
    "chord": Num(0.03, 1, doc="m, wing chord"),
    "prop": Str(choices=["puller", "pusher"], doc="puller: in the nose; pusher: behind the wing, twin tail booms"),
    "prop_diameter": Num(0.03, 1),
    "blades": Int(2, 6),
    "gimbal": Bool(doc="a gimbal camera under the nose"),
    "leds": Bool(doc="wing-tip navigation lights: red on the left, green on the right"),
}, what="a fixed-wing design mapping")

KINDS = {"multirotor": MULTIROTOR, "fixed_wing": FIXED_WING}
# how blendgen.blender.attitude orients each kind with a dynamic attitude (birds: blendgen.recipe.birds;
# aircraft: blendgen.recipe.aircraft)
DYNAMICS = {"multirotor": "thrust", "fixed_wing": "bank", "bird": "bank", "airplane": "bank", "glider": "bank",
            "helicopter": "thrust", "balloon": "upright", "kite": "upright"}


def _multirotor(**keys):
    design = {"kind": "multirotor", "rotors": 4, "frame": "x", "arm_length": 0.2, "stretch": 1.0, "body": "box",
              "body_size": [0.12, 0.12, 0.05], "prop_diameter": 0.2, "blades": 2, "guards": False,
              "landing_gear": "legs", "gear_height": 0.07, "gimbal": False, "battery": False, "payload": False,
              "leds": False}
    design.update(keys)
    design.setdefault("arm_width", max(0.006, 0.07 * design["arm_length"]))  # 7 % of the arm
    return design


# Complete designs; sizes x (right) by y (forward) by z (up) with the rotor discs, as documented in
# docs/recipe.md ("Drone models") and checked by tests/test_family.py.
PRESETS = {
    # the four original models: 21 x 24 x 10 cm, 50 x 50 x 18 cm, 52 x 45 x 7 cm, 56 x 51 x 17 cm
    "micro_quad": _multirotor(arm_length=0.075 * math.sqrt(2), stretch=1.2, body_size=[0.09, 0.11, 0.035],
                              prop_diameter=0.06, gear_height=0.0638),
    "large_quad": _multirotor(arm_length=0.16 * math.sqrt(2), body_size=[0.14, 0.18, 0.06], prop_diameter=0.18,
                              gear_height=0.1154),
    "ardrone": _multirotor(arm_length=0.1585 * math.sqrt(2), stretch=0.1255 / 0.1585, body="shell",
                           body_size=[0.12, 0.216, 0.0666], prop_diameter=0.18, guards=True, landing_gear="none"),
    "hexacopter": _multirotor(rotors=6, arm_length=0.2, body_size=[0.12, 0.12, 0.05], prop_diameter=0.16,
                              gear_height=0.1134),
    # 250 mm motor-to-motor diagonal FPV racer, 5-inch three-blade propellers: 30.4 x 30.4 x 5 cm
    "racer_250": _multirotor(arm_length=0.125, body="open", body_size=[0.045, 0.12, 0.028], prop_diameter=0.127,
                             blades=3, landing_gear="none", battery=True, leds=True),
    # 350 mm diagonal camera quad (Phantom class: 9.4-inch propellers, skids, gimbal): 48.8 x 48.8 x 19.6 cm
    "camera_quad": _multirotor(arm_length=0.175, body="shell", body_size=[0.19, 0.24, 0.09], prop_diameter=0.24,
                               landing_gear="skids", gear_height=0.106, gimbal=True, leds=True),
    # 900 mm diagonal hexacopter (S900 class: 15-inch propellers, skids, gimbal, battery): 128 x 116 x 32.8 cm
    "hexa_900": _multirotor(rotors=6, arm_length=0.45, body_size=[0.24, 0.24, 0.06], prop_diameter=0.38,
                            landing_gear="skids", gear_height=0.22, gimbal=True, battery=True, leds=True),
    # the airframes of real footage (the real development set flies an F450, a Phantom 4 and a Hubsan):
    # F450: 450 mm diagonal open frame, broad arms, 10-inch propellers, tall legs: 57.3 x 57.3 x 22.5 cm
    "f450": _multirotor(arm_length=0.225, arm_width=0.035, body="open", body_size=[0.14, 0.14, 0.05],
                        prop_diameter=0.254, gear_height=0.15),
    # Mavic-class folding quad, arms unfolded: 354 mm diagonal, long narrow shell, gimbal, no gear:
    # 45.5 x 42.9 x 12.2 cm
    "mavic": _multirotor(arm_length=0.18, stretch=0.9, arm_width=0.02, body="shell", body_size=[0.09, 0.21, 0.08],
                         prop_diameter=0.2, landing_gear="none", gimbal=True),
    # Matrice-class industrial quad: 895 mm diagonal, 21-inch propellers, skids, gimbal, payload, battery:
    # 116.7 x 116.7 x 50.2 cm
    "matrice": _multirotor(arm_length=0.4475, arm_width=0.05, body_size=[0.3, 0.36, 0.14], prop_diameter=0.533,
                           landing_gear="skids", gear_height=0.25, gimbal=True, battery=True, payload=True),
    # Hubsan-class toy quad (H107-like): 92 mm diagonal, 55 mm propellers, short legs, LEDs: 12 x 12 x 4.4 cm
    "hubsan_x4": _multirotor(arm_length=0.046, arm_width=0.012, body="shell", body_size=[0.055, 0.075, 0.025],
                             prop_diameter=0.055, gear_height=0.012, leds=True),
    # 1.5 m wingspan pusher survey plane with twin tail booms: 150 x 100 x 27 cm
    "fixed_wing": {"kind": "fixed_wing", "wingspan": 1.5, "length": 1.0, "chord": 0.2, "prop": "pusher",
                   "prop_diameter": 0.2, "blades": 2, "gimbal": True, "leds": True},
}
MODELS = [*PRESETS, "random"]


def rotor_layout(design):
    """[(name, x, y, spin)] of a multirotor's rotors, counter-clockwise from front-left (x frames) or
    the front (+ frames); adjacent rotors counter-rotate (spin +1: counter-clockwise seen from above)."""
    n, radius = design["rotors"], design["arm_length"]
    first = 0.0 if design["frame"] == "plus" else math.pi / n  # from +Y, counter-clockwise
    layout = []
    for k in range(n):
        a = first + 2 * math.pi * k / n
        layout.append((f"prop_{k + 1}", -radius * math.sin(a), radius * math.cos(a) * design["stretch"],
                       1 - 2 * (k % 2)))
    return layout


def _rotor_spacing(design):
    centres = [(x, y) for _, x, y, _ in rotor_layout(design)]
    return min(math.dist(a, b) for i, a in enumerate(centres) for b in centres[i + 1:])


def _check_multirotor(design, path, ctx):
    if design["rotors"] not in ROTOR_COUNTS:
        raise ctx.expected(path + ("rotors",), "3, 4, 6 or 8 rotors", design["rotors"])
    if design["frame"] == "h" and design["rotors"] % 2:
        raise ctx.expected(path + ("frame",), "x or plus for 3 rotors (an H frame pairs its rotors)", "h")
    spacing = _rotor_spacing(design)
    if design["prop_diameter"] >= spacing:
        raise ctx.expected(path + ("prop_diameter",), f"a diameter below the {spacing:.3f} m between "
                           "neighbouring motors (the discs would overlap)", design["prop_diameter"])


def _draw_multirotor(rng, fixed):
    """A random multirotor: every key not in ``fixed`` drawn from ``rng``, in an order that keeps it
    buildable (the propellers fit the drawn layout)."""
    design = {"kind": "multirotor"}

    def draw(key, make):
        design[key] = fixed[key] if key in fixed else make()

    draw("rotors", lambda: rng.choice((4, 4, 4, 6, 6, 8) if fixed.get("frame") == "h" else (3, 4, 4, 4, 6, 6, 8)))
    draw("frame", lambda: rng.choice(("x", "x", "plus", "h") if design["rotors"] % 2 == 0 else ("x", "plus")))
    draw("stretch", lambda: round(rng.uniform(0.85, 1.2), 4))
    # arms long enough for a given propeller diameter
    shortest = fixed.get("prop_diameter", 0.0) * 1.1 / _rotor_spacing({**design, "arm_length": 1.0})
    draw("arm_length", lambda: round(rng.uniform(max(0.07, shortest), max(0.5, 1.5 * shortest)), 4))
    draw("body", lambda: rng.choice(("box", "shell", "open")))
    side = min(design["arm_length"], 0.9)
    draw("body_size", lambda: [round(side * rng.uniform(0.35, 0.6), 4), round(side * rng.uniform(0.5, 0.9), 4),
                               round(side * rng.uniform(0.15, 0.3), 4)])
    spacing = _rotor_spacing({**design, **fixed})
    draw("prop_diameter", lambda: round(min(spacing * rng.uniform(0.6, 0.92), 1.5), 4))
    draw("blades", lambda: rng.choice((2, 2, 3, 3, 4)))
    draw("guards", lambda: rng.random() < 0.2)
    draw("landing_gear", lambda: rng.choice(("none", "legs", "skids")))
    draw("gear_height", lambda: round(min(side * rng.uniform(0.15, 0.4), 0.5), 4))
    for key, chance in (("gimbal", 0.5), ("battery", 0.5), ("payload", 0.25), ("leds", 0.6)):
        draw(key, lambda: rng.random() < chance)
    draw("arm_width", lambda: round(max(0.006, design["arm_length"] * rng.uniform(0.05, 0.16)), 4))
    return design


class DesignKeys(Spec):
    """The ``design`` mapping as written; its keys are checked against the kind of the model when the
    recipe resolves it (``resolve_design``; birds: ``birds.resolve_design``)."""

    def __init__(self, *, example="rotors:, arm_length:, ...", section="Drone models", **kw):
        super().__init__(**kw)
        self.example, self.section = example, section

    def expected(self):
        return f"a design mapping ({self.example}; see docs/recipe.md, \"{self.section}\")"

    def check(self, value, path, ctx):
        if not isinstance(value, dict):
            raise ctx.expected(path, self.expected(), value)
        return dict(value)


def preset_design(model, given, presets, kinds, path, ctx):
    """The checked design of preset ``model`` ({model: design} ``presets``) with the ``given`` keys
    overriding its own: the kind stays the preset's, and a key of another of the ``kinds`` ({kind: spec})
    is named as such (drones; aircraft: blendgen.recipe.aircraft)."""
    preset = presets[model]
    kind = given.get("kind", preset["kind"])
    if kind != preset["kind"]:
        raise ctx.expected(path + ("kind",), f"{preset['kind']!r} (the kind of model {model})", kind)
    spec = kinds[kind]
    for key in given:
        owner = next((name for name, other in kinds.items() if key in other.fields), None)
        if key not in spec.fields and owner:
            raise ctx.fail(path + (key,), f"unknown key {key!r} for a {kind} design (model {model}; it "
                           f"belongs to {owner} designs)")
    return check(spec, {**preset, **given}, path, ctx)


def resolve_design(model, given, seed_name, path, ctx):
    """The complete design of a drone of ``model`` with the ``given`` design keys (a checked mapping,
    or None); ``random`` draws the keys not given from ``random.Random(seed_name)``."""
    given = dict(given or {})
    if model == "random":
        kind = given.get("kind", "multirotor")
        if kind != "multirotor":
            raise ctx.expected(path + ("kind",), "multirotor (model random draws multirotors)", kind)
        fixed = check(MULTIROTOR, given, path, ctx)
        fixed = {k: v for k, v in fixed.items() if k in given}
        design = check(MULTIROTOR, _draw_multirotor(random.Random(seed_name), fixed), path, ctx)
    else:
        design = preset_design(model, given, PRESETS, KINDS, path, ctx)
    if design["kind"] == "multirotor":
        _check_multirotor(design, path, ctx)
    return design


def collection_name(model, design, presets=PRESETS):
    """The library collection of a design: the preset's name when it is the preset unchanged, else the
    model name and a digest of the design (equal designs share a collection)."""
    if presets.get(model) == design:
        return model
    digest = hashlib.sha1(json.dumps(design, sort_keys=True).encode()).hexdigest()[:8]
    return f"{model}_{digest}"
