# sanitizer_slow: whole simulated flights end to end, minutes under ASan; scripts/sanitize
# leaves them to the ordinary suite.
boresight_add_test(test_pipeline SOURCES pipeline_test.cc input_limits_test.cc
  DEPS boresight_pipeline LABELS core TIMEOUT 120)
boresight_add_test(test_calibration_io SOURCES calibration_io_test.cc result_json_test.cc
  DEPS boresight_pipeline nlohmann_json::nlohmann_json LABELS core TIMEOUT 60)
boresight_add_test(test_pipeline_end_to_end SOURCES end_to_end_test.cc
  DEPS boresight_pipeline boresight_sim LABELS core sanitizer_slow TIMEOUT 180)
boresight_add_test(test_pipeline_streaming SOURCES streaming_test.cc
  DEPS boresight_pipeline boresight_sim LABELS core sanitizer_slow TIMEOUT 120)
boresight_add_test(test_beam_split SOURCES beam_split_test.cc
  DEPS boresight_pipeline LABELS core TIMEOUT 120)
# The options' documentation table and docs/options.md (read from the source tree).
boresight_add_test(test_option_docs SOURCES option_docs_test.cc
  DEPS boresight_pipeline LABELS core TIMEOUT 60)
