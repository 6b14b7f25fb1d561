# Members of the procedural drone family flying with their dynamic attitude: a racer tilting into its
# orbit, a camera quad accelerating past, a changed hexa, a random member hovering in gusty air and a
# fixed-wing banking round a wide circle. Keys: docs/recipe.md, "Drone models" and "Attitude".
name: drone_family
seed: 5
fps: 24
frames: 24
resolution: [320, 240]

scene: ../scenes/field_noon.yaml

camera:
  fov: 70
  position: [0, -6, 2.0]
  look_at: [0, 4, 2.5]

drones:
  - name: racer
    model: racer_250        # 250 mm diagonal FPV racer, 30.4 x 30.4 x 5 cm
    material: carbon
    color: [0.85, 0.1, 0.1]
    rpm: 20000
    flight:                 # 4 m/s around a 1.5 m circle: 10.7 m/s^2, a 45 deg tilt (max_tilt)
      encounter: {kind: orbit, distance: 5, lateral: -1.5, height: 0.3, radius: 1.5, speed: 4}
  - name: camera
    model: camera_quad      # Phantom-class, 48.8 x 48.8 x 19.6 cm, gimbal and skids
    color: [0.95, 0.95, 0.95]
    accent: [0.5, 0.5, 0.52]
    flight:                 # eased: leans forward as it speeds up, back as it brakes
      points: [[-3, 4, 2.2], [3, 5, 2.6]]
      easing: ease_in_out
  - name: hexa
    model: hexa_900
    design: {frame: h, landing_gear: legs, gimbal: false}   # the S900-class hexa, changed
    color: [0.1, 0.1, 0.12]
    accent: [0.8, 0.25, 0.1]
    rpm: 5000
    flight:
      points: [[2.5, 9, 3.5], [1.0, 8, 3.2], [-1.0, 8.5, 3.6]]
      speed: 1.5
  - name: drawn
    model: random           # a seeded member of the family (recipe seed and drone name)
    design: {rotors: 6}
    color: [0.2, 0.5, 0.9]
    attitude_jitter: 3      # deg, gusty air
    flight:
      encounter: {kind: hover, distance: 4, lateral: 1.5, height: 0.8, jitter: 0.05}
  - name: plane
    model: fixed_wing       # 1.5 m wingspan pusher: banks atan(v w / g) = 26 deg at 12 m/s on a 30 m circle
    color: [0.9, 0.85, 0.2]
    rpm: 7000
    max_tilt: 60
    flight:
      encounter: {kind: orbit, distance: 40, height: 2, radius: 30, speed: 12, clockwise: true}

render:
  samples: 8
