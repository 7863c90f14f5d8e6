boresight_flight: 1
name: &n "anchored"
lidar: &l
  path: lidar.pcap
  format: velodyne-pcap
  model: HDL-32E
trajectory:
  path: trajectory.out
  format: sbet
time: {leap_seconds: 17, lidar_time_offset_s: -0.005}
initial_body_from_lidar:
  roll_deg: -180
  pitch_deg: 1e-3
  yaw_deg: 359.5
  x_m: -9.99
  y_m: .5
  z_m: 0x1
