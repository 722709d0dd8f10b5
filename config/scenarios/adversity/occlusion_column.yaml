# The Tello crosses behind a wide column and is hidden from the lidar for about 2-3 s, then
# reappears on the other side: the loss must be declared, and the MAV re-acquired when it is back.
description: Tello hidden behind a column for ~2.5 s, Livox Horizon
seed: 37
sensor:
  model: horizon
  position: [0, 0, 0.5]
  rpy: [0, 6, 0]
scene:
  ground_z: 0.0
  boxes:
    - {center: [4, 0, 2], size: [0.8, 0.8, 4], reflectivity: 0.5}    # column between sensor and path
    - {center: [14, 0, 2], size: [0.3, 16, 4], reflectivity: 0.5}    # far wall
target:
  model: tello
  reflectivity: 0.1
trajectory:
  type: line
  from: [8, 4, 1.2]
  to: [8, -4, 1.2]
  speed: 0.8
  start_time: 1
