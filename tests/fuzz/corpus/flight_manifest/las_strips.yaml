boresight_flight: 1
name: strips
lidar:
  format: las
  paths: [lidar.pcap, lidar.pcap]
  crs: EPSG:32611
  model: other
trajectory: {path: trajectory.out, format: sbet}
production_body_from_lidar: {roll_deg: 0.5, yaw_deg: -1, z_m: 0.1, lidar_time_offset_s: 0.002}
