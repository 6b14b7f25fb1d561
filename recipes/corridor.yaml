# Indoor corridor (the corridor pose-estimation set-up): AR.Drone front camera 1 m above the floor,
# flying down the corridor off-centre and slightly yawed, so training/corridor/corridor.csv labels it
# "right, yawed_left" with the centre line's crossing x per frame.
name: corridor
seed: 2
fps: 30
frames: 24
resolution: [320, 180]  # the preset's 1280x720, scaled down

scene: ../scenes/corridor.yaml    # 2.4 m wide, doors every 4 m, painted centre line

camera:
  preset: ardrone_front
  flight:
    points: [[0.5, -15, 1.0], [0.5, -12, 1.0]]
  rotation: [80, 0, 15]  # Euler XYZ deg: pitched 10 deg down, yawed 15 deg to the left

drones:
  - name: alpha
    model: micro_quad
    flight:
      points: [[-0.5, -6, 1.6], [0.3, -9, 1.3]]

render:
  samples: 8
