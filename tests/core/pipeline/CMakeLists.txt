boresight_add_test(test_pipeline SOURCES pipeline_test.cc
  DEPS boresight_pipeline LABELS core TIMEOUT 120)
