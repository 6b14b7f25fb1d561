# Crossing: a drone passes from left to right in front of the observer, about 4 m away, low
# (z 1.0-1.2 m, below the observer's eye height) with a slight arc towards the far side.
#
# World points in metres (x right, y forward, z up) for an observer at (0, 0, 1.5) looking
# along +y; place them in a recipe with `flight.offset`.
smooth: true
points:
  - [-2.6, 3.6, 1.0]    # enters on the left
  - [-1.0, 4.0, 1.2]
  - [1.0, 4.0, 1.2]
  - [2.6, 3.6, 1.0]     # leaves on the right
