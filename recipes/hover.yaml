# Hover with jitter: a drone holds a place 3 m ahead, facing the observer, wobbling smoothly by up
# to 8 cm (seeded by the recipe seed and the drone's name).
name: hover
seed: 6
fps: 24
frames: 48
scene: {kind: field}
camera:
  preset: zed
  position: [0, 0, 1.5]
  look_at: [0, 10, 1.5]
drones:
  - name: hoverer
    flight:
      encounter: {kind: hover, distance: 3, lateral: -0.4, jitter: 0.08}
render: {samples: 8}
