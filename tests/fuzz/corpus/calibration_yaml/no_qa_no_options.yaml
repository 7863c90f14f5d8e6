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
