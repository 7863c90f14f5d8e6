# GUI tests: GoogleTest with one QApplication, under xvfb-run (they need an X server for VTK).
boresight_add_test(boresight_ui_test
  SOURCES gui_test_support.cc main_window_test.cc studio_test.cc
  DEPS boresight_ui Qt6::Test
  LABELS gui
  TIMEOUT 600
  XVFB)
set_target_properties(boresight_ui_test PROPERTIES AUTOMOC ON)

# The profile and strip-difference map tabs on the demo flight (one window, one load).
boresight_add_test(boresight_ui_strip_qa_test
  SOURCES gui_test_support.cc strip_qa_test.cc
  DEPS boresight_ui Qt6::Test
  LABELS gui
  TIMEOUT 600
  XVFB)
set_target_properties(boresight_ui_strip_qa_test PROPERTIES AUTOMOC ON)

# The desktop app must not pull in Qt 5 (Debian's VTK GUISupportQt would).
add_test(NAME boresight_studio_links_no_qt5
         COMMAND sh -c "! ldd \"$<TARGET_FILE:boresight-studio>\" | grep -q 'libQt5'")
# --help and --version work without any display.
add_test(NAME boresight_studio_help_without_display
         COMMAND env -u DISPLAY -u WAYLAND_DISPLAY $<TARGET_FILE:boresight-studio> --help)
set_tests_properties(boresight_studio_help_without_display PROPERTIES
                     PASS_REGULAR_EXPRESSION "Usage: boresight-studio" LABELS gui TIMEOUT 30)
add_test(NAME boresight_studio_version_without_display
         COMMAND env -u DISPLAY -u WAYLAND_DISPLAY $<TARGET_FILE:boresight-studio> --version)
set_tests_properties(boresight_studio_version_without_display PROPERTIES
                     PASS_REGULAR_EXPRESSION "boresight-studio ${PROJECT_VERSION}" LABELS gui
                     TIMEOUT 30)
set_tests_properties(boresight_studio_links_no_qt5 PROPERTIES LABELS gui TIMEOUT 30)

# The main window's state without a flight, the heading chart, the difference-map tab on a
# hand-computed map, plane matching, the 3D view's point renderer and depth, and the session
# worker's cancellation on their own (no demo flight: quick).
boresight_add_test(boresight_ui_window_test
  SOURCES gui_test_support.cc heading_chart_test.cc window_state_test.cc
          difference_map_view_test.cc html_report_test.cc point_splat_test.cc
          cloud_view_test.cc session_worker_test.cc
  DEPS boresight_ui Qt6::Test
  LABELS gui
  TIMEOUT 120
  XVFB)
set_target_properties(boresight_ui_window_test PROPERTIES AUTOMOC ON)
