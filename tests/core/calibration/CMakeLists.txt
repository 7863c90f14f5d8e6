boresight_add_test(test_calibration SOURCES extrinsics_solver_test.cc information_floor_test.cc jackknife_test.cc
  record_noise_weights_test.cc solver_residuals_test.cc
  DEPS boresight_calibration boresight_segmentation LABELS core TIMEOUT 300)
