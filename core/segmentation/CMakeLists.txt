# Layer 'segmentation': flight lines from the trajectory, posed line clouds, georeferencing.
boresight_add_library(boresight_segmentation
  SOURCES flight_lines.cc line_cloud.cc
  DEPS boresight_nav boresight_geometry boresight_util Eigen3::Eigen)
