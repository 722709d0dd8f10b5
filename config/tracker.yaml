# mavtrack tracker configuration: every key with its built-in default (docs/TRACKER.md explains
# each choice). All keys are optional; a file only needs the ones it changes.

target:
  size: [0.098, 0.0925, 0.041]   # full extents (m): DJI Tello
  reflectivity: 0.3              # assumed Lambertian reflectivity, only matters near the range limit
  fill: 0.62                     # solid fraction of the yaw-averaged side view (Tello body + guard rings)

sensor:
  model: horizon                 # horizon | avia | mid40 | mid70 | mid360 | tele15
  position: [0.0, 0.0, 0.0]      # mounting, world frame (m)
  roll_deg: 0.0
  pitch_deg: 0.0                 # > 0 looks up
  yaw_deg: 0.0
  range_noise: null              # 1-sigma range noise (m); null = data sheet
  ground_z: null                 # world ground height (m); null = plane fitted to the static scene's first returns
  ground_survey_s: 1.0           # s of returns surveyed for that plane at the start (the output starts this much later)

mode: adaptive                   # adaptive | fixed (the paper's single-rate baseline)
fixed_hz: 10.0                   # frame rate in fixed mode

streams:
  hf:                            # fine-grained: the paper's >= 4 points at high speed
    min_integration_s: 0.010
    max_integration_s: 0.050
    min_points: 4
  mf:                            # persistent: the paper's >= 20 points at medium frequency
    min_integration_s: 0.050
    max_integration_s: 0.200
    min_points: 20
  lf_window_s: 2.0               # validation window (1-5 s)
  lf_period_s: 1.0               # validate about once per second
  density_safety: 1.5            # expected count must reach min_points x this (Poisson scatter)
  blur_fraction: 0.5             # HF: speed x I below this fraction of the MAV's smaller horizontal size

extraction:
  gate_sigma: 3.0                # gate: 3 position sigmas + half diagonal + margin
  gate_margin: 0.05              # m
  gate_max_radius: 1.0           # m; gate cap while tracking
  min_cluster_points: 1          # fewest points of a MAV-sized cluster a frame is accepted with (covariance = whole MAV)
  nis_gate: 16.27                # innovation test, chi-square 3 dof at 99.9 %
  motion_compensation: true      # points moved to the frame's mean time with the velocity
  surface_bias_correction: true  # centroid shifted by the hidden half depth along the line of sight
  ground_margin_sigma: 3.0       # ground removal margin in ground-point z-noise sigmas (>= 1 cm)

fusion:
  accel_psd: 1.0                 # white-acceleration spectral density (m^2/s^3): a^2 dt, a = 3 m/s^2, dt = 0.1 s
  measurement_floor: 0.01        # unmodelled centroid shape error, 1 sigma (m)
  flat_coverage: true            # dense frame covering part of the MAV: centre anywhere its outline fits around the span
  fixed_lag_s: 0.25              # out-of-order window (> the longest MF frame)
  initial_pos_sigma: 0.05        # uncertainty of the initial position (m)
  initial_vel_sigma: 1.0         # uncertainty of the initial velocity (m/s)

track:
  coast_after_s: 0.25            # tracking -> coasting without a measurement for this long
  lost_after_s: 1.0              # -> lost without a measurement for this long ...
  lost_pos_sigma: 0.33           # ... or when the position sigma exceeds this (3 sigma = gate cap)
  max_speed: 8.0                 # m/s, DJI Tello top speed: bounds the search region of a lost track
  max_accel: 5.0                 # m/s^2, ~0.5 g: the search region also holds 0.5 a t^2 around the prediction

validator:
  voxel_size: 0.1
  corridor_margin: 0.25
  iou_threshold: 0.25
  dimension_tolerance: 2.0
  min_states: 5
  min_expected: 0.5
  min_dimension_points: 10
  demote_after: 3                # a track failing this many windows in a row is lost and searched for anew (0: never)

fov:
  enabled: true
  max_rate: 0.8                  # rad/s
  max_accel: 1.5                 # rad/s^2
  margin_deg: 10
  gain: 2.0                      # 1/s
  lookahead_s: 0.3
  deadband_deg: 5

background:                      # static-scene model: walls, columns and floor are not searched for the MAV
  enabled: true                  # valid while the robot stands or only turns about the sensor
  cell_deg: 0.25                 # world azimuth x elevation grid resolution
  min_el_deg: -60.0
  max_el_deg: 60.0
  learn_margin: 2.5              # m around the search region learned from every return (1 in 32 beyond)
  exclusion: 0.1                 # m beyond the MAV's half diagonal around the track: never learned
  forget_s: 5.0                  # a surface unseen this long gives way to a nearer one
  min_static_s: 1.0              # a surface is background once seen over this long
  range_tolerance: 0.08          # m, plus 3 sigma of point noise
  mixed_depth: 0.45              # m: pulse length; returns this close in front of a surface may be mixed with it
  mixed_correction: true         # such a return moves to the middle of the depths the MAV can have (not for the ground)

acquisition:                     # automatic start (--init auto): a moving object of the MAV's size
  window_s: 0.1                  # clustering window
  max_range: 40.0                # m from the sensor searched
  min_points: 2                  # fewest returns of a candidate in one window
  size_tolerance: 0.05           # m beyond the MAV's half diagonal (plus 3 sigma noise), blur removed
  max_count_ratio: 5.0           # more returns than this x the density model's count: a larger object
  confirm_detections: 6          # detections needed (the newest 16 are kept) ...
  min_travel: 0.25               # m ... spanning at least this ...
  max_residual: 0.08             # m ... on a constant-velocity path within this RMS (+ a quarter diagonal)
  max_gap_s: 0.4                 # a candidate unseen this long is dropped

input:                           # checks every point passes before the tracker (docs/RELIABILITY.md, point times)
  reorder_window_s: 0.01         # points this much out of time order are put back in order; the track lags by this
  confirm_points: 64             # points that must continue a jump in time before it is believed (fewer: a spike)
  max_rejected_fraction: 0.001   # more points rejected than this: the run is an error (track exits 2)
