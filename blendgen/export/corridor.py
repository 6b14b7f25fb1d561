"""Camera pose labels in the corridor scene (``training/corridor/<seq>.csv``), from the metadata alone.

The corridor runs along the world y axis; its floor centre line is the line x = 0, z = 0. Each frame's
left camera (``world_from_camera``, OpenCV axes) is described relative to the corridor direction it
faces, ``forward`` = +y or -y (whichever its optical axis points along):

- ``lateral_offset`` (m): distance of the camera centre from the centre line, positive = to the right
  of it when looking along ``forward``.
- ``yaw`` (deg, -180..180): angle of the optical axis, projected on the floor, from ``forward``;
  positive = turned to the right (clockwise seen from above).
- ``crossing_x`` (px from the left edge, integer pixel centres as in blendgen.conventions): where the
  image of the visible floor centre line crosses the image row through the principal point (y = cy).
  A level camera (pitch and roll within LEVEL_TOLERANCE) crosses at the line's vanishing point; a camera
  pitched down crosses at a finite floor point; empty when the visible line never reaches that row
  (pitched up, or looking across the corridor). It may lie outside 0..W-1 (a strongly yawed camera).
- ``position`` left | centre | right: the corridor's thirds (|offset| <= width / 6 is centre);
  ``heading`` yawed_left | straight | yawed_right: |yaw| <= STRAIGHT_YAW is straight.
"""

from __future__ import annotations

import math

import numpy as np

STRAIGHT_YAW = 10.0      # deg
LEVEL_TOLERANCE = 1e-9   # |camera-frame y of the corridor direction| below this: level camera
COLUMNS = ["frame", "lateral_offset", "yaw", "crossing_x", "position", "heading"]


def corridor_pose(world_from_camera, K) -> tuple[float, float, float]:
    """(lateral_offset m, yaw deg, crossing_x px or NaN) of one camera pose."""
    pose = np.asarray(world_from_camera, dtype=float)
    rotation, centre = pose[:3, :3], pose[:3, 3]
    axis = rotation[:, 2]  # optical axis in the world
    forward = np.array([0.0, 1.0 if axis[1] >= 0 else -1.0, 0.0])
    right = np.array([forward[1], 0.0, 0.0])  # forward x up(+z): to the right of the corridor direction
    lateral_offset = float(centre @ right)
    yaw = math.degrees(math.atan2(axis @ right, axis @ forward))
    return lateral_offset, yaw, _crossing_x(rotation, centre, forward, np.asarray(K, dtype=float))


def _crossing_x(rotation, centre, forward, K) -> float:
    # the centre line in camera coordinates: q(s) = a + s d, s >= 0 visible ahead where q_z > 0
    a = rotation.T @ (np.array([0.0, centre[1], 0.0]) - centre)
    d = rotation.T @ forward
    if d[2] <= 0:
        return math.nan  # looking across (or away from) the corridor: no vanishing point ahead
    if abs(d[1]) < LEVEL_TOLERANCE:
        q = d  # the row y = cy is the horizon: the line meets it at its vanishing point
    else:
        s = -a[1] / d[1]  # the point of the line on the camera's y = 0 plane (image row cy)
        q = a + s * d
        if q[2] <= 0:
            return math.nan  # that point is behind the camera
    return float(K[0, 0] * q[0] / q[2] + K[0, 1] * q[1] / q[2] + K[0, 2])


def corridor_class(lateral_offset: float, yaw: float, width: float) -> tuple[str, str]:
    third = width / 6.0
    position = "left" if lateral_offset < -third else "right" if lateral_offset > third else "centre"
    heading = "yawed_left" if yaw < -STRAIGHT_YAW else "yawed_right" if yaw > STRAIGHT_YAW else "straight"
    return position, heading


def corridor_rows(metadata: dict) -> list[dict]:
    """One label row per frame of a corridor sequence's metadata."""
    K = metadata["intrinsics"]["left"]
    width = metadata["recipe"]["scene"]["width"]
    rows = []
    for frame in metadata["frames"]:
        offset, yaw, crossing = corridor_pose(frame["cameras"]["left"]["world_from_camera"], K)
        position, heading = corridor_class(offset, yaw, width)
        rows.append({"frame": frame["frame"], "lateral_offset": offset, "yaw": yaw, "crossing_x": crossing,
                     "position": position, "heading": heading})
    return rows


def corridor_csv(metadata: dict) -> str:
    lines = [",".join(COLUMNS)]
    for row in corridor_rows(metadata):
        crossing = "" if math.isnan(row["crossing_x"]) else f"{row['crossing_x']:.4f}"
        lines.append(f"{row['frame']},{row['lateral_offset']:.6f},{row['yaw']:.6f},{crossing},"
                     f"{row['position']},{row['heading']}")
    return "\n".join(lines) + "\n"
