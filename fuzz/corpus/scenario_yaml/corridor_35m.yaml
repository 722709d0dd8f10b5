# A 35 m indoor corridor: the Tello takes off near the ground robot and flies away along the
# corridor axis, as in the distance experiments of the paper.
description: Tello flying away along a 35 m corridor, Livox Horizon on the ground robot
seed: 11
duration: 26
sensor:
  model: horizon
  position: [0, 0, 0.4]
  rpy: [0, 5, 0]
  range_noise: 0.02
scene:
  ground_z: 0.0
  ground_reflectivity: 0.2
  boxes:
    - {center: [17.5, 1.3, 1.5], size: [36, 0.2, 3.0], reflectivity: 0.6}    # left wall
    - {center: [17.5, -1.3, 1.5], size: [36, 0.2, 3.0], reflectivity: 0.6}   # right wall
    - {center: [17.5, 0, 3.05], size: [36, 2.8, 0.1], reflectivity: 0.7}     # ceiling
    - {center: [35.6, 0, 1.5], size: [0.2, 2.8, 3.0], reflectivity: 0.5}     # end wall
    - {center: [-0.6, 0, 1.5], size: [0.2, 2.8, 3.0], reflectivity: 0.5}     # wall behind the robot
    - {center: [12, 1.05, 0.5], size: [0.5, 0.3, 1.0], reflectivity: 0.3}    # cabinet
target:
  model: tello
  reflectivity: 0.1
trajectory:
  type: line
  from: [3, 0, 1.0]
  to: [33, 0.2, 1.5]
  speed: 1.5
  start_time: 2
