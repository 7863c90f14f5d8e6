boresight_add_test(test_planes SOURCES planes_test.cc plane_detection_grids_test.cc
  DEPS boresight_planes pcl_common pcl_sample_consensus LABELS core TIMEOUT 60)
