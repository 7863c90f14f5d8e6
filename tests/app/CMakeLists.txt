# Tests that run the real `boresight` executable.
boresight_add_test(test_cli_input_limits SOURCES cli_input_limits_test.cc LABELS core TIMEOUT 120)
target_compile_definitions(test_cli_input_limits PRIVATE BORESIGHT_CLI="$<TARGET_FILE:boresight>")
add_dependencies(test_cli_input_limits boresight)
# sanitizer_slow: calibrates the demo flight four times; left to the ordinary suite.
# WHOLE: the cases share the simulated demo flight (SetUpTestSuite).
boresight_add_test(test_cli_interrupt WHOLE SOURCES cli_interrupt_test.cc LABELS core sanitizer_slow
  TIMEOUT 600)
target_compile_definitions(test_cli_interrupt PRIVATE BORESIGHT_CLI="$<TARGET_FILE:boresight>")
add_dependencies(test_cli_interrupt boresight)
boresight_add_test(test_cli_info SOURCES cli_info_test.cc LABELS core TIMEOUT 60)
target_compile_definitions(test_cli_info PRIVATE BORESIGHT_CLI="$<TARGET_FILE:boresight>")
add_dependencies(test_cli_info boresight)
boresight_add_test(test_cli_options SOURCES cli_options_test.cc DEPS boresight_pipeline
  LABELS core TIMEOUT 60)
target_compile_definitions(test_cli_options PRIVATE BORESIGHT_CLI="$<TARGET_FILE:boresight>")
add_dependencies(test_cli_options boresight)
# WHOLE: the cases share one short simulated flight (SetUpTestSuite).
boresight_add_test(test_cli_broken_inputs WHOLE SOURCES cli_broken_inputs_test.cc LABELS core
  TIMEOUT 600)
target_compile_definitions(test_cli_broken_inputs PRIVATE BORESIGHT_CLI="$<TARGET_FILE:boresight>")
add_dependencies(test_cli_broken_inputs boresight)
