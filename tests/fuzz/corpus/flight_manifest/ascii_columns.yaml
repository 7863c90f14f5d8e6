boresight_flight: 1
lidar: {path: lidar.pcap, format: velodyne-pcap}
trajectory:
  path: trajectory.out
  format: ascii
  columns: {week: 1, time: 2, easting: 3, northing: 4, height: 5, roll: 6, pitch: 7, heading: 8}
  time_type: gps-week-sow
  angle_units: rad
  skip_lines: 2
  crs: EPSG:32733
time: {leap_seconds: 18}
