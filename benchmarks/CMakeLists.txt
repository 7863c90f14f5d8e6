# Benchmarks (Google Benchmark and end-to-end runs); not part of CTest. Each speed program
# measures against a baseline in the same process and prints the ratios; see README.md.

add_library(boresight_bench_support STATIC ratio_main.cc)
target_include_directories(boresight_bench_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(boresight_bench_support PRIVATE ${BORESIGHT_WARNINGS})
target_link_libraries(boresight_bench_support PUBLIC benchmark::benchmark boresight_util)

# boresight_add_benchmark(NAME SOURCES ... DEPS ...)
function(boresight_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${BORESIGHT_WARNINGS})
  target_link_libraries(${name} PRIVATE boresight_bench_support ${ARG_DEPS})
  target_compile_definitions(${name} PRIVATE
    BORESIGHT_REAL_DATA_DIR="${BORESIGHT_REAL_DATA_DIR}")
endfunction()

boresight_add_benchmark(boresight_bench_lidar SOURCES lidar_decode_benchmark.cc
  DEPS boresight_lidar)
boresight_add_benchmark(boresight_bench_nav SOURCES trajectory_benchmark.cc DEPS boresight_nav)
boresight_add_benchmark(boresight_bench_flight SOURCES flight_load_benchmark.cc
  DEPS boresight_flight)
boresight_add_benchmark(boresight_bench_sim SOURCES sim_benchmark.cc DEPS boresight_sim)
# The studio's CPU point renderer (Qt- and VTK-free, so built without the GUI too).
boresight_add_benchmark(boresight_bench_splat
  SOURCES splat_benchmark.cc ${PROJECT_SOURCE_DIR}/ui/view3d/point_splat.cc)

# End-to-end accuracy of the calibration on simulated flights (a plain program).
add_executable(boresight_accuracy_sweep accuracy_sweep.cc)
target_compile_options(boresight_accuracy_sweep PRIVATE ${BORESIGHT_WARNINGS})
target_include_directories(boresight_accuracy_sweep PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(boresight_accuracy_sweep PRIVATE boresight_pipeline boresight_sim
  boresight_flight CLI11::CLI11)

# Plane detection on a simulated line (links the engine).
boresight_add_benchmark(boresight_bench_planes SOURCES planes_benchmark.cc
  plane_detection_before_local_consensus.cc
  DEPS boresight_pipeline boresight_sim boresight_flight pcl_common pcl_sample_consensus
       pcl_segmentation pcl_search pcl_kdtree)

# The LiDAR pass (decoding, posing, voxel thinning) stage by stage on one flight.
boresight_add_benchmark(boresight_bench_line_clouds SOURCES line_cloud_benchmark.cc
  DEPS boresight_pipeline boresight_sim boresight_flight)

# Whole calibrations of one flight under several option sets, in turn (a plain program).
add_executable(boresight_bench_calibrate calibrate_benchmark.cc)
target_compile_options(boresight_bench_calibrate PRIVATE ${BORESIGHT_WARNINGS})
target_include_directories(boresight_bench_calibrate PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(boresight_bench_calibrate PRIVATE boresight_pipeline boresight_sim
  boresight_flight CLI11::CLI11)
