# A mixed sky: two drones of different families and three birds, the distractors drone detectors mistake
# them for, seen against the sky over a field. Birds get their own ids and class "bird" in every label
# (COCO category 2, YOLO class 1, a MOT distractor). Keys: docs/recipe.md, "Drone models" and "Birds".
name: mixed_sky
seed: 12
fps: 24
frames: 24
resolution: [320, 240]

scene: ../scenes/field_noon.yaml

camera:
  fov: 70
  position: [0, -6, 2.0]
  look_at: [0, 4, 3.5]      # looking up a little: the sky behind the flyers

drones:
  - name: quad
    model: camera_quad      # Phantom-class multirotor, 48.8 x 48.8 x 19.6 cm
    color: [0.95, 0.95, 0.95]
    accent: [0.5, 0.5, 0.52]
    flight:
      encounter: {kind: head_on, distance: 9, height: 1.2, lateral: -1.0, closing_speed: 2.0}
  - name: plane
    model: fixed_wing       # 1.5 m wingspan pusher: banks atan(v^2 / (r g)) = 36 deg at 12 m/s on a 20 m circle
    color: [0.9, 0.85, 0.2]
    rpm: 7000
    max_tilt: 60
    flight:
      encounter: {kind: orbit, distance: 30, height: 0.5, radius: 20, speed: 12, clockwise: true}

birds:
  - name: gull
    model: gull             # 1.4 m wingspan, soaring (wings spread level): banks 32 deg at 7 m/s on an 8 m circle
    flap_hz: 0
    flight:
      encounter: {kind: orbit, distance: 16, height: 0.5, lateral: 2, radius: 8, speed: 7}
  - name: pigeon
    model: pigeon           # 66 cm, 6 beats a second
    flight:
      encounter: {kind: crossing, distance: 8, height: 2.0, speed: 9, direction: left}
  - name: sparrow
    model: sparrow          # 24 cm, 14 beats a second: aliased at 24 fps, like propellers
    flight:
      encounter: {kind: random, distance: 5, height: 1.0, extent: 1.0, speed: 4}

render:
  samples: 8
