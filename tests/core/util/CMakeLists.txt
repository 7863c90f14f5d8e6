boresight_add_test(test_util SOURCES util_test.cc DEPS boresight_util LABELS core)
