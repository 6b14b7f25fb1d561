"""Flight attitude from dynamics (numpy only): per-frame world-from-body rotations of a flyer from its
positions at the frames, as Blender evaluates its path.

Derivatives are finite differences at the frame rate: central inside the sequence, second-order
one-sided at its ends (so a path with constant acceleration gives it exactly at every frame).

- ``thrust`` (multirotors): body +Z along the thrust a - g, tilted at most ``max_tilt`` from the
  vertical; the nose (+Y) lies in the vertical plane of the heading (along the path's horizontal
  direction, or the yaw), so the nose's horizontal direction is the heading (the yaw of a yaw-pitch-roll
  attitude). A horizontal acceleration a tilts the body by atan(a / g) into it.
- ``bank`` (fixed-wing, and any flyer that turns by banking): nose along the velocity, body +Z along the
  lift, the part of a - g perpendicular to the velocity, banked at most ``max_tilt`` from wings-level:
  a level turn at speed v and turn rate w banks by atan(v w / g).

- ``upright`` (balloons, kites): as ``thrust`` with no tilt at all: +Z up, the nose along the heading.

A jitter (deg) adds a seeded smooth wobble of pitch, roll and yaw in the body frame.
"""

import math
import random

import numpy as np

from blendgen.recipe.encounters import smooth_noise

GRAVITY = 9.81  # m/s^2, along world -Z
UP = np.array([0.0, 0.0, 1.0])


def derivatives(positions, fps):
    """(velocities, accelerations), (N,3) each, of the (N,3) frame positions."""
    p = np.asarray(positions, dtype=float)
    h = 1.0 / fps
    if len(p) == 2:
        return np.repeat((p[1:] - p[:1]) / h, 2, axis=0), np.zeros_like(p)
    velocity = np.gradient(p, h, axis=0, edge_order=2)
    acceleration = np.empty_like(p)
    acceleration[1:-1] = (p[2:] - 2 * p[1:-1] + p[:-2]) / h**2
    if len(p) >= 4:
        acceleration[0] = (2 * p[0] - 5 * p[1] + 4 * p[2] - p[3]) / h**2
        acceleration[-1] = (2 * p[-1] - 5 * p[-2] + 4 * p[-3] - p[-4]) / h**2
    else:
        acceleration[0] = acceleration[-1] = acceleration[1]
    return velocity, acceleration


def _unit(v):
    return v / np.linalg.norm(v)


def _limit(direction, reference, max_angle):
    """Unit ``direction`` turned towards the unit ``reference``, at most ``max_angle`` rad from it."""
    if np.arccos(np.clip(direction @ reference, -1.0, 1.0)) <= max_angle:
        return direction
    aside = direction - (direction @ reference) * reference
    return math.cos(max_angle) * reference + math.sin(max_angle) * _unit(aside)


def _frame(forward, up):
    """The rotation with columns right, forward, up (up a unit vector, forward perpendicular to it)."""
    return np.column_stack([np.cross(forward, up), forward, up])


def path_headings(tangents):
    """Unit horizontal headings along the path's direction; a vertical stretch keeps the last one."""
    flat = [np.array([t[0], t[1], 0.0]) for t in tangents]
    heading = next((_unit(f) for f in flat if np.linalg.norm(f) > 1e-6), np.array([0.0, 1.0, 0.0]))
    out = []
    for f in flat:
        if np.linalg.norm(f) > 1e-6:
            heading = _unit(f)
        out.append(heading)
    return out


def yaw_headings(yaw):
    """Unit headings of per-frame yaws (deg about world Z; 0 = +Y, counter-clockwise)."""
    return [np.array([-math.sin(math.radians(a)), math.cos(math.radians(a)), 0.0]) for a in yaw]


def thrust_rotations(accelerations, headings, max_tilt):
    """(N,3,3) rotations of a multirotor: +Z along a - g (at most ``max_tilt`` rad from up), nose along the
    unit horizontal heading."""
    out = []
    for a, heading in zip(accelerations, headings):
        thrust = np.asarray(a) + GRAVITY * UP
        up = _limit(_unit(thrust), UP, max_tilt) if np.linalg.norm(thrust) > 1e-9 else UP
        out.append(_frame(_unit(np.cross(up, np.cross(heading, UP))), up))  # nose in the heading's vertical plane
    return np.array(out)


def bank_rotations(velocities, accelerations, tangents, max_bank):
    """(N,3,3) rotations of a banking flyer: nose along the velocity (the path's direction where it stands
    still), +Z along the lift, at most ``max_bank`` rad from wings-level."""
    out = []
    for v, a, tangent in zip(velocities, accelerations, tangents):
        forward = _unit(np.asarray(v)) if np.linalg.norm(v) > 1e-6 else _unit(np.asarray(tangent, dtype=float))
        up = UP if abs(UP @ forward) < 1 - 1e-9 else out[-1][:, 2] if out else np.array([0.0, 1.0, 0.0])
        level = _unit(up - (up @ forward) * forward)  # wings level (straight up or down: as before)
        lift = np.asarray(a) + GRAVITY * UP
        lift = lift - (lift @ forward) * forward
        up = _limit(_unit(lift), level, max_bank) if np.linalg.norm(lift) > 1e-9 else level
        out.append(_frame(forward, up))
    return np.array(out)


def _euler(pitch, roll, yaw):
    """Rotation about body Z (yaw) of one about Y (roll) of one about X (pitch), angles in rad."""
    cx, sx, cy, sy, cz, sz = (f(a) for a in (pitch, roll, yaw) for f in (math.cos, math.sin))
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def rotations(dynamics, positions, tangents, yaw, fps, max_tilt, jitter, seed):
    """(N,3,3) world-from-body rotations of a flyer at its N frames.

    ``positions``, ``tangents``: per frame, its position and the path's direction there; ``yaw``:
    per-frame degrees, or None (along the path; a banking flyer always points along its velocity);
    ``max_tilt``, ``jitter``: deg; ``seed``: the jitter's random seed."""
    velocity, acceleration = derivatives(positions, fps)
    if dynamics == "upright":
        dynamics, max_tilt = "thrust", 0.0
    if dynamics == "thrust":
        headings = yaw_headings(yaw) if yaw is not None else path_headings(tangents)
        out = thrust_rotations(acceleration, headings, math.radians(max_tilt))
    else:
        out = bank_rotations(velocity, acceleration, tangents, math.radians(max_tilt))
    if jitter:
        wobble = smooth_noise(random.Random(seed), math.radians(jitter))
        out = np.array([r @ _euler(*wobble(k / fps)) for k, r in enumerate(out)])
    return out
