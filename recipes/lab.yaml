# Cluttered indoor lab: tables and shelves with boxes, ceiling lights; a drone crosses the aisle.
name: lab
seed: 11
fps: 24
frames: 24
resolution: [320, 240]

scene:
  kind: lab
  size: [12, 20, 3.2]   # x, y, z metres, centred over the origin
  tables: 8
  shelves: 6

camera:
  fov: 80
  position: [0, -8, 1.6]
  look_at: [0, 0, 1.3]

drones:
  - name: alpha
    model: micro_quad
    flight:
      points: [[-2.5, -2, 1.4], [0, -3, 1.6], [2.5, -2, 1.3]]

render:
  samples: 8
