boresight_add_test(test_segmentation SOURCES segmentation_test.cc
  DEPS boresight_segmentation LABELS core TIMEOUT 60)
