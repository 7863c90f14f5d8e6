boresight_add_test(test_geometry SOURCES pose_test.cc geodesy_test.cc crs_test.cc
  DEPS boresight_geometry LABELS core)
