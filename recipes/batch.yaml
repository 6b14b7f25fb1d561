# A batch recipe: `blendgen batch recipes/batch.yaml --count 20 --seed 1 -o out/batch` draws every
# {range: [lo, hi]} (uniform; integers when both bounds are) and {choice: [...]} anew per sequence,
# writes the concrete recipes to out/batch/recipes/batch_000.yaml, ... and renders them all.
name: batch
fps: 24
frames: 48
scene:
  choice:
    - {kind: field, sun_elevation: {range: [5, 70]}, sun_azimuth: {range: [0, 360]}}  # time of day
    - {kind: empty}
    - ../scenes/field_dusk.yaml   # a scene description file
camera:
  fov: {range: [50, 90]}
  position: [0, 0, {range: [1.0, 3.0]}] # camera height
  rotation: [90, 0, 0]                  # level, looking along +y
drones:
  - name: target
    model: {choice: [micro_quad, large_quad, racer_250, camera_quad, random]}  # the drone family
    design:                             # drawn design keys override the model's
      blades: {choice: [2, 3]}
      landing_gear: {choice: [none, legs, skids]}
      leds: {choice: [true, false]}
    color: {choice: [[0.85, 0.1, 0.1], [0.1, 0.3, 0.9], [0.9, 0.75, 0.1], [0.15, 0.15, 0.15]]}
    flight:
      encounter:
        choice:
          - {kind: head_on, distance: {range: [6, 10]}, closing_speed: {choice: [1.1, 1.7, 2.3]}}
          - {kind: tail_chase, distance: {range: [3, 6]}, speed: {range: [0.5, 2.0]}}
          - {kind: crossing, distance: {range: [3, 6]}, lateral: -3, speed: {range: [2, 4]}}
          - {kind: altitude_change, distance: {range: [5, 8]}, closing_speed: 1.7, climb: {range: [-1.5, 1.5]}}
          - {kind: orbit, distance: {range: [4, 7]}, radius: {range: [0.8, 2.0]}, speed: {range: [1, 3]}}
render: {samples: 8}
