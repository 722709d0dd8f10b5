# A large open hall with columns: the Tello flies from 2 m to 17 m in front of the robot,
# speeding up and slowing down between waypoints; a person walks across the hall.
description: Open hall with columns, Livox Horizon, waypoint flight 2-17 m with speed changes
seed: 23
sensor:
  model: horizon
  position: [0, 0, 0.5]
  rpy: [0, 8, 0]
scene:
  ground_z: 0.0
  ground_reflectivity: 0.25
  boxes:
    - {center: [6, 4, 3], size: [0.5, 0.5, 6], reflectivity: 0.5}
    - {center: [6, -4, 3], size: [0.5, 0.5, 6], reflectivity: 0.5}
    - {center: [12, 4, 3], size: [0.5, 0.5, 6], reflectivity: 0.5}
    - {center: [12, -4, 3], size: [0.5, 0.5, 6], reflectivity: 0.5}
    - {center: [18, 4, 3], size: [0.5, 0.5, 6], reflectivity: 0.5}
    - {center: [18, -4, 3], size: [0.5, 0.5, 6], reflectivity: 0.5}
    - {center: [25, 0, 3], size: [0.3, 24, 6], reflectivity: 0.4}     # far wall
    - {center: [11, 12, 3], size: [30, 0.3, 6], reflectivity: 0.4}    # side walls
    - {center: [11, -12, 3], size: [30, 0.3, 6], reflectivity: 0.4}
    - {center: [9, -6.5, 0.4], size: [1.2, 0.8, 0.8], yaw: 30, reflectivity: 0.3}   # crate
target:
  model: tello
  reflectivity: 0.1
trajectory:
  type: waypoints
  points: [[2, 0, 0.9], [6, 1, 1.4], [10, -1, 1.8], [14, 0.5, 1.6], [17, 0, 1.5]]
  speed: [0.8, 2.0, 1.0, 2.5]
  accel: 1.5
  start_time: 1
distractors:
  - model: person
    height: 1.75
    reflectivity: 0.4
    trajectory: {type: line, from: [14, -8, 0.875], to: [14, 8, 0.875], speed: 1.2, start_time: 4}
