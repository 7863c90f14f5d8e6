# sanitizer_slow: whole simulated flights end to end, minutes under ASan; scripts/sanitize
# leaves them to the ordinary suite.
# test_pipeline: about 60-75 s alone on a shared 2-core machine, more than twice that beside
# the other heavy suites under ctest -j2; the limit is a hang guard, not a speed target.
boresight_add_test(test_pipeline SOURCES pipeline_test.cc input_limits_test.cc
  DEPS boresight_pipeline LABELS core TIMEOUT 300)
boresight_add_test(test_calibration_io SOURCES calibration_io_test.cc
  DEPS boresight_pipeline nlohmann_json::nlohmann_json LABELS core TIMEOUT 60)
boresight_add_test(test_pipeline_end_to_end SOURCES end_to_end_test.cc
  DEPS boresight_pipeline boresight_sim LABELS core sanitizer_slow TIMEOUT 180)
boresight_add_test(test_pipeline_streaming SOURCES streaming_test.cc
  DEPS boresight_pipeline boresight_sim LABELS core sanitizer_slow TIMEOUT 120)
boresight_add_test(test_beam_split SOURCES beam_split_test.cc
  DEPS boresight_pipeline LABELS core TIMEOUT 120)
boresight_add_test(test_las_export SOURCES las_export_test.cc
  DEPS boresight_pipeline boresight_sim LABELS core sanitizer_slow TIMEOUT 180)
