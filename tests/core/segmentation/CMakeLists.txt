boresight_add_test(test_segmentation SOURCES segmentation_test.cc
  DEPS boresight_segmentation LABELS core TIMEOUT 60)
boresight_add_test(test_line_cloud_builder SOURCES line_cloud_builder_test.cc
  DEPS boresight_segmentation LABELS core TIMEOUT 60)
