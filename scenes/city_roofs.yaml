# City roofs: terraced blocks of four to eight storeys with flat and pitched roofs, streets with lamp
# posts, a steel pylon line crossing behind, a row of park trees in front; hazy, high cirrus.
kind: landscape
time_of_day: 13
ground: asphalt
relief: 10
flat_radius: 400
buildings:
  - {layout: town, count: 300, distance: 60, azimuth: 0, length: 600, depth: 400, height: [12, 24], roof: mixed, street_width: 12, lamp_spacing: 25}
  - {layout: town, count: 120, distance: 40, azimuth: 180, length: 300, depth: 250, height: [9, 18], roof: flat}
lines:
  - {kind: pylons, points: [[-1000, 520], [1000, 560]], height: 40}
  - {kind: fence, points: [[-30, 20], [30, 20]]}
trees:
  - {species: broadleaf, layout: line, count: 8, distance: 30, azimuth: 0, length: 70, depth: 4, height: [8, 12]}
clouds: {cover: 0.4, kind: cirrus}
haze: {visibility: 8000}
