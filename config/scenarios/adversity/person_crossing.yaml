# A person walks across right under and beside the Tello while it hovers and moves slowly: the
# track must stay on the MAV (the person is not MAV-sized).
description: Walking person crossing under the Tello, Livox Horizon
seed: 41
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
  type: waypoints
  points: [[6, 1, 1.9], [6, -1, 1.9], [7, -1, 1.7], [7, 1, 1.7]]
  speed: [0.5, 0.5, 0.5]
  start_time: 1
distractors:
  - model: person
    height: 1.75
    reflectivity: 0.4
    trajectory: {type: line, from: [6.3, -6, 0.875], to: [6.3, 6, 0.875], speed: 1.3, start_time: 2}
  - model: person
    height: 1.7
    reflectivity: 0.3
    trajectory: {type: line, from: [7.5, 6, 0.85], to: [7.5, -6, 0.85], speed: 1.0, start_time: 5}
