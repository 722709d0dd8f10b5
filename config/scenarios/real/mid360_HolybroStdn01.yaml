# Replay of the real motion-capture flight HolybroStdn01 seen by a level Livox Mid-360 0.4 m up inside the
# flight area, placed so that the MAV flies around it and stays within the -7..52 deg vertical FoV.
description: Real flight HolybroStdn01 replayed for a Livox Mid-360 inside the flight area
seed: 1
sensor:
  model: mid360
  position: [2, 2, 0.4]
  rpy: [0, 0, 0]
scene:
  ground_z: 0.05
target:
  model: box
  size: [0.5, 0.5, 0.3]
  reflectivity: 0.3
trajectory:
  type: csv
  file: ../../../../shared/data/trajectories/HolybroStdn01.csv
