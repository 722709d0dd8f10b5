mode: fixed
fixed_hz: 20
sensor: avia
streams:
  hf: {min_points: 5}
