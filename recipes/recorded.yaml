# A recorded flight path from CSV (time, x, y, z, yaw; 10 Hz), resampled to 24 fps: positions at the
# frames are the CSV's linear interpolation, and the yaw column turns the drone.
name: recorded
seed: 8
fps: 24
frames: 72
scene: {kind: field}
camera:
  fov: 60
  position: [0, 0, 1.5]
  look_at: [0, 10, 1.5]
drones:
  - name: logged
    flight:
      csv: ../trajectories/recorded_flight.csv
      offset: [0, 0, 0]      # the file is written for an observer at (0, 0, 1.5) looking along +y
render: {samples: 8}
