# Replay of the real motion-capture flight tello_track_1 seen by a Livox Horizon on a robot standing beside
# the flight area, 1 m up: the position keeps the whole flight within the Horizon's 25.1 deg vertical
# FoV (with 1.5 deg margins) at the shortest distances; the robot's keep-in-FoV yaw control follows
# the MAV in azimuth, the initial yaw points at the take-off position.
description: Real flight tello_track_1 replayed for a Livox Horizon beside the flight area
seed: 1
sensor:
  model: horizon
  position: [-4, 7, 1.0]
  rpy: [0, 5, 40]
scene:
  ground_z: -0.042
target:
  model: tello
  reflectivity: 0.1
trajectory:
  type: csv
  file: ../../../../shared/data/trajectories/tello_track_1.csv
