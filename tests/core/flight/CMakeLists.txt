boresight_add_test(test_flight
  SOURCES flight_manifest_test.cc flight_test.cc flight_real_pcap_test.cc las_reader_test.cc
    flight_pcd_test.cc
    las_flight_test.cc las_writer_test.cc gps_fix_check_test.cc
  DEPS boresight_flight ${GeographicLib_LIBRARIES} LABELS core TIMEOUT 120)
target_include_directories(test_flight PRIVATE ${GeographicLib_INCLUDE_DIRS})
