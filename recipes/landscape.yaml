# A ground camera watching a drone cross above a spring tree line (as in real surveillance footage):
# landscape terrain, leafless tree lines, cumulus and haze. Keys: docs/recipe.md, "Scenes" and "Landscapes".
name: landscape
seed: 0
fps: 25
frames: 25
resolution: [640, 512]

scene: ../scenes/treeline_spring.yaml   # or e.g. {kind: landscape, ground: snow, trees: [...]}

camera:
  fov: 40
  position: [0, -5, 1.6]
  look_at: [0, 110, 14]

drones:
  - name: alpha
    model: large_quad
    flight:
      points: [[-12, 40, 12], [12, 45, 15]]
      speed: 8

render:
  samples: 16
