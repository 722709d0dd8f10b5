# Replay of the real motion-capture flight autel_track_2 seen by a Livox Horizon on a robot standing beside
# the flight area, 1 m up: the position keeps the whole flight within the Horizon's 25.1 deg vertical
# FoV (with 1.5 deg margins) at the shortest distances; the robot's keep-in-FoV yaw control follows
# the MAV in azimuth, the initial yaw points at the take-off position.
description: Real flight autel_track_2 replayed for a Livox Horizon beside the flight area
seed: 1
sensor:
  model: horizon
  position: [-3, 8, 1.0]
  rpy: [0, 4, 39]
scene:
  ground_z: -0.01
target:
  model: box
  size: [0.4, 0.35, 0.11]
  reflectivity: 0.3
trajectory:
  type: csv
  file: ../../../../shared/data/trajectories/autel_track_2.csv
