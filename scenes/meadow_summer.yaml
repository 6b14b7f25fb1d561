# Summer meadow: a forest edge of broadleaves in leaf, single trees in the grass, fair-weather cumulus.
kind: landscape
time_of_day: 14.5
ground: meadow
relief: 20
trees:
  - {species: broadleaf, layout: forest, count: 500, distance: 140, azimuth: 0, length: 1000, depth: 200, height: [14, 24]}
  - {species: broadleaf, layout: scattered, count: 20, distance: 50, depth: 150, height: [10, 18]}
  - {species: conifer, layout: line, count: 40, distance: 200, azimuth: 120, length: 400, height: [12, 20]}
clouds: {cover: 0.3, kind: cumulus}
haze: {visibility: 20000}
