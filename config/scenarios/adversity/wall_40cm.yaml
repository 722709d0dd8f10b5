# wall_and_column with the flight line 0.4 m in front of the wall: at the edge of the pulse length,
# where some echoes mix and the MAV's own returns are flagged as possibly mixed too.
description: Tello 0.4 m from a wall and past a column, Livox Horizon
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
  # From 1.5 m in front of the wall to 0.3 m in front of it, along it, then towards the sensor and
  # sideways 0.3 m in front of the column's face (never behind it: occlusion is occlusion_column's
  # subject). wall_start.yaml starts at the wall instead.
  points: [[6.2, 3.5, 1.2], [7.6, 3, 1.2], [7.6, -1.5, 1.3], [4.1, -0.9, 1.3], [4.1, -2.6, 1.2], [2.5, -2.6, 1.0]]
  speed: [1.0, 1.2, 1.0, 0.6, 1.0]
  start_time: 1
