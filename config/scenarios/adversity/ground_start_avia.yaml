# A 0.5 m drone resting on the ground 13.6 m in front of a Livox Avia takes off and flies a loop
# 9-20 m out. Without a known ground height, the ground returns around a MAV on the ground are as
# near the start as its own: the ground must come from the scene (tracker/ground_plane.hpp).
description: 0.5 m drone starting on the ground 13.6 m out, Livox Avia
seed: 53
sensor:
  model: avia
  position: [0, 0, 0.5]
  rpy: [0, 4, 0]
scene:
  ground_z: 0.0
target:
  model: box
  size: [0.5, 0.5, 0.15]
  reflectivity: 0.3
trajectory:
  type: waypoints
  points: [[13.6, 0.5, 0.075], [13.6, 0.5, 2.0], [18, 3, 3.0], [20, -2, 2.5], [14, -4, 1.5], [9, -1, 1.2], [12, 3, 2.0], [13.6, 0.5, 0.075]]
  speed: [0.8, 1.5, 1.2, 1.5, 1.0, 1.2, 0.8]
  start_time: 3
