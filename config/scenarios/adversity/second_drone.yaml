# A second, larger drone (0.5 m box) crosses 0.6 m from the Tello: no identity switch.
description: Larger drone crossing near the Tello, Livox Horizon
seed: 43
sensor:
  model: horizon
  position: [0, 0, 0.5]
  rpy: [0, 6, 0]
scene:
  ground_z: 0.0
target:
  model: tello
  reflectivity: 0.1
trajectory:
  type: line
  from: [7, -2, 1.4]
  to: [7, 2, 1.4]
  speed: 0.6
  start_time: 1
distractors:
  - model: box
    size: [0.5, 0.5, 0.2]
    reflectivity: 0.3
    trajectory: {type: line, from: [7.6, 4, 1.6], to: [7.6, -4, 1.6], speed: 1.2, start_time: 2}
