segmentation:
  max_heading_deviation_deg: 5
  max_heading_rate_degps: 3
  max_height_deviation_m: 2
  max_vertical_rate_mps: 0.5
  min_speed_mps: 1
  min_duration_s: 5
  rate_window_s: 1
  trim_s: 0.5
line_cloud:
  voxel_size_m: 0.20000000000000001
  min_range_m: 1
  max_range_m: 200
  max_points: 2000000
planes:
  method: RANSAC
  distance_threshold_m: 0.070000000000000007
  max_iterations: 500
  min_points: 30
  max_planes: 40
  voxel_size_m: 0.40000000000000002
  cluster_tolerance_m: 0.80000000000000004
  min_extent_m: 2
  max_rms_m: 0.050000000000000003
  seed: 12345
  stop_fraction: 0.02
  max_failed_attempts: 12
association:
  max_normal_angle_deg: 3
  max_distance_m: 0.5
  extent_margin_m: 2
  min_lines_per_group: 2
sampling:
  max_points_per_plane: 400
  min_point_spacing_m: 0
  turn_points: true
  turn_max_duration_s: 30
  turn_max_distance_m: 0
solver:
  loss: huber
  loss_scale_m: 0.050000000000000003
  fixed:
    roll_deg: false
    pitch_deg: false
    yaw_deg: false
    x_m: false
    y_m: false
    z_m: false
    time_offset_s: false
  prior:
    x_m:
      enabled: false
      value_m: 0
      sigma_m: 0.01
    y_m:
      enabled: false
      value_m: 0
      sigma_m: 0.01
    z_m:
      enabled: false
      value_m: 0
      sigma_m: 0.01
    time_offset_s:
      enabled: false
      value_s: 0
      sigma_s: 0.01
  time_offset_range_s: 0.050000000000000003
  max_sigma_time_offset_s: 0.002
  trajectory_correction: false
  trajectory_sigma_m: 0.029999999999999999
  trajectory_correlation_time_s: 60
  trajectory_knot_spacing_s: 10
  max_iterations: 50
  function_tolerance: 1e-10
  parameter_tolerance: 1e-10
  num_threads: 1
  cluster_duration_s: 2
  jackknife: true
  jackknife_min_blocks: 20
  max_sigma_angle_deg: 0.02
  max_sigma_lever_m: 0.029999999999999999
  max_correlation: 0.97999999999999998
  point_sigma_m: 0.02
  outlier_rejection_sigma: 4
  outlier_floor_m: 0.029999999999999999
  stabilizing_sigma_deg: 5
  stabilizing_sigma_m: 0.20000000000000001
  ins_sigma_roll_pitch_deg: 0.0050000000000000001
  ins_sigma_heading_deg: 0.01
max_outer_iterations: 6
outer_tolerance_deg: 0.00020000000000000001
outer_tolerance_m: 0.00020000000000000001
outer_tolerance_sigma: 1.5
initial_association_factor: 4
initial_detection_factor: 4
beam_groups: 4
beam_group_rounds: 1
split_groups_count_flight_lines: true
