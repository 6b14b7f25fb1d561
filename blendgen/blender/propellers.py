"""Spinning propellers: one keyed revolution made endless by a Cycles F-modifier.

Each propeller's Z rotation is keyed over exactly one revolution (linear), and the Cycles modifier
repeats it with offset before and after the keyed range, so the angle grows at the recipe's rpm for any
sequence length: rpm/60/fps turns per frame.
"""

import math

from blendgen.blender.compat import fcurves


def spin(prop, rpm, fps, direction, phase):
    """Key ``prop`` to turn at ``rpm`` (direction +1 = counter-clockwise from above), starting at ``phase`` rad."""
    prop.rotation_mode = "XYZ"
    prop.rotation_euler.z = phase
    if rpm == 0:
        return
    frames_per_turn = fps * 60.0 / rpm
    prop.keyframe_insert("rotation_euler", index=2, frame=1)
    prop.rotation_euler.z = phase + direction * 2 * math.pi
    prop.keyframe_insert("rotation_euler", index=2, frame=1 + frames_per_turn)
    curve = next(c for c in fcurves(prop) if c.data_path == "rotation_euler" and c.array_index == 2)
    for key in curve.keyframe_points:
        key.interpolation = "LINEAR"
    cycles = curve.modifiers.new("CYCLES")
    cycles.mode_before = cycles.mode_after = "REPEAT_OFFSET"
