boresight_add_test(test_calibration SOURCES extrinsics_solver_test.cc
  DEPS boresight_calibration boresight_segmentation LABELS core TIMEOUT 120)
