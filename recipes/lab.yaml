# Cluttered indoor lab: tables and shelves with boxes, ceiling lights; a drone crosses the aisle.
name: lab
seed: 11
fps: 24
frames: 24
resolution: [320, 240]

scene: ../scenes/lab.yaml         # 12 x 20 x 3.2 m room with tables, shelves, ceiling lights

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
