boresight_add_test(test_strip_qa SOURCES strip_difference_test.cc profile_test.cc
  DEPS boresight_qa LABELS core TIMEOUT 60)
