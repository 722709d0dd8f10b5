# Replay of the real motion-capture flight autel_track_2 (Autel EVO-class drone) seen by a Livox Avia at the
# dataset's lidar position (world origin), 0.4 m up (a lidar on a ground robot). Yaw and pitch keep the whole flight inside the FoV
# (largest minimum angular margin over the flight); the ground lies half the body height
# (0.11 m) below the resting height of the mocap position.
description: Real flight autel_track_2 replayed for a Livox Avia at the origin
seed: 1
sensor:
  model: avia
  position: [0, 0, 0.4]
  rpy: [0, -2, 50]
scene:
  ground_z: -0.01
target:
  model: box
  size: [0.4, 0.35, 0.11]
  reflectivity: 0.3
trajectory:
  type: csv
  file: ../../../../shared/data/trajectories/autel_track_2.csv
