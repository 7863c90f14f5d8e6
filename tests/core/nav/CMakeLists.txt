boresight_add_test(test_nav SOURCES sbet_test.cc ascii_trajectory_test.cc trajectory_test.cc
  pose_text_test.cc
  DEPS boresight_nav LABELS core TIMEOUT 120)
