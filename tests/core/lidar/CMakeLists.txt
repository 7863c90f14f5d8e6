boresight_add_test(test_lidar
  SOURCES velodyne_writer_test.cc velodyne_real_data_test.cc velodyne_roundtrip_test.cc
    velodyne_bad_input_test.cc
  DEPS boresight_lidar PkgConfig::PCAP LABELS core TIMEOUT 120)

# Speed run over a real capture (not a test): lidar_decode_speed [capture.pcap] [min_seconds]
add_executable(lidar_decode_speed lidar_decode_speed.cc)
target_compile_options(lidar_decode_speed PRIVATE ${BORESIGHT_WARNINGS})
target_link_libraries(lidar_decode_speed PRIVATE boresight_lidar)
target_compile_definitions(lidar_decode_speed PRIVATE
  BORESIGHT_SHARED_DATA_DIR="${BORESIGHT_SHARED_DATA_DIR}")
