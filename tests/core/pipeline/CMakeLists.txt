# sanitizer_slow: whole simulated flights end to end, minutes under ASan; scripts/sanitize
# leaves them to the ordinary suite.
# test_pipeline: the limit is a hang guard, not a speed target (cases run beside the other
# heavy suites under ctest -j2).
boresight_add_test(test_pipeline SOURCES pipeline_test.cc input_limits_test.cc manual_decisions_test.cc
  DEPS boresight_pipeline LABELS core TIMEOUT 300)
boresight_add_test(test_calibration_io SOURCES calibration_io_test.cc result_json_test.cc
  DEPS boresight_pipeline nlohmann_json::nlohmann_json LABELS core TIMEOUT 60)
boresight_add_test(test_pipeline_end_to_end SOURCES end_to_end_test.cc
  DEPS boresight_pipeline boresight_sim LABELS core sanitizer_slow TIMEOUT 180)
# WHOLE: the cases share one simulated flight.
boresight_add_test(test_pipeline_streaming WHOLE SOURCES streaming_test.cc
  DEPS boresight_pipeline boresight_sim LABELS core sanitizer_slow TIMEOUT 120)
boresight_add_test(test_beam_split SOURCES beam_split_test.cc
  DEPS boresight_pipeline LABELS core TIMEOUT 120)
# WHOLE: two cases simulate into one folder.
boresight_add_test(test_formats_roundtrip WHOLE SOURCES formats_roundtrip_test.cc
  DEPS boresight_pipeline boresight_sim LABELS core sanitizer_slow TIMEOUT 180)
# WHOLE: the cases share two simulated flights (static, one folder each).
boresight_add_test(test_las_export WHOLE SOURCES las_export_test.cc
  DEPS boresight_pipeline boresight_sim LABELS core sanitizer_slow TIMEOUT 180)
# The options' documentation table and docs/options.md (read from the source tree).
boresight_add_test(test_option_docs SOURCES option_docs_test.cc
  DEPS boresight_pipeline LABELS core TIMEOUT 60)
