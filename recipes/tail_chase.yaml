# Tail-chase: the observer flies forward at 2 m/s and slowly catches up with a drone flying away
# ahead of it along the line of sight (closing at 0.5 m/s: the target flies at 1.5 m/s).
name: tail_chase
seed: 2
fps: 24
frames: 48
scene: {kind: field}
camera:
  fov: 70
  flight:
    points: [[0, 0, 2], [0, 20, 2]]
    smooth: false
    speed: 2.0               # m/s along the straight segment
  look_at: [0, 100, 2]       # level, looking ahead
drones:
  - name: leader
    model: large_quad
    color: [0.9, 0.75, 0.1]
    flight:
      encounter: {kind: tail_chase, distance: 5, height: 0.3, closing_speed: 0.5}
render: {samples: 8}
