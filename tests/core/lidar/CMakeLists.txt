boresight_add_test(test_lidar
  SOURCES velodyne_writer_test.cc velodyne_real_data_test.cc velodyne_roundtrip_test.cc
    velodyne_bad_input_test.cc pcd_test.cc ros_bag_test.cc ros2_bag_test.cc
    ros2_bag_bad_input_test.cc
  DEPS boresight_lidar PkgConfig::PCAP LABELS core TIMEOUT 120)

