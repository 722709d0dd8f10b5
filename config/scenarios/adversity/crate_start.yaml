# A dark 0.54 m drone starts 16 m out, hidden behind a 1 m crate, and comes into view about 2 s
# later. The track is lost before then, and its search region grows to the crate within 1.5 s:
# the static-scene model must know the crate by the time the region reaches it, or the parts of
# it a frame covers are MAV-sized and the search takes them for the drone.
description: Large drone starting hidden behind a crate, Livox Horizon
seed: 716
sensor:
  model: horizon
  position: [0, 0, 0.55]
  rpy: [0, 4.7, 0]
scene:
  ground_z: 0.0
  ground_reflectivity: 0.2
  boxes:
    - {center: [6.8, 2.6, 0.5], size: [1.0, 0.75, 1.0], yaw: 21, reflectivity: 0.3}   # crate
    - {center: [24.5, 5.8, 2.5], size: [0.3, 14, 5], yaw: 13, reflectivity: 0.25}    # far wall
target:
  model: box
  size: [0.54, 0.52, 0.22]
  reflectivity: 0.11
trajectory:
  type: waypoints
  points: [[15.2, 6.3, 1.0], [16.2, 3.5, 0.5], [11.7, 4.0, 3.3]]
  speed: [1.9, 1.0]
  accel: 2.0
  start_time: 1
