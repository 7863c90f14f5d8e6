boresight_calibration: 1
software_version: 0.1.0
flight: demo
convention: "body_from_lidar: p_body = R_body_from_lidar * p_lidar + lever_arm_body. Body frame x forward, y right, z down; lidar frame x right, y forward, z up (Velodyne). R_body_from_lidar = Rz(yaw) * Ry(pitch) * Rx(roll), angles in degrees; lever arm in metres in the body frame."
body_from_lidar:
  roll_deg: 88.8003666814
  pitch_deg: 1.39747320631
  yaw_deg: 91.1009906232
  x_m: 0.0794583239735
  y_m: 0.0523998571742
  z_m: 0.142848262317
  quaternion_wxyz: [0.506383437756, 0.48370580635, 0.505533179621, 0.504024514455]
  sigma:
    roll_deg: 0.0041206778136
    pitch_deg: 0.00214811508224
    yaw_deg: 0.00410519991894
    x_m: 0.00261868712718
    y_m: 0.00108949474562
    z_m: 0.0119167699852
  determined:
    roll_deg: true
    pitch_deg: true
    yaw_deg: true
    x_m: true
    y_m: true
    z_m: true
  fixed:
    roll_deg: false
    pitch_deg: false
    yaw_deg: false
    x_m: false
    y_m: false
    z_m: false
time:
  lidar_time_offset_s: 5.10927701178e-06
  sigma_s: 3.14483173737e-05
  determined: true
  fixed: false
  initial_lidar_time_offset_s: 0
  correlation_with_x_m: 0.00140683385062
correlation:
  - [1, -0.0276441847561, -0.0288209605196, -0.811214786303, 0.00536577537904, -0.169651270832]
  - [-0.0276441847561, 1, -0.00134731215178, 0.0306436959755, -0.261121351854, 0.00529193175737]
  - [-0.0288209605196, -0.00134731215178, 1, 0.0371370565994, 0.00959761327049, -0.245850467183]
  - [-0.811214786303, 0.0306436959755, 0.0371370565994, 1, -0.00938331240472, 0.307839601801]
  - [0.00536577537904, -0.261121351854, 0.00959761327049, -0.00938331240472, 1, -0.00745495974173]
  - [-0.169651270832, 0.00529193175737, -0.245850467183, 0.307839601801, -0.00745495974173, 1]
observability:
  condition_number: 35.8133274214
  advice:
    []
initial_body_from_lidar:
  roll_deg: 90
  pitch_deg: 0
  yaw_deg: 90
  x_m: 0.05
  y_m: 0.02
  z_m: 0.12
qa:
  rounds: 4
  points: 56127
  outliers_left_out: 110
  outlier_limit_m: 0.0894670449854
  planes: 35
  lines: 4
  sigma0_m: 0.0227140175663
  residuals_before_m:
    count: 56237
    rms: 0.0239437006938
    q0: 6.2095998743e-07
    q1: 0.00704877581001
    median: 0.0151578782208
    q3: 0.0263578056619
    q4: 0.223398593629
  residuals_after_m:
    count: 56127
    rms: 0.0231375314735
    q0: 5.08930971921e-07
    q1: 0.00701156234438
    median: 0.0150490834176
    q3: 0.0261148739326
    q4: 0.0892439713288
  trajectory_correction:
    []
history:
  - round: 0
    cost: 118.921160041
    solver_iterations: 114
    planes_detected: 483
    groups: 36
    points: 48597
    residual_rms_m: 0.106242776818
    residual_median_m: 0.0270542236721
    roll_deg: 88.8540317708
    pitch_deg: 1.41002148159
    yaw_deg: 91.0966613388
    x_m: 0.05
    y_m: 0.02
    z_m: 0.12
    lidar_time_offset_s: 0
  - round: 1
    cost: 6.6618738509
    solver_iterations: 21
    planes_detected: 142
    groups: 33
    points: 28405
    residual_rms_m: 0.0217369023807
    residual_median_m: 0.0136648208852
    roll_deg: 88.7996920866
    pitch_deg: 1.39849664617
    yaw_deg: 91.1047160845
    x_m: 0.0803360435206
    y_m: 0.0527755050657
    z_m: 0.118687328317
    lidar_time_offset_s: 0
  - round: 2
    cost: 7.73510633329
    solver_iterations: 29
    planes_detected: 142
    groups: 35
    points: 32092
    residual_rms_m: 0.0220487027078
    residual_median_m: 0.0140306520343
    roll_deg: 88.7947000344
    pitch_deg: 1.39944201726
    yaw_deg: 91.1023436687
    x_m: 0.0832664425633
    y_m: 0.0522201692899
    z_m: 0.140914868017
    lidar_time_offset_s: 0
  - round: 3
    cost: 14.8901979161
    solver_iterations: 16
    planes_detected: 145
    groups: 35
    points: 56127
    residual_rms_m: 0.0231375314735
    residual_median_m: 0.0150490834176
    roll_deg: 88.8003666814
    pitch_deg: 1.39747320631
    yaw_deg: 91.1009906232
    x_m: 0.0794583239735
    y_m: 0.0523998571742
    z_m: 0.142848262317
    lidar_time_offset_s: 5.10927701178e-06
line_pairs:
  - {line_a: 0, line_b: 1, shared_groups: 22, separation_before_m: 1.32095217889, separation_after_m: 0.00726965599753}
  - {line_a: 0, line_b: 2, shared_groups: 21, separation_before_m: 1.04601126721, separation_after_m: 0.0233354835387}
  - {line_a: 0, line_b: 3, shared_groups: 12, separation_before_m: 0.924177522471, separation_after_m: 0.0224456955033}
  - {line_a: 1, line_b: 2, shared_groups: 18, separation_before_m: 0.861434350182, separation_after_m: 0.00976829032241}
  - {line_a: 1, line_b: 3, shared_groups: 14, separation_before_m: 0.864073063719, separation_after_m: 0.00551334919562}
  - {line_a: 2, line_b: 3, shared_groups: 15, separation_before_m: 1.40509807912, separation_after_m: 0.00979102375966}
lines:
  - {id: 0, begin_time_gps_sow: 123617.5, end_time_gps_sow: 123626.05, heading_deg: 79.9999252409, height_m: 185.000952385, point_count: 896229}
  - {id: 1, begin_time_gps_sow: 123631.09, end_time_gps_sow: 123638.19, heading_deg: -99.9999897219, height_m: 184.999365762, point_count: 790548}
  - {id: 2, begin_time_gps_sow: 123651.17, end_time_gps_sow: 123658.27, heading_deg: 169.999631628, height_m: 197.50145281, point_count: 697064}
  - {id: 3, begin_time_gps_sow: 123667.795, end_time_gps_sow: 123676.345, heading_deg: 80.000455939, height_m: 209.999433335, point_count: 682146}
inputs:
  - role: manifest
    path: /data/flights/demo/flight.yaml
    size_bytes: 362
    sha256: 1d55d875c51e502dab64cce824e12fd7b464ecfa5815614a6fd985f2d3757fec
  - role: lidar
    path: /data/flights/demo/lidar.pcap
    size_bytes: 59941272
    sha256: 7daa5ab24727d53f6d5ae995ff74307b4aa0067a627142e5b13859189fce1d10
  - role: trajectory
    path: /data/flights/demo/trajectory.out
    size_bytes: 1627920
    sha256: f849f2e7ba31f510d0004b90010d110673fd22f1d02fc0deac5b8e81c03149ab
options:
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
