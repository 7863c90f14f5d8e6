boresight_flight: 1
lidar: {path: lidar.pcap, format: velodyne-pcap}
trajectory:
  path: trajectory.out
  format: ascii
  preset: pospac-export
  skip_lines: auto
  columns: {north_velocity: 13, east_velocity: 12, up_velocity: 14}
time: {leap_seconds: 18}
