# The Tello stands on the ground for 2 s at 6 m, takes off vertically and flies away: ground
# removal and the track must work with the MAV resting on the ground.
description: Tello standing on the ground then taking off, Livox Horizon
seed: 47
sensor:
  model: horizon
  position: [0, 0, 0.5]
  rpy: [0, 0, 0]
scene:
  ground_z: 0.0
target:
  model: tello
  reflectivity: 0.1
trajectory:
  type: waypoints
  points: [[6, 0, 0.0205], [6, 0, 1.2], [9, 2, 1.5], [5, 2, 1.0]]
  speed: [0.8, 1.2, 1.0]
  start_time: 2
