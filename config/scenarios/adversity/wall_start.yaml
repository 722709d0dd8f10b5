# As wall_and_column, but the track starts with the Tello hovering 0.3 m in front of the wall, before
# the background model has learned the wall: until then the MAV cannot be told from the wall.
description: Tello starting 0.3 m from a wall, then past a column, Livox Horizon
seed: 31
sensor:
  model: horizon
  position: [0, 0, 0.5]
  rpy: [0, 6, 0]
scene:
  ground_z: 0.0
  boxes:
    - {center: [8.15, 0, 2], size: [0.3, 12, 4], reflectivity: 0.6}    # wall behind the flight line
    - {center: [4.6, -1.6, 1.5], size: [0.4, 0.4, 3], reflectivity: 0.5} # column the MAV brushes
target:
  model: tello
  reflectivity: 0.1
trajectory:
  type: waypoints
  # Along the wall 0.3 m in front of it, then towards the sensor and sideways 0.3 m in front of the
  # column's face (never behind it: occlusion is occlusion_column's subject).
  points: [[7.7, 3, 1.2], [7.7, -1.5, 1.3], [4.1, -0.9, 1.3], [4.1, -2.6, 1.2], [2.5, -2.6, 1.0]]
  speed: [1.2, 1.0, 0.6, 1.0]
  start_time: 1
