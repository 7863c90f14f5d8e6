planes:
  distance_threshold_m: 0.05
  method: MSAC
  seed: 7
solver:
  fixed: {z_m: true, time_offset_s: false}
  prior:
    x_m: {enabled: true, value_m: 0.1, sigma_m: 0.02}
  loss: cauchy
max_outer_iterations: 3
beam_groups: 2
