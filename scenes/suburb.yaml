# Suburb in spring: detached houses with pitched roofs in gardens, fences along the streets, lamp posts,
# a power line on wooden poles along the road in front, leafless trees, wind turbines on the hills.
kind: landscape
time_of_day: 11
ground: grass
relief: 40
flat_radius: 260
buildings:
  - {layout: suburb, count: 70, distance: 45, azimuth: 0, length: 420, depth: 200, height: [4, 7], roof: pitched, fences: true}
lines:
  - {kind: power_line, points: [[-400, 36], [0, 38], [400, 33]]}
trees:
  - {species: leafless, layout: line, count: 50, distance: 260, azimuth: 0, length: 500, depth: 8, height: [12, 20]}
  - {species: leafless, layout: scattered, count: 15, distance: 30, depth: 120, height: [7, 14]}
wind_turbines:
  - {count: 4, distance: 1400, azimuth: 350, length: 1200, hub_height: [90, 105], rotor_diameter: 100}
clouds: {cover: 0.35, kind: cumulus}
haze: {visibility: 15000}
