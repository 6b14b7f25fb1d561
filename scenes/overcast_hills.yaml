# Overcast hills: a grey, closed cloud deck dims the sun; conifer forests and leafless tree lines over
# rolling hills fading into the haze.
kind: landscape
time_of_day: 12
ground: grass
relief: 80
hill_size: 500
flat_radius: 80
trees:
  - {species: conifer, layout: forest, count: 800, distance: 200, azimuth: 20, length: 1500, depth: 300, height: [14, 26]}
  - {species: leafless, layout: line, count: 50, distance: 120, azimuth: 330, length: 400, height: [10, 18]}
  - {species: leafless, layout: scattered, count: 30, distance: 70, depth: 250}
clouds: {cover: 0.95, kind: overcast}
haze: {visibility: 5000}
