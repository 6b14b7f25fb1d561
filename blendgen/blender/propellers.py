"""Spinning propellers: one keyed revolution about the propeller's own axis, made endless (cyclic.loop).

A propeller spins about its local Z (the library puts its origin on that axis): its Euler order is
ZYX, so the keyed Z angle turns it about its own axis whatever fixed tilt X and Y give it (a
fixed-wing's propeller faces forward). It turns rpm/60/fps turns per frame for any sequence length.
"""

import math

from blendgen.blender import cyclic


def spin(prop, rpm, fps, direction, phase):
    """Key ``prop`` to turn at ``rpm`` (direction +1 = counter-clockwise seen from the tip of its local Z
    axis), starting at ``phase`` rad."""
    prop.rotation_mode = "ZYX"  # keeps its orientation, so a user library's propeller keeps its tilt
    prop.rotation_euler.z = phase
    if rpm == 0:
        return
    frames_per_turn = fps * 60.0 / rpm
    cyclic.loop(prop, "rotation_euler", 2, [(1, phase), (1 + frames_per_turn, phase + direction * 2 * math.pi)])
