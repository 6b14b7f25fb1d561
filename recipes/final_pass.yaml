# Clean and final passes, like MPI Sintel: a fast crossing drone seen by a ZED-like stereo camera.
# The final images (training/final*/) have Cycles motion blur and simulated sensor noise and
# exposure changes; flow, depth and masks come from the clean, unblurred render. Keys: README.md,
# "Recipe reference" and "Final pass".
name: final_pass
seed: 5
fps: 30
frames: 24
resolution: [320, 240]

scene:
  kind: field

camera:
  preset: zed
  position: [0, -3, 1.5]
  look_at: [0, 0, 1.5]

drones:
  - name: racer
    model: large_quad
    color: [0.9, 0.2, 0.1]
    rpm: 8000
    flight:
      points: [[-2, 0, 1.4], [0, -0.8, 1.7], [2, 0, 1.5]]
      speed: 4.0          # m/s: several pixels of blur per frame
  - name: hover
    model: ardrone
    color: [0.9, 0.9, 0.9]
    flight:
      points: [[0.6, 0.5, 1.2], [0.7, 0.5, 1.25]]

render:
  samples: 16
  final:
    enabled: true
    shutter: 0.5          # open for half a frame, centred on the frame time
    noise: 2.0            # Gaussian sigma in 8-bit levels
    exposure_jitter: 0.3  # each frame exposed up to +-0.3 stops off
