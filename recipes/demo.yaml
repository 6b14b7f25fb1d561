# Demo sequence: a ZED-like stereo camera, carried slowly forward, watches three drones in a field.
# Every key is documented in README.md, "Recipe reference". Paths are relative to this file.
name: demo              # sequence name: output folders are named after it
seed: 7                 # random seed (procedural textures, stereo-matching noise, ...)
fps: 24
frames: 24              # number of frames, numbered from 1 (frame_0001 .. frame_0024)
resolution: [320, 240]  # [width, height] in pixels

scene:
  kind: field           # built-in scene: ground plane with grass-like colour, sun and sky
  sun_elevation: 40     # degrees above the horizon
  sun_azimuth: 135      # degrees

camera:
  preset: zed           # ZED stereo: sensor 5.376 mm, focal 2.94 mm (700 px at 1280 wide), 12 cm baseline
  flight:                 # the observer flies too: 0.6 m forward and 10 cm up over the second
    points: [[0, -6.6, 1.45], [0, -6.0, 1.55]]  # metres, world frame (z up)
    smooth: false         # a straight segment
  look_at: [0, 0, 1.5]    # keeps looking at this point (along +y)

drones:
  - name: alpha
    model: micro_quad     # built-in procedural model
    color: [0.85, 0.1, 0.1]
    flight:
      path: ../trajectories/head_on.yaml  # approaches from ~5.7 m to ~2.2 m
      offset: [0, -6, 0]  # trajectory files are written for an observer at the origin
  - name: bravo
    model: micro_quad
    color: [0.1, 0.3, 0.9]
    rpm: 10000
    flight:
      path: ../trajectories/crossing.yaml  # left to right, ~4 m away
      offset: [0, -6, 0]
      start: 0.1          # path fraction at the first frame ...
      end: 0.9            # ... and at the last one
      easing: ease_in_out
  - name: charlie
    model: large_quad
    color: [0.9, 0.75, 0.1]
    rpm: 6000
    flight:
      path: ../trajectories/orbit.yaml  # circles at 3.4-5.9 m, higher up
      offset: [0, -6, 0]
      speed: 3.0          # m/s along the path from `start` (instead of `end`)

render:
  samples: 8            # Cycles samples per pixel (small: it is a demo)
  device: cpu

ground_truth:
  supersample: 1        # 2..4: also k x k sub-pixel ground truth (coverage, detail maps, Spring .flo5)
