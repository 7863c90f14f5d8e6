# Fuzz targets, one per reader of a user's file. Each target's LLVMFuzzerTestOneInput is
# built twice:
#   - with BORESIGHT_FUZZ (clang, -fsanitize=fuzzer,address,undefined): fuzz_<target>, run by
#     scripts/fuzz from tests/fuzz/corpus/<target>/;
#   - with the tests: replay_<target> (replay_main.cc, no libFuzzer), a CTest test that feeds
#     it the corpus and tests/fuzz/regressions/<target>/ (inputs that once crashed a reader).
set(BORESIGHT_FUZZ_TARGETS velodyne_pcap velodyne_xml sbet ascii_trajectory las flight_manifest
    options_yaml calibration_yaml pcd pose_text ros2_bag)
if(BORESIGHT_HAVE_ROSBAG)
  list(APPEND BORESIGHT_FUZZ_TARGETS ros1_bag)
endif()
set(fuzz_deps_velodyne_pcap boresight_lidar)
set(fuzz_deps_velodyne_xml boresight_lidar)
set(fuzz_deps_sbet boresight_nav)
set(fuzz_deps_ascii_trajectory boresight_nav)
set(fuzz_deps_las boresight_flight)
set(fuzz_deps_flight_manifest boresight_flight)
set(fuzz_deps_options_yaml boresight_pipeline)
set(fuzz_deps_calibration_yaml boresight_pipeline)
set(fuzz_deps_pcd boresight_lidar)
set(fuzz_deps_pose_text boresight_nav)
set(fuzz_deps_ros1_bag boresight_lidar)
set(fuzz_deps_ros2_bag boresight_lidar)

# The session file's reader (ui/model/session_file.cc) needs Qt 6 Core only, not the GUI.
find_package(Qt6 6.2 QUIET COMPONENTS Core)
if(Qt6Core_FOUND)
  list(APPEND BORESIGHT_FUZZ_TARGETS session_file)
  add_library(boresight_fuzz_session STATIC ${PROJECT_SOURCE_DIR}/ui/model/session_file.cc)
  target_include_directories(boresight_fuzz_session PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(boresight_fuzz_session PUBLIC boresight_pipeline boresight_qa Qt6::Core)
  set(fuzz_deps_session_file boresight_fuzz_session)
endif()

set(fuzz_corpus_dir "${CMAKE_CURRENT_SOURCE_DIR}/corpus")
set(fuzz_regression_dir "${CMAKE_CURRENT_SOURCE_DIR}/regressions")

foreach(target ${BORESIGHT_FUZZ_TARGETS})
  if(BORESIGHT_FUZZ)
    add_executable(fuzz_${target} fuzz_${target}.cc)
    target_link_libraries(fuzz_${target} PRIVATE ${fuzz_deps_${target}})
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
  if(BORESIGHT_BUILD_TESTS)
    add_executable(replay_${target} fuzz_${target}.cc replay_main.cc)
    target_compile_options(replay_${target} PRIVATE ${BORESIGHT_WARNINGS})
    target_link_libraries(replay_${target} PRIVATE ${fuzz_deps_${target}})
    set(inputs "${fuzz_corpus_dir}/${target}")
    if(EXISTS "${fuzz_regression_dir}/${target}")
      list(APPEND inputs "${fuzz_regression_dir}/${target}")
    endif()
    set(work_dir "${CMAKE_CURRENT_BINARY_DIR}/replay_${target}.work")
    file(MAKE_DIRECTORY "${work_dir}")
    add_test(NAME replay_${target} COMMAND replay_${target} ${inputs}
             WORKING_DIRECTORY "${work_dir}")
    set_tests_properties(replay_${target} PROPERTIES TIMEOUT 120 LABELS "core;fuzz")
  endif()
endforeach()
