# Orbit: a drone circles a point 6 m ahead of the observer (radius 1.5 m, 2 m/s), starting at the
# circle's point nearest the observer.
name: orbit
seed: 5
fps: 24
frames: 72
scene: {kind: field}
camera:
  fov: 60
  position: [0, 0, 1.5]
  look_at: [0, 10, 1.5]
drones:
  - name: circler
    model: large_quad
    color: [0.2, 0.7, 0.2]
    flight:
      encounter: {kind: orbit, distance: 6, height: 0.5, radius: 1.5, speed: 2.0, clockwise: true}
render: {samples: 8}
