# Orbit: a closed circle of radius 1.2 m around (-1.0, 4.5) at 2.2 m height, counter-clockwise
# seen from above, every 45 degrees; the last point repeats the first to close the loop.
# Distance to the observer varies between about 3.4 m and 5.9 m.
#
# World points in metres (x right, y forward, z up) for an observer at (0, 0, 1.5) looking
# along +y; place them in a recipe with `flight.offset`.
smooth: true
points:
  - [0.2, 4.5, 2.2]       #   0 deg (nearest the optical axis)
  - [-0.151, 5.349, 2.2]  #  45 deg
  - [-1.0, 5.7, 2.2]      #  90 deg (farthest)
  - [-1.849, 5.349, 2.2]  # 135 deg
  - [-2.2, 4.5, 2.2]      # 180 deg
  - [-1.849, 3.651, 2.2]  # 225 deg
  - [-1.0, 3.3, 2.2]      # 270 deg (nearest)
  - [-0.151, 3.651, 2.2]  # 315 deg
  - [0.2, 4.5, 2.2]       # back to the start
