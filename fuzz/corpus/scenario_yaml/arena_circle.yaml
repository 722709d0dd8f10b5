# The small flying arena: four revolutions of a horizontal circle close to the arena wall.
description: Four-revolution circle in a small arena near a wall, Livox Horizon
seed: 5
sensor:
  model: horizon
  position: [0, 0, 0.5]
  rpy: [0, 8, 0]
scene:
  ground_z: 0.0
  boxes:
    - {center: [6.3, 0, 1.5], size: [0.2, 8, 3], reflectivity: 0.6}    # wall behind the circle
    - {center: [3, 3.5, 1.5], size: [7, 0.2, 3], reflectivity: 0.6}    # side wall
    - {center: [5.6, -2.6, 0.6], size: [0.6, 0.6, 1.2], reflectivity: 0.3}   # shelf
target:
  model: tello
  reflectivity: 0.1
trajectory:
  type: circle
  center: [4, 0, 1.3]
  radius: 1.5
  speed: 1.0
  revolutions: 4
  start_time: 1
