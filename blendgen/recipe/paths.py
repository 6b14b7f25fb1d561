"""Flight path lengths as Blender evaluates them, computed before Blender starts (standard library only).

A polyline flight is its points. A smooth flight is Blender's Bezier curve through them with AUTO
handles (``calchandleNurb_intern``: each handle along the sum of the unit vectors to the neighbours,
scaled by the neighbouring segment lengths, 5:1 at most, over 2.5614; the ends mirror their
neighbour), evaluated at CURVE_RESOLUTION points per segment, as blendgen.blender.flight makes it.
"""

from __future__ import annotations

import math

CURVE_RESOLUTION = 64  # evaluated points per Bezier segment (blendgen.blender.flight uses the same)


def _sub(a, b):
    return [x - y for x, y in zip(a, b)]


def _norm(v):
    return math.sqrt(sum(x * x for x in v))


def _handles(points):
    """(left, right) AUTO handles of every point of an open Bezier spline."""
    handles = []
    for i, p2 in enumerate(points):
        prev = points[i - 1] if i > 0 else None
        nxt = points[i + 1] if i + 1 < len(points) else None
        p1 = prev if prev is not None else [2 * a - b for a, b in zip(p2, nxt)]
        p3 = nxt if nxt is not None else [2 * a - b for a, b in zip(p2, p1)]
        dvec_a, dvec_b = _sub(p2, p1), _sub(p3, p2)
        len_a, len_b = _norm(dvec_a) or 1.0, _norm(dvec_b) or 1.0
        tvec = [b / len_b + a / len_a for a, b in zip(dvec_a, dvec_b)]
        length = _norm(tvec) * 2.5614
        if length == 0.0:
            handles.append((list(p2), list(p2)))
            continue
        len_a = min(len_a, 5.0 * len_b)
        len_b = min(len_b, 5.0 * len_a)
        handles.append(([p - t * len_a / length for p, t in zip(p2, tvec)],
                        [p + t * len_b / length for p, t in zip(p2, tvec)]))
    return handles


def evaluated_points(points, smooth: bool):
    """The points Blender's evaluated path passes through."""
    if not smooth or len(points) < 2:
        return [list(p) for p in points]
    handles = _handles(points)
    out = []
    for i in range(len(points) - 1):
        a, b, c, d = points[i], handles[i][1], handles[i + 1][0], points[i + 1]
        for step in range(CURVE_RESOLUTION):
            t = step / CURVE_RESOLUTION
            s = 1.0 - t
            out.append([s * s * s * p + 3 * s * s * t * q + 3 * s * t * t * r + t * t * t * u
                        for p, q, r, u in zip(a, b, c, d)])
    out.append(list(points[-1]))
    return out


def path_length(points, smooth: bool) -> float:
    """Length (m) of the evaluated path through ``points``."""
    evaluated = evaluated_points(points, smooth)
    return sum(_norm(_sub(b, a)) for a, b in zip(evaluated, evaluated[1:]))
