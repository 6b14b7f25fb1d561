# Aircraft, the distractors beside birds: a camera quad among one aircraft of every model, seen from the
# ground as a surveillance camera sees them, each with its own id and class (COCO categories 3-7, YOLO
# classes 2-6, MOT distractors). Keys: docs/recipe.md, "Aircraft".
name: aircraft
seed: 17
fps: 24
frames: 24
resolution: [320, 240]

scene: ../scenes/field_noon.yaml

camera:
  fov: 70
  position: [0, -6, 1.8]
  look_at: [0, 40, 14]      # looking up: the sky behind the flyers
  clip: [0.05, 3000]        # the airliner flies 1.2 km away

drones:
  - name: quad
    model: camera_quad
    color: [0.95, 0.95, 0.95]
    flight:
      encounter: {kind: crossing, distance: 12, height: 2.5, speed: 4, direction: right}

aircraft:
  - name: airliner
    model: airliner         # 35.8 m span, 1.2 km away and 600 m up: about 5 px
    flight:
      points: [[-300, 1100, 600], [300, 1150, 640]]
      speed: 75
  - name: cessna
    model: light_aircraft   # 11 m span, its propeller at 2400 rpm
    flight:
      encounter: {kind: crossing, distance: 220, height: 70, speed: 50, direction: left}
  - name: heli
    model: helicopter       # 10.16 m rotor at 394 rpm, tail rotor 6.5 times as fast; tilts into its acceleration
    flight:
      encounter: {kind: orbit, distance: 160, height: 35, radius: 40, speed: 25}
  - name: glider
    model: glider           # 17 m span, banking in a thermal
    max_tilt: 40
    flight:
      encounter: {kind: orbit, distance: 300, height: 90, lateral: -30, radius: 60, speed: 25, clockwise: true}
  - name: balloon
    model: balloon          # 17 m envelope, drifting at 2 m/s, upright
    flight:
      points: [[-150, 500, 180], [-130, 500, 184]]
      speed: 2
  - name: kite
    model: kite             # 0.8 m diamond kite swaying on its line
    attitude_jitter: 8
    flight:
      encounter: {kind: hover, distance: 25, height: 12, lateral: -8, jitter: 0.3}

render:
  samples: 8
