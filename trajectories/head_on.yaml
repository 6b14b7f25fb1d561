# Head-on approach: a drone flies straight at the observer, slightly off-axis and descending,
# from about 5.7 m away to about 2.2 m.
#
# Trajectory files give world points in metres (Blender world frame: x right, y forward, z up),
# written for an observer at (0, 0, 1.5) looking along +y. A recipe places them with
# `flight.offset` (e.g. [0, -6, 0] for a camera at [0, -6, 1.5]).
smooth: true            # smooth curve through the points (false: straight segments)
points:
  - [0.8, 5.6, 2.0]     # far, up and to the right
  - [0.5, 4.4, 1.8]
  - [0.3, 3.2, 1.7]
  - [0.2, 2.2, 1.65]    # close, almost on the optical axis
