# Helpers that keep every target's CMakeLists short and alike.

set(BORESIGHT_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)

# boresight_add_library(NAME SOURCES ... DEPS ...)
#   A static library for one core layer. Headers are included as
#   "core/<layer>/<file>.h" from the repository root.
function(boresight_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
  target_compile_options(${name} PRIVATE ${BORESIGHT_WARNINGS})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# boresight_add_test(NAME SOURCES ... DEPS ... [LABELS ...] [TIMEOUT s] [XVFB])
#   A GoogleTest executable registered with CTest. Tests find the real sample data
#   through BORESIGHT_REAL_DATA_DIR and scratch space through the working directory.
#   XVFB: the test needs a display and runs under xvfb-run.
# Each GoogleTest case is a CTest entry of its own ("<name>.<Suite>.<Case>", listed from the
# executable when ctest runs, so every case runs in a fresh process and in any order; the
# cases of one executable never run at the same time). WHOLE:
# one entry for the executable, for suites whose cases share an expensive fixture (a simulated
# flight, a window); say why where it is used. XVFB: run under xvfb-run (GUI tests; whole).
function(boresight_add_test name)
  cmake_parse_arguments(ARG "XVFB;WHOLE" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${BORESIGHT_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gmock GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})  # tests/... helpers
  target_compile_definitions(${name} PRIVATE
    BORESIGHT_REAL_DATA_DIR="${BORESIGHT_REAL_DATA_DIR}"
    BORESIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BORESIGHT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  if(BORESIGHT_SANITIZE)
    math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * 5")  # ASan + UBSan run 2-4x slower
  endif()
  set(work_dir "${CMAKE_CURRENT_BINARY_DIR}/${name}.work")
  file(MAKE_DIRECTORY "${work_dir}")
  if(ARG_XVFB)
    find_program(XVFB_RUN xvfb-run REQUIRED)
    add_test(NAME ${name}
             COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x1024x24" $<TARGET_FILE:${name}>
             WORKING_DIRECTORY "${work_dir}")
    # Alone: the GUI suites time what the user sees (a redraw, a cancel).
    set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}"
                                            RUN_SERIAL TRUE)
  elseif(ARG_WHOLE)
    add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY "${work_dir}")
    set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
  else()
    # RESOURCE_LOCK: the cases of one executable share its working folder (fixtures write
    # fixed file names there), so they run one at a time; other executables run beside them.
    gtest_discover_tests(${name} TEST_PREFIX "${name}." WORKING_DIRECTORY "${work_dir}"
                         DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}"
                                    RESOURCE_LOCK ${name})
  endif()
endfunction()
