# boresight — target-free LiDAR <-> INS/GNSS calibration.
#
# Layout (dependencies point one way only):
#   core/   Qt-free, VTK-free library, one target per layer:
#           util -> geometry -> nav -> lidar -> flight -> sim / segmentation -> planes -> calibration -> pipeline
#   ui/     the only code that uses Qt 6 and VTK (built when BORESIGHT_BUILD_GUI=ON)
#   app/    the executables: boresight (CLI) and boresight-studio (desktop)
#   tests/  GoogleTest suites mirroring the source tree, registered with CTest
cmake_minimum_required(VERSION 3.22)

# C is required: Debian's VTK exports VTK::mpi, which links MPI::MPI_C (build-notes trap 1).
project(boresight VERSION 0.1.0 LANGUAGES C CXX)

option(BORESIGHT_BUILD_GUI "Build boresight-studio (Qt 6 + VTK)" ON)
option(BORESIGHT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(BORESIGHT_BUILD_BENCHMARKS "Build the benchmarks (not run by CTest)" ON)
# Reliability builds, each in a build folder of its own (scripts/sanitize, scripts/fuzz):
option(BORESIGHT_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(BORESIGHT_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(BoresightSanitizers)
include(BoresightDependencies)
include(BoresightTargets)

# The real third-party recordings the tests read (copies inside the repository, each folder
# with its SOURCE.txt and upstream licence; tests never modify them).
set(BORESIGHT_REAL_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/tests/data/real")

add_subdirectory(core)
if(BORESIGHT_BUILD_GUI)
  add_subdirectory(ui)
endif()
add_subdirectory(app)

if(BORESIGHT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(BORESIGHT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(BORESIGHT_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
add_subdirectory(packaging)
