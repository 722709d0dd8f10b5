# Replay of the real motion-capture flight holybro_track_1 seen by a Livox Horizon on a robot standing beside
# the flight area, 1 m up: the position keeps the whole flight within the Horizon's 25.1 deg vertical
# FoV (with 1.5 deg margins) at the shortest distances; the robot's keep-in-FoV yaw control follows
# the MAV in azimuth, the initial yaw points at the take-off position.
description: Real flight holybro_track_1 replayed for a Livox Horizon beside the flight area
seed: 1
sensor:
  model: horizon
  position: [-3, 8, 1.0]
  rpy: [0, 5, 39]
scene:
  ground_z: 0.05
target:
  model: box
  size: [0.5, 0.5, 0.3]
  reflectivity: 0.3
trajectory:
  type: csv
  file: ../../../../shared/data/trajectories/holybro_track_1.csv
