# Urban street at night: seeded buildings, road, kerbs, lit street lamps, benches. A drone flies down
# the street towards the camera.
name: urban
seed: 5
fps: 24
frames: 24
resolution: [320, 240]

scene: ../scenes/urban_night.yaml  # night: moonlight, dark sky, street lamps on

camera:
  fov: 70
  position: [-2, -20, 2.0]
  look_at: [0, 0, 3.0]

drones:
  - name: alpha
    model: large_quad
    color: [0.9, 0.75, 0.1]
    flight:
      points: [[2, 10, 4], [0, -5, 3], [-1, -14, 2.5]]
      easing: ease_in_out

render:
  samples: 8
