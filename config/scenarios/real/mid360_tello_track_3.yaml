# Replay of the real motion-capture flight tello_track_3 seen by a level Livox Mid-360 0.4 m up inside the
# flight area, placed so that the MAV flies around it and stays within the -7..52 deg vertical FoV.
description: Real flight tello_track_3 replayed for a Livox Mid-360 inside the flight area
seed: 1
sensor:
  model: mid360
  position: [0, 8, 0.4]
  rpy: [0, 0, 0]
scene:
  ground_z: -0.042
target:
  model: tello
  reflectivity: 0.1
trajectory:
  type: csv
  file: ../../../../shared/data/trajectories/tello_track_3.csv
