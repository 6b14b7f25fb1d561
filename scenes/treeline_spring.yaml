# Spring tree lines over fields: leafless broadleaves (as in the Halmstad footage), scattered cumulus,
# light haze; a gently rolling landscape kilometres wide so the horizon is real terrain.
kind: landscape
time_of_day: 10.5
ground: field
relief: 25
trees:
  - {species: leafless, layout: line, count: 60, distance: 110, azimuth: 0, length: 500, depth: 6, height: [12, 20]}
  - {species: leafless, layout: forest, count: 400, distance: 260, azimuth: 30, length: 900, depth: 150}
  - {species: conifer, layout: line, count: 30, distance: 180, azimuth: 270, length: 300, height: [14, 22]}
  - {species: leafless, layout: scattered, count: 25, distance: 60, depth: 200, height: [8, 16]}
clouds: {cover: 0.4, kind: cumulus}
haze: {visibility: 12000}
