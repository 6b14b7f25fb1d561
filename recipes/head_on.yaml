# Head-on: a micro quad flies straight at a hovering observer, closing at 2.3 m/s (the fastest of the
# 1.1 / 1.7 / 2.3 m/s encounters of the stereo detector paper), from 8 m to 3.4 m in 2 s.
# Encounters are placed relative to the camera's position and viewing direction at frame 1.
name: head_on
seed: 1
fps: 24
frames: 48
resolution: [320, 240]
scene: {kind: field}
camera:
  preset: zed
  position: [0, 0, 1.5]
  look_at: [0, 10, 1.5]
drones:
  - name: intruder
    color: [0.85, 0.1, 0.1]
    flight:
      encounter:
        kind: head_on
        distance: 8          # m ahead at frame 1
        lateral: 0.3         # m to the right
        height: 0.2          # m above the camera
        closing_speed: 2.3   # m/s at which the distance shrinks (relative to the observer)
render: {samples: 8}
