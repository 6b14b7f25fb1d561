# Crossing the field of view: one drone enters from the left and leaves on the right; another flies
# out to the left and, with `returns: true`, turns at half time and comes back in.
name: crossing
seed: 3
fps: 24
frames: 72
scene: {kind: field}
camera:
  fov: 60
  position: [0, 0, 1.5]
  look_at: [0, 10, 1.5]
drones:
  - name: across
    flight:
      encounter: {kind: crossing, distance: 5, lateral: -4, height: -0.3, direction: right, speed: 3}
  - name: out_and_back
    color: [0.1, 0.3, 0.9]
    flight:
      encounter: {kind: crossing, distance: 4, direction: left, speed: 3, returns: true}
render: {samples: 8}
