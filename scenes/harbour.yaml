# Harbour front: a terraced quay front of narrow, brightly painted gabled houses on a paved quay over calm
# water, lamp posts along the quay edge, a town behind with a pylon line, wind turbines out at sea.
kind: landscape
time_of_day: 15.5
ground: water
relief: 0
buildings:
  - {layout: harbour, count: 60, distance: 90, azimuth: 0, length: 500, depth: 60, height: [7, 13], roof: pitched, lamp_spacing: 20}
  - {layout: town, count: 120, distance: 150, azimuth: 0, length: 600, depth: 160, height: [9, 18], roof: mixed}
lines:
  - {kind: pylons, points: [[-900, 420], [900, 460]]}
wind_turbines:
  - {count: 6, distance: 1500, azimuth: 285, length: 2000, hub_height: [95, 110], rotor_diameter: 120}
clouds: {cover: 0.5, kind: stratocumulus}
haze: {visibility: 12000}
