# Altitude change during the approach: head-on at 1.7 m/s while climbing 2 m over the sequence.
name: altitude_change
seed: 4
fps: 24
frames: 48
scene: {kind: field}
camera:
  fov: 70
  position: [0, 0, 1.5]
  look_at: [0, 10, 1.5]
drones:
  - name: climber
    flight:
      encounter: {kind: altitude_change, distance: 7, height: -0.8, closing_speed: 1.7, climb: 2.0}
render: {samples: 8}
