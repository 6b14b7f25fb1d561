# Open field at dusk: physical sky and a low, warm sun set by the time of day. Keys: README.md,
# "Recipe reference" and "Scenes".
name: field
seed: 3
fps: 24
frames: 24
resolution: [320, 240]

scene: ../scenes/field_dusk.yaml   # a scene description file (or an inline mapping)

camera:
  fov: 70
  position: [0, -6, 1.5]
  look_at: [0, 0, 2.0]

drones:
  - name: alpha
    model: micro_quad
    flight:
      path: ../trajectories/crossing.yaml
      offset: [0, -6, 0.5]

render:
  samples: 8
