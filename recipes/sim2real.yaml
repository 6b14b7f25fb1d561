# The sim-to-real benchmark's training set (benchmarks/sim2real.py, docs/sim2real.md), the variant that
# scored best on real footage (v9): drones and birds seen from the ground against the sky, as surveillance
# cameras see them, eight drones and four birds a frame. Domain-randomised: worlds (tree-lined landscapes
# under clouds, fields, HDRI skies; clear air or light haze), sun, camera pointing and focal length, the
# airframes of real footage (F450, Phantom-, Mavic-, Matrice-class, toy quads) in real colours, bird species
# with dark plumage, drones 12-110 m away (about 4-60 px), birds 20-250 m (about 2-15 px), and a real
# camera: a short shutter, auto exposure on the bright sky (backlit flyers come out dark), vignetting, shot
# and read noise, white balance, a picture style's saturation, JPEG. Frames are 320 x 256 at the angular
# resolution of a 640-pixel camera of 24-60 deg, so objects have the pixel sizes of real 640 x 512 footage
# (the detector trains on them at native scale).
#   blendgen batch recipes/sim2real.yaml --count 24 --seed 0 -o out/sim2real/dataset
name: s2r
fps: 2                      # frames half a second apart: the flyers move between them
frames: 3
resolution: [320, 256]
scene:
  choice:                   # the worlds of real drone footage: tree lines, fields, hills, clouds, haze
    - kind: landscape
      time_of_day: {range: [7.5, 17.5]}
      ground: {choice: [field, grass, meadow, soil]}
      relief: {range: [5, 60]}
      trees:
        - {species: leafless, layout: line, count: 60, distance: {range: [80, 200]}, azimuth: {range: [0, 360]}, length: 600, depth: 8, height: [10, 20]}
        - {species: {choice: [leafless, conifer, broadleaf]}, layout: forest, count: 300, distance: {range: [150, 400]}, azimuth: {range: [0, 360]}, length: 1000, depth: 150}
        - {species: leafless, layout: scattered, count: 25, distance: 50, depth: 250, height: [8, 16]}
      clouds: {cover: {range: [0, 0.9]}, kind: {choice: [cumulus, stratocumulus, cirrus, overcast]}}
      haze: {choice: [{visibility: null}, {visibility: {range: [20000, 80000]}, color: [0.62, 0.72, 0.88]}]}
    - kind: field
      sun_elevation: {range: [8, 65]}
      sun_azimuth: {range: [0, 360]}
      ground_size: 3000
      clouds: {cover: {range: [0, 0.8]}, kind: {choice: [cumulus, stratocumulus, cirrus]}}
      haze: {choice: [{visibility: null}, {visibility: {range: [20000, 80000]}, color: [0.62, 0.72, 0.88]}]}
    - {kind: field, hdri: {choice: [forest, sunrise, sunset]}, hdri_rotation: {range: [0, 360]}, ground_size: 3000}
camera:
  fov: {range: [12, 30]}    # a 640-pixel camera of 24-60 deg, cropped to its central 320 pixels
  position: [0, 0, 1.5]
  rotation: [{range: [91, 104]}, 0, {range: [0, 360]}]   # level to 14 deg up, any heading
drones:
  - name: d1
    model: &small_frames {choice: [f450, f450, camera_quad, mavic, hubsan_x4, large_quad, random]}
    color: &small_colors {choice: [[0.9, 0.9, 0.9], [0.05, 0.05, 0.05], [0.3, 0.3, 0.32], [0.8, 0.1, 0.1]]}
    accent: &small_accents {choice: [[0.9, 0.9, 0.9], [0.75, 0.08, 0.06], [0.04, 0.04, 0.04], [0.3, 0.3, 0.3]]}
    material: &finishes {choice: [plastic, matte, carbon]}
    flight:
      encounter: &drone_flight
        choice:             # a box of half-width `extent` around a point `distance` m along the view
          - {kind: random, distance: {range: [12, 25]}, lateral: {range: [-1, 1]}, height: {range: [-0.6, 0.6]}, extent: 0.6, speed: 2}
          - {kind: random, distance: {range: [25, 50]}, lateral: {range: [-2, 2]}, height: {range: [-1.2, 1.2]}, extent: 1.5, speed: 4}
          - {kind: random, distance: {range: [50, 110]}, lateral: {range: [-4, 4]}, height: {range: [-2.5, 2.5]}, extent: 3, speed: 6}
  - name: d2
    model: &large_frames {choice: [f450, camera_quad, matrice, hexa_900, mavic, fixed_wing, random]}
    color: &large_colors {choice: [[0.9, 0.9, 0.9], [0.05, 0.05, 0.05], [0.3, 0.3, 0.32]]}
    accent: &large_accents {choice: [[0.9, 0.9, 0.9], [0.75, 0.08, 0.06], [0.04, 0.04, 0.04]]}
    material: *finishes
    flight: {encounter: *drone_flight}
  - name: d3
    model: {choice: [f450, camera_quad, mavic, matrice, hexacopter, random]}
    color: {choice: [[0.9, 0.9, 0.9], [0.05, 0.05, 0.05], [0.8, 0.1, 0.1]]}
    accent: {choice: [[0.9, 0.9, 0.9], [0.75, 0.08, 0.06], [0.04, 0.04, 0.04]]}
    flight: {encounter: *drone_flight}
  - {name: d4, model: *small_frames, color: *small_colors, accent: *small_accents, material: *finishes, flight: {encounter: *drone_flight}}
  - {name: d5, model: *large_frames, color: *large_colors, accent: *large_accents, material: *finishes, flight: {encounter: *drone_flight}}
  - {name: d6, model: *small_frames, color: *small_colors, accent: *small_accents, material: *finishes, flight: {encounter: *drone_flight}}
  - {name: d7, model: *large_frames, color: *large_colors, accent: *large_accents, material: *finishes, flight: {encounter: *drone_flight}}
  - {name: d8, model: *small_frames, color: *small_colors, accent: *small_accents, material: *finishes, flight: {encounter: *drone_flight}}
birds:
  - name: b1
    model: &bird_species {choice: [pigeon, gull, swallow, raptor, sparrow]}
    color: &plumage {choice: [null, [0.03, 0.03, 0.035], [0.08, 0.08, 0.09], [0.2, 0.17, 0.14]]}  # crows, jackdaws, starlings
    flight:
      encounter: &bird_flight
        choice:             # birds as far as real footage's: about 2-15 px
          - {kind: random, distance: {range: [20, 50]}, lateral: {range: [-2, 2]}, height: {range: [-1.2, 1.2]}, extent: 1.5, speed: 4}
          - {kind: random, distance: {range: [50, 120]}, lateral: {range: [-4, 4]}, height: {range: [-2.5, 2.5]}, extent: 3, speed: 6}
          - {kind: random, distance: {range: [120, 250]}, lateral: {range: [-8, 8]}, height: {range: [-5, 5]}, extent: 6, speed: 8}
  - {name: b2, model: *bird_species, color: *plumage, flight: {encounter: *bird_flight}}
  - {name: b3, model: *bird_species, color: *plumage, flight: {encounter: *bird_flight}}
  - {name: b4, model: *bird_species, color: *plumage, flight: {encounter: *bird_flight}}
render:
  samples: 8
  view_transform: {choice: [Standard, AgX, Filmic]}
  final: {enabled: true, shutter: {range: [0.02, 0.07]}, exposure_jitter: 0.2}  # 1/100 to 1/30 s at 2 fps: propellers blur into discs
  sensor:                   # a surveillance camera: auto exposure on the bright sky (backlit flyers come out dark)
    enabled: true
    exposure: {mode: auto, metering: mean, target: {range: [0.25, 0.45]}, speed: 0.5}
    vignetting: {model: cos4}
    noise: {full_well: {range: [30000, 80000]}, iso: {choice: [100, 200]}, read_noise: 2}
    white_balance: {temperature: {range: [4300, 6500]}}   # below daylight's 6500 K: the bluer skies of real footage
    saturation: {range: [1.1, 1.6]}  # the picture style of consumer and surveillance cameras
    compression: {codec: jpeg, quality: {range: [70, 95]}}
outputs: {flow: false, backward_flow: false, depth: false, radial_depth: false, mot: false, visdrone: false,
          localisation: false, torchvision: false}
