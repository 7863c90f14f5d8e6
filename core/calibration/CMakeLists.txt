# Layer 'calibration': the Ceres bundle adjustment of extrinsics and planes, covariance,
# observability.
boresight_add_library(boresight_calibration
  SOURCES extrinsics_solver.cc information_floor.cc observability.cc record_noise_weights.cc
          solver_problem.cc solver_covariance.cc solver_uncertainty.cc
  DEPS boresight_geometry boresight_util Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres)
