# Layer 'nav': INS trajectories (SBET I/O) and pose interpolation in the local frame.
boresight_add_library(boresight_nav
  SOURCES sbet.cc ascii_trajectory.cc pose_text.cc trajectory.cc
  DEPS boresight_geometry boresight_util)
