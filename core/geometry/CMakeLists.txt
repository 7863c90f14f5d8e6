boresight_add_library(boresight_geometry
  SOURCES pose.cc geodesy.cc crs.cc
  DEPS boresight_util Eigen3::Eigen
  PRIVATE_DEPS ${GeographicLib_LIBRARIES})
target_include_directories(boresight_geometry PRIVATE ${GeographicLib_INCLUDE_DIRS})
