# The four original presets of the drone family side by side, each with another body finish. Keys:
# docs/recipe.md, "Drone models"; recipes/drone_family.yaml shows the other presets.
name: drone_models
seed: 11
fps: 24
frames: 24
resolution: [320, 240]

scene:
  kind: empty           # plain sky background: nothing but the drones

camera:
  fov: 60
  position: [0, -2.4, 2.4]
  look_at: [0, 0, 1.5]

drones:
  - name: micro
    model: micro_quad     # 21 x 24 x 10 cm
    material: carbon      # plastic | matte | metallic | carbon
    color: [0.8, 0.8, 0.85]
    flight:
      points: [[-0.9, 0.3, 1.9], [-0.3, 0.0, 2.0]]
  - name: parrot
    model: ardrone        # AR.Drone 2.0-like, with its indoor hull: 52 x 45 x 7 cm
    material: matte
    color: [0.95, 0.55, 0.1]
    rpm: 6000
    flight:
      points: [[0.3, 0.4, 1.9], [0.8, 0.2, 1.8]]
  - name: hexa
    model: hexacopter     # 56 x 51 x 17 cm, six rotors
    material: metallic
    color: [0.5, 0.55, 0.6]
    rpm: 5000
    flight:
      points: [[-0.8, 0.8, 1.1], [-0.4, 0.5, 1.2]]
  - name: large
    model: large_quad     # 50 x 50 x 18 cm
    material: plastic
    color: [0.1, 0.3, 0.9]
    rpm: 5000
    flight:
      points: [[0.5, 0.9, 1.0], [0.9, 0.6, 1.3]]
      easing: ease_in_out

render:
  samples: 8
