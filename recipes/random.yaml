# Seeded random smooth paths: two drones wander in 4 m boxes around points ahead of the observer at
# a constant 2.5 m/s; each drone's path follows from the recipe seed and its name.
name: random
seed: 7
fps: 24
frames: 72
scene: {kind: field}
camera:
  fov: 70
  position: [0, 0, 1.5]
  look_at: [0, 10, 1.5]
drones:
  - name: wanderer
    flight:
      encounter: {kind: random, distance: 7, extent: 2, speed: 2.5}
  - name: drifter
    model: large_quad
    color: [0.1, 0.3, 0.9]
    flight:
      encounter: {kind: random, distance: 9, lateral: 1, height: 1, extent: 2, speed: 2.5}
render: {samples: 8}
