boresight_add_test(test_planes SOURCES planes_test.cc
  DEPS boresight_planes LABELS core TIMEOUT 60)
