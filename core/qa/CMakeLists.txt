# Layer 'qa': strip-alignment checks a surveyor reads: the strip-difference map and profiles
# across the flight lines, for any extrinsics.
boresight_add_library(boresight_qa
  SOURCES strip_difference.cc profile.cc
  DEPS boresight_segmentation boresight_geometry boresight_util Eigen3::Eigen)
