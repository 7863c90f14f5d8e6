boresight_flight: 1
name: demo
lidar:
  path: lidar.pcap
  format: velodyne-pcap
  model: VLP-16
  calibration_xml: VLP-16.xml
  return_mode: strongest
trajectory:
  path: trajectory.out
  format: sbet
time:
  leap_seconds: 18
  lidar_time_offset_s: 0.0
initial_body_from_lidar: {roll_deg: 0, pitch_deg: 75, yaw_deg: 90, x_m: 0.05, y_m: 0.1, z_m: 0.36}
