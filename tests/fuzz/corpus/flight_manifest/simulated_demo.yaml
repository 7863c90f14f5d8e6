boresight_flight: 1
name: "demo"
lidar:
  path: lidar.pcap
  format: velodyne-pcap
  model: VLP-16
  calibration_xml: ""
  return_mode: strongest
trajectory:
  path: trajectory.out
  format: sbet
time:
  leap_seconds: 18
  lidar_time_offset_s: 0
initial_body_from_lidar: {roll_deg: 90, pitch_deg: 0, yaw_deg: 90, x_m: 0.050000000000000003, y_m: 0.02, z_m: 0.12}
