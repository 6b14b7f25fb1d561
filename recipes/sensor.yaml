# A camera like a real one: a drone and a gull against a bright sky, seen through the sensor model of
# docs/recipe.md, "Sensor". Auto exposure meters the sky and darkens the flyers against it, a wide lens
# vignettes, the sensor adds shot and read noise at ISO 800, and the final images are delivered as
# H.264 (video/sensor/final.mp4), decoded back into training/final/. Labels stay the clean render's.
name: sensor
seed: 11
fps: 30
frames: 24
resolution: [320, 240]

scene:
  kind: field
  time_of_day: 13

camera:
  fov: 90
  position: [0, -6, 1.2]
  rotation: [100, 0, 0]   # looking slightly up, the sky fills most of the view

drones:
  - name: quad
    model: camera_quad
    flight:
      encounter: {kind: crossing, distance: 8, speed: 5}

birds:
  - name: gull
    model: gull
    flight:
      points: [[3, 6, 5], [-3, 7, 5.5]]

render:
  samples: 16
  final:
    enabled: true
    shutter: 0.5
  sensor:
    enabled: true
    exposure: {mode: auto, metering: mean, target: 0.18, speed: 0.3}
    vignetting: {model: cos4}
    chromatic_aberration: [0.002, -0.002]
    noise: {full_well: 6000, iso: 800, read_noise: 3}
    white_balance: {temperature: 5500}
    defocus: {f_number: 2.8, focus_distance: 8}
    compression: {codec: h264, crf: 28}
