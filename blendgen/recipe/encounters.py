"""Encounters and recorded (CSV) flights, resolved into plain polyline flights before Blender starts.

An encounter is written relative to the observer: its position and viewing direction at frame 1, and
its own flight when it flies. Each kind gives the target's world position as a function of time; it is
sampled ``SUBSTEPS`` times per frame interval into a polyline (``smooth: false``) and the arc length
travelled at every frame becomes the flight's ``profile``, so the positions at frames are exact and the
Follow Path keyframing realises any speed profile. A recorded CSV flight (``time,x,y,z[,yaw]``) is the
same with linear interpolation of its rows. Only the standard library is used.
"""

from __future__ import annotations

import csv
import math
import random
from bisect import bisect_right

from .errors import RecipeError
from .validate import Bool, Map, Num, Str, Variants
from .yamlio import read_text

SUBSTEPS = 4  # path samples per frame interval: smooth sub-frame motion (motion blur) on curved paths
MAX_WAYPOINTS = 1000  # of a random flight: bounds its speed x duration to MAX_WAYPOINTS x extent

# --- small 3-vector helpers (tuples) -------------------------------------------------------------


def _add(*vs):
    return tuple(sum(c) for c in zip(*vs))


def _sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def _mul(v, k):
    return tuple(x * k for x in v)


def _dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def _norm(v):
    return math.sqrt(_dot(v, v))


def _unit(v):
    n = _norm(v)
    return _mul(v, 1.0 / n) if n > 1e-12 else None


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


UP = (0.0, 0.0, 1.0)

# --- the encounter block -------------------------------------------------------------------------


def _kind(name, fields, speeds=("speed",), doc=""):
    """One encounter kind: where it starts relative to the observer, exactly one of ``speeds``, and
    its own ``fields``."""
    speed_fields = {
        "speed": Num(0, 1000, lo_open=True, doc="m/s, absolute (world)"),
        "closing_speed": Num(-1000, 1000, doc="m/s at which the distance to the observer shrinks (relative)"),
        "relative_speed": Num(-1000, 1000, doc="m/s relative to the observer, along the flight direction"),
    }
    return Map({
        "kind": Str(choices=[name]),
        "distance": Num(0, lo_open=True, default=8.0, doc="m along the viewing direction at frame 1"),
        "lateral": Num(default=0.0, doc="m to the observer's right (negative: left)"),
        "height": Num(default=0.0, doc="m above the observer (world z)"),
        **{k: speed_fields[k] for k in speeds}, **fields,
    }, exclusive=[(a, b) for i, a in enumerate(speeds) for b in speeds[i + 1:]],
        one_of=[speeds] if speeds else [], what=f"a {name} encounter mapping", doc=doc)


APPROACH = ("speed", "closing_speed")
ENCOUNTER = Variants("kind", {
    "head_on": _kind("head_on", {}, APPROACH, "flies straight at the observer"),
    "tail_chase": _kind("tail_chase", {}, APPROACH, "flies away ahead of the observer along the line of sight"),
    "altitude_change": _kind("altitude_change", {
        "climb": Num(required=True, doc="m of altitude gained over the sequence (negative: descends)"),
    }, APPROACH, "a head-on approach while climbing or descending"),
    "crossing": _kind("crossing", {
        "direction": Str(choices=["right", "left"], default="right", doc="as seen by the observer"),
        "returns": Bool(default=False, doc="turns back at half time and flies back in"),
    }, ("speed", "relative_speed"), "crosses the view sideways"),
    "orbit": _kind("orbit", {
        "radius": Num(0, lo_open=True, default=1.0, doc="m"),
        "clockwise": Bool(default=False, doc="seen from above"),
    }, doc="circles a centre `distance` ahead, from its point nearest the observer"),
    "hover": _kind("hover", {
        "jitter": Num(0, lo_open=True, default=0.05, doc="m, amplitude of the seeded smooth jitter"),
    }, (), "holds a position, facing the observer"),
    "random": _kind("random", {
        "extent": Num(0, lo_open=True, default=1.5, doc="m, half-size of the box the path stays in"),
    }, doc="a seeded smooth random path around a centre `distance` ahead"),
}, fallback=None, what="an encounter mapping (kind: head_on, tail_chase, ...)")

# --- where the observer is -----------------------------------------------------------------------


def _length(points):
    return sum(_norm(_sub(b, a)) for a, b in zip(points, points[1:]))


def _along(points, s):
    """(point, unit direction) at arc length ``s`` along a polyline, clamped to its ends."""
    for i in range(len(points) - 1):
        a, b = points[i], points[i + 1]
        seg = _norm(_sub(b, a))
        if s <= seg or i == len(points) - 2:
            k = min(max(s / seg, 0.0), 1.0)
            return _add(a, _mul(_sub(b, a), k)), _mul(_sub(b, a), 1.0 / seg)
        s -= seg


def _interp(values, x):
    """Linear interpolation of ``values`` (at 0, 1, 2, ...) at ``x``, clamped."""
    i = min(max(int(math.floor(x)), 0), len(values) - 2)
    return values[i] + (values[i + 1] - values[i]) * (x - i)


def _euler_xyz(v, angles):
    """``v`` rotated by Blender Euler XYZ angles (degrees): X first, then Y, then Z."""
    for axis, deg in enumerate(angles):
        c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
        x, y, z = v
        v = [(x, c * y - s * z, s * y + c * z), (c * x + s * z, y, -s * x + c * z),
             (c * x - s * y, s * x + c * y, z)][axis]
    return v


def _heading(yaw_deg):
    """Unit nose direction of a flyer at ``yaw`` (deg about world z; 0 = +y, counter-clockwise)."""
    return (-math.sin(math.radians(yaw_deg)), math.cos(math.radians(yaw_deg)), 0.0)


class Observer:
    """The left camera's world position over time and its viewing axes at frame 1.

    A flying observer moves along the polyline through its flight's points: exact for polylines and
    straight paths, an approximation of a smooth curve through three or more points."""

    def __init__(self, camera, fps, frames):
        self.fps, self.frames, self.duration = fps, frames, (frames - 1) / fps
        self.flight, self.position = camera["flight"], camera["position"]
        self.origin = self.at(0.0)
        if camera["look_at"] is not None:
            forward = _unit(_sub(camera["look_at"], self.origin))
        elif camera["rotation"] is not None:
            forward = _euler_xyz((0.0, 0.0, -1.0), camera["rotation"])
        elif self.flight["yaw"] is not None:
            forward = _heading(self.flight["yaw"][0])
        else:
            forward = _along(self.flight["points"], self._distance(0.0))[1]
        self.forward = forward
        self.right = _unit(_cross(forward, UP)) if forward else None

    def _distance(self, t):
        f = self.flight
        if f["profile"] is not None:
            return _interp(f["profile"], t * self.fps)
        length = _length(f["points"])
        if f["speed"] is not None:
            return (f["start"] + f["speed"] * t / length) * length
        x = t / self.duration
        eased = x if f["easing"] == "linear" else x * x * (3.0 - 2.0 * x)  # two Bezier keys, flat handles
        return (f["start"] + (f["end"] - f["start"]) * eased) * length

    def at(self, t):
        if self.flight is None:
            return tuple(self.position)
        return _along(self.flight["points"], self._distance(t))[0]


# --- the target's world position over time, per kind ----------------------------------------------


def _straight(obs, start, direction, speed, relative, fold=False):
    """Flight along ``direction`` from ``start`` at the absolute ``speed``, or else at ``relative`` m/s
    relative to the observer along ``direction`` (the observer's own motion along it is added).
    ``fold``: out for half the sequence, back for the other half."""
    def position(t):
        tau = min(t, obs.duration - t) if fold else t
        if speed is not None:
            return _add(start, _mul(direction, speed * tau))
        return _add(start, _mul(direction, relative * tau + _dot(_sub(obs.at(t), obs.origin), direction)))
    return position


def smooth_noise(rng, amplitude):
    """A seeded smooth 3-D wobble of at most ``amplitude`` per axis: three sinusoids (0.3..1.5 Hz) per axis;
    a hover's position (m) and a flyer's attitude jitter (deg, blendgen.blender.attitude)."""
    waves = [[(rng.uniform(0.3, 1.5), rng.uniform(0.0, 2.0 * math.pi)) for _ in range(3)] for _ in range(3)]
    return lambda t: tuple(amplitude / 3.0 * sum(math.sin(2.0 * math.pi * f * t + p) for f, p in axis)
                           for axis in waves)


def _catmull_rom(points, per_segment=16):
    """A smooth polyline through ``points`` (uniform Catmull-Rom, ends repeated)."""
    padded = [points[0], *points, points[-1]]
    out = []
    for i in range(1, len(padded) - 2):
        p0, p1, p2, p3 = padded[i - 1:i + 3]
        for j in range(per_segment):
            u = j / per_segment
            out.append(tuple(0.5 * (2 * b + (c - a) * u + (2 * a - 5 * b + 4 * c - d) * u * u
                                    + (3 * b - a - 3 * c + d) * u ** 3) for a, b, c, d in zip(p0, p1, p2, p3)))
    return out + [points[-1]]


def _target(enc, obs, rng, path, ctx):
    """(position(t), yaw per frame or None) of an encounter."""
    kind = enc["kind"]
    anchor = _add(obs.origin, _mul(obs.forward, enc["distance"]), _mul(obs.right, enc["lateral"]),
                  (0.0, 0.0, enc["height"]))
    sight = _unit(_sub(anchor, obs.origin))  # from the observer to the target at frame 1
    if kind in ("head_on", "tail_chase", "altitude_change"):
        away = 1.0 if kind == "tail_chase" else -1.0  # a tail chase closes by flying slower than the observer
        closing = enc["closing_speed"]
        line = _straight(obs, anchor, _mul(sight, away), enc["speed"], None if closing is None else -away * closing)
        climb = enc.get("climb", 0.0) / obs.duration

        def position(t):
            return _add(line(t), (0.0, 0.0, climb * t))

        for k in range(obs.frames):
            t = k / obs.fps
            if _dot(_sub(position(t), obs.at(t)), sight) <= 0.0:
                raise ctx.fail(path, f"expected the target to stay ahead of the observer, but it is level "
                               f"with or behind it at {t:.2f} s (frame {k + 1})")
        return position, None
    if kind == "crossing":
        direction = _mul(obs.right, 1.0 if enc["direction"] == "right" else -1.0)
        return _straight(obs, anchor, direction, enc["speed"], enc["relative_speed"], fold=enc["returns"]), None
    if kind == "orbit":
        centre, radius = anchor, enc["radius"]
        nearest = _unit(_sub((obs.origin[0], obs.origin[1], 0.0), (centre[0], centre[1], 0.0)))
        if nearest is None:
            raise ctx.fail(path + ("distance",), "expected an orbit centre not straight above or below the observer")
        a0 = math.atan2(nearest[1], nearest[0])
        omega = enc["speed"] / radius * (-1.0 if enc["clockwise"] else 1.0)
        return (lambda t: (centre[0] + radius * math.cos(a0 + omega * t),
                           centre[1] + radius * math.sin(a0 + omega * t), centre[2])), None
    if kind == "hover":
        wobble = smooth_noise(rng, enc["jitter"])
        facing = _sub(obs.origin, anchor)  # nose towards the observer
        yaw = math.degrees(math.atan2(-facing[0], facing[1]))
        return (lambda t: _add(anchor, wobble(t))), [yaw] * obs.frames
    # random: seeded waypoints in a box around the anchor until the straight legs between them are longer
    # than the flight; the smooth curve through them is longer still (it passes through every waypoint)
    needed = enc["speed"] * obs.duration
    if needed > MAX_WAYPOINTS * enc["extent"]:
        raise ctx.fail(path + ("speed",), f"expected speed x duration ({needed:.4g} m) at most {MAX_WAYPOINTS} x "
                       f"extent ({MAX_WAYPOINTS * enc['extent']:.4g} m): a path that long winds through the box "
                       "more than a random flight should")
    waypoints, legs = [tuple(c + rng.uniform(-enc["extent"], enc["extent"]) for c in anchor)], 0.0
    for _ in range(20 * MAX_WAYPOINTS):  # legs average ~1.3 extent: ~MAX_WAYPOINTS / 1.3 at the most
        if legs > needed:
            break
        waypoints.append(tuple(c + rng.uniform(-enc["extent"], enc["extent"]) for c in anchor))
        legs += _norm(_sub(waypoints[-1], waypoints[-2]))
    curve = _catmull_rom(waypoints)
    return (lambda t: _along(curve, enc["speed"] * t)[0]), None


# --- recorded flights ----------------------------------------------------------------------------

CSV_MAX_BYTES = 64 << 20  # a recorded flight: 64 MB of rows

CSV_COLUMNS = ["time", "x", "y", "z", "yaw"]


def _read_csv(file, duration, note):
    """(position(t), yaw(t) or None) of a recorded flight, linear between rows; t = 0 at the first row."""
    def fail(line, message):
        return RecipeError(message, file=file, line=line, note=note)

    try:
        rows = [(n, row) for n, row in enumerate(csv.reader(read_text(file, CSV_MAX_BYTES).splitlines()), 1)
                if "".join(row).strip() and not row[0].lstrip().startswith("#")]  # blank and comment lines
    except csv.Error as e:
        raise fail(None, f"expected CSV rows of numbers, got unreadable CSV ({e})") from None
    header = [c.strip().lower() for c in rows[0][1]] if rows else []
    if header not in (CSV_COLUMNS[:4], CSV_COLUMNS):
        raise fail(rows[0][0] if rows else None, f"expected the header row time,x,y,z or time,x,y,z,yaw, got "
                   f"{','.join(header)!r}")
    table = []
    for n, row in rows[1:]:
        try:
            values = [float(v) for v in row]
        except ValueError:
            values = []
        if len(values) != len(header) or not all(map(math.isfinite, values)):
            raise fail(n, f"expected {len(header)} numbers ({','.join(header)}), got {','.join(row)!r}")
        if table and values[0] <= table[-1][0]:
            raise fail(n, f"expected a time after {table[-1][0]:g} s, got {values[0]:g}")
        table.append(values)
    if len(table) < 2:
        raise fail(None, f"expected at least 2 rows of {','.join(header)}, got {len(table)}")
    times = [r[0] - table[0][0] for r in table]
    if times[-1] < duration - 1e-9:
        raise fail(None, f"expected rows covering the sequence's {duration:g} s, got {times[-1]:g} s")
    yaws = [table[0][4]] if len(header) == 5 else None
    for r in table[1:] if yaws else ():  # unwrap, so that 359 -> 1 deg turns by 2 deg
        yaws.append(yaws[-1] + (r[4] - yaws[-1] + 180.0) % 360.0 - 180.0)

    def sample(column_values, t):
        i = max(min(bisect_right(times, t) - 1, len(times) - 2), 0)
        k = (t - times[i]) / (times[i + 1] - times[i])
        return column_values[i] + (column_values[i + 1] - column_values[i]) * k

    columns = list(zip(*table))

    def position(t):
        return tuple(sample(columns[c], t) for c in (1, 2, 3))

    return position, (None if yaws is None else (lambda t: sample(yaws, t)))


# --- resolution ----------------------------------------------------------------------------------


def _polyline_flight(position, fps, frames, offset):
    """Sample ``position(t)`` SUBSTEPS times per frame interval into a polyline (points, offset applied,
    consecutive repeats dropped) and the arc length travelled at every frame; None if it never moves."""
    samples = [tuple(round(c + o, 9) for c, o in zip(position(j / SUBSTEPS / fps), offset))
               for j in range((frames - 1) * SUBSTEPS + 1)]
    points, travelled, profile = [samples[0]], 0.0, [0.0]
    for j, point in enumerate(samples[1:], 1):
        if point != points[-1]:
            travelled += _norm(_sub(point, points[-1]))
            points.append(point)
        if j % SUBSTEPS == 0:
            profile.append(round(travelled, 9))
    return ([list(p) for p in points], profile) if len(points) > 1 else (None, None)


def _resolve(flight, path, recipe, observer, ctx):
    fps, frames = recipe["fps"], recipe["frames"]
    offset = flight.pop("offset")
    yaw = None
    fixed = flight["yaw"]
    if flight["csv"] is not None:
        position, yaw_at = _read_csv(flight["csv"], (frames - 1) / fps, ctx.referenced(path + ("csv",)))
        yaw = None if yaw_at is None else [round(yaw_at((k - 1) / fps), 9) for k in range(1, frames + 1)]
        where = path + ("csv",)
    else:
        seed_name = recipe[path[0]][path[1]]["name"]
        rng = random.Random(f"{recipe['seed']}/{seed_name}")  # per drone or bird, independent of the others
        if observer.right is None:
            raise ctx.fail(("camera",), "expected a camera not looking straight up or down (encounters are "
                           "placed relative to its view)")
        position, yaw = _target(flight["encounter"], observer, rng, path + ("encounter",), ctx)
        where = path + ("encounter",)
    if fixed is not None:
        if flight["csv"] is not None and yaw is not None:
            raise ctx.fail(path + ("yaw",), "expected no yaw with a csv that has a yaw column (the drone cannot "
                           "face both)")
        yaw = [fixed] * frames  # a fixed heading wins over a hover's facing the observer
    points, profile = _polyline_flight(position, fps, frames, offset)
    if points is None:
        raise ctx.fail(where, "expected a flight that moves (every position is the same)")
    flight.update(points=points, profile=profile, yaw=yaw)


def resolve_flights(recipe, lists, ctx):
    """Turn every ``csv:`` and ``encounter:`` flight of a checked recipe (the camera's, and those of the
    flyers in its ``lists``: drones, birds) into points and a per-frame profile (and yaw); the camera's
    first, since encounters are placed relative to it."""
    camera = recipe["camera"]
    flyers = [(key, i, d) for key in lists for i, d in enumerate(recipe[key])]
    for flight in [camera["flight"], *(d["flight"] for _, _, d in flyers)]:
        if flight is not None and flight["points"] is not None and flight["yaw"] is not None:
            flight["yaw"] = [flight["yaw"]] * recipe["frames"]  # a fixed heading, per frame
    if camera["flight"] is not None:
        if camera["flight"]["encounter"] is not None:
            raise ctx.fail(("camera", "flight", "encounter"), "expected points, path or csv for the camera's "
                           "flight (encounters place drones relative to the camera)")
        if camera["flight"]["csv"] is not None:
            _resolve(camera["flight"], ("camera", "flight"), recipe, None, ctx)
        if camera["flight"]["yaw"] is not None and (camera["look_at"] or camera["rotation"]):
            where = "csv" if camera["flight"]["csv"] is not None else "yaw"
            raise ctx.fail(("camera", "flight", where), "expected no yaw with look_at or rotation "
                           "(the camera cannot face both)")
    observer = Observer(camera, recipe["fps"], recipe["frames"])
    for key, i, flyer in flyers:
        if flyer["flight"]["points"] is None:
            _resolve(flyer["flight"], (key, i, "flight"), recipe, observer, ctx)
