# Test suites mirror the source tree. Core tests need no display; GUI tests run under
# xvfb-run (see boresight_add_test in cmake/BoresightTargets.cmake).
add_subdirectory(core)
if(BORESIGHT_BUILD_GUI)
  add_subdirectory(ui)
endif()
