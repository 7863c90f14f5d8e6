# Test suites mirror the source tree. Core tests need no display; GUI tests run under
# xvfb-run (see boresight_add_test in cmake/BoresightTargets.cmake).
add_subdirectory(core)
add_subdirectory(app)   # tests running the real boresight executable
add_subdirectory(fuzz)  # corpus and crash regressions replayed (tests/fuzz/CMakeLists.txt)
if(BORESIGHT_BUILD_GUI)
  add_subdirectory(ui)
endif()
