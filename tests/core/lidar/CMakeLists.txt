boresight_add_test(test_lidar
  SOURCES velodyne_writer_test.cc
  DEPS boresight_lidar LABELS core TIMEOUT 120)
