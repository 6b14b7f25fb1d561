"""Flapping wings: one keyed wing beat per wing part, repeated for ever (cyclic.loop).

A bird's wing parts (the library's ``blendgen_flap`` objects: an arm hinged at the shoulder, a hand
hinged at the wrist) turn about their local Y axis, the body's forward axis through the hinge. Part
[share, lag] turns by share x amplitude x sin(2 pi f t + phase - lag): the arms beat by the amplitude
(both up together: the left and right shares have opposite signs), the hands bend half as far again,
lagging the arms. The beat is keyed at KEYS_PER_BEAT points of one period (linear between them) and
repeats unchanged for any sequence length; frequency 0 holds the wings spread level (gliding).
"""

import math

from blendgen.blender import cyclic
from blendgen.blender.drone_models import FLAP_PROPERTY

KEYS_PER_BEAT = 24


def flap(wing, hz, amplitude, fps, phase):
    """Key ``wing`` to beat at ``hz`` with ``amplitude`` deg (the arms' angle from level, up and down),
    the beat starting at ``phase`` rad at frame 1."""
    share, lag = wing[FLAP_PROPERTY]
    wing.rotation_euler.y = 0.0
    if hz == 0 or amplitude == 0:
        return
    frames_per_beat = fps / hz
    angle = share * math.radians(amplitude)
    cyclic.loop(wing, "rotation_euler", 1, [
        (1 + frames_per_beat * k / KEYS_PER_BEAT, angle * math.sin(phase - lag + 2 * math.pi * k / KEYS_PER_BEAT))
        for k in range(KEYS_PER_BEAT + 1)])
