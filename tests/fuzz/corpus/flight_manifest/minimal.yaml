boresight_flight: 1
lidar: {path: lidar.pcap, format: velodyne-pcap}
trajectory: {path: trajectory.out, format: novatel-ascii}
