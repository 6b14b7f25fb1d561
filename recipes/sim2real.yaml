# The sim-to-real benchmark's training set (benchmarks/sim2real.py, docs/sim2real.md): drones and birds
# seen from the ground against the sky (three drones and two birds a frame), as surveillance cameras see them. Domain-randomised: sun,
# camera pointing and focal length, drone designs and colours, bird species, distances of 12-110 m (objects of about 4-60 px).
# Frames are 320 x 256 at the angular resolution of a 640-pixel camera of 20-56 deg field of view, so
# objects have the pixel sizes of real 640 x 512 footage (the detector trains on them at native scale).
#   blendgen batch recipes/sim2real.yaml --count 48 --seed 0 -o out/sim2real/dataset
name: s2r
fps: 2                      # frames half a second apart: the flyers move between them
frames: 3
resolution: [320, 256]
scene:
  kind: field
  sun_elevation: {range: [8, 65]}
  sun_azimuth: {range: [0, 360]}
  ground_size: 3000
camera:
  fov: {range: [12, 30]}    # a 640-pixel camera of 24-60 deg, cropped to its central 320 pixels
  position: [0, 0, 1.5]
  rotation: [{range: [91, 104]}, 0, {range: [0, 360]}]   # level to 14 deg up, any heading
drones:
  - name: d1
    model: {choice: [camera_quad, large_quad, hexacopter, micro_quad, racer_250, random]}
    color: {choice: [[0.9, 0.9, 0.9], [0.12, 0.12, 0.12], [0.8, 0.1, 0.1], [0.5, 0.5, 0.5]]}
    flight:
      encounter:
        choice:             # a box of half-width `extent` around a point `distance` m along the view
          - {kind: random, distance: {range: [12, 25]}, lateral: {range: [-1, 1]}, height: {range: [-0.6, 0.6]}, extent: 0.6, speed: 2}
          - {kind: random, distance: {range: [25, 50]}, lateral: {range: [-2, 2]}, height: {range: [-1.2, 1.2]}, extent: 1.5, speed: 4}
          - {kind: random, distance: {range: [50, 110]}, lateral: {range: [-4, 4]}, height: {range: [-2.5, 2.5]}, extent: 3, speed: 6}
  - name: d2
    model: {choice: [camera_quad, large_quad, hexa_900, fixed_wing, random]}
    color: {choice: [[0.9, 0.9, 0.9], [0.12, 0.12, 0.12], [0.6, 0.6, 0.62]]}
    flight:
      encounter:
        choice:             # a box of half-width `extent` around a point `distance` m along the view
          - {kind: random, distance: {range: [12, 25]}, lateral: {range: [-1, 1]}, height: {range: [-0.6, 0.6]}, extent: 0.6, speed: 2}
          - {kind: random, distance: {range: [25, 50]}, lateral: {range: [-2, 2]}, height: {range: [-1.2, 1.2]}, extent: 1.5, speed: 4}
          - {kind: random, distance: {range: [50, 110]}, lateral: {range: [-4, 4]}, height: {range: [-2.5, 2.5]}, extent: 3, speed: 6}
  - name: d3
    model: {choice: [camera_quad, large_quad, hexacopter, random]}
    color: {choice: [[0.9, 0.9, 0.9], [0.12, 0.12, 0.12], [0.8, 0.1, 0.1]]}
    flight:
      encounter:
        choice:             # a box of half-width `extent` around a point `distance` m along the view
          - {kind: random, distance: {range: [12, 25]}, lateral: {range: [-1, 1]}, height: {range: [-0.6, 0.6]}, extent: 0.6, speed: 2}
          - {kind: random, distance: {range: [25, 50]}, lateral: {range: [-2, 2]}, height: {range: [-1.2, 1.2]}, extent: 1.5, speed: 4}
          - {kind: random, distance: {range: [50, 110]}, lateral: {range: [-4, 4]}, height: {range: [-2.5, 2.5]}, extent: 3, speed: 6}
birds:
  - name: b1
    model: {choice: [pigeon, gull, swallow, raptor, sparrow]}
    flight:
      encounter:
        choice:             # a box of half-width `extent` around a point `distance` m along the view
          - {kind: random, distance: {range: [12, 25]}, lateral: {range: [-1, 1]}, height: {range: [-0.6, 0.6]}, extent: 0.6, speed: 2}
          - {kind: random, distance: {range: [25, 50]}, lateral: {range: [-2, 2]}, height: {range: [-1.2, 1.2]}, extent: 1.5, speed: 4}
          - {kind: random, distance: {range: [50, 110]}, lateral: {range: [-4, 4]}, height: {range: [-2.5, 2.5]}, extent: 3, speed: 6}
  - name: b2
    model: {choice: [pigeon, gull, swallow, raptor, sparrow]}
    flight:
      encounter:
        choice:             # a box of half-width `extent` around a point `distance` m along the view
          - {kind: random, distance: {range: [12, 25]}, lateral: {range: [-1, 1]}, height: {range: [-0.6, 0.6]}, extent: 0.6, speed: 2}
          - {kind: random, distance: {range: [25, 50]}, lateral: {range: [-2, 2]}, height: {range: [-1.2, 1.2]}, extent: 1.5, speed: 4}
          - {kind: random, distance: {range: [50, 110]}, lateral: {range: [-4, 4]}, height: {range: [-2.5, 2.5]}, extent: 3, speed: 6}
render: {samples: 8}
outputs: {flow: false, backward_flow: false, depth: false, radial_depth: false, mot: false, visdrone: false,
          localisation: false, torchvision: false}
