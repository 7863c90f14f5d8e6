# GUI tests: GoogleTest with one QApplication, under xvfb-run (they need an X server for VTK).
boresight_add_test(boresight_ui_test
  SOURCES gui_test_support.cc main_window_test.cc studio_test.cc
  DEPS boresight_ui Qt6::Test
  LABELS gui
  TIMEOUT 240
  XVFB)
set_target_properties(boresight_ui_test PROPERTIES AUTOMOC ON)
