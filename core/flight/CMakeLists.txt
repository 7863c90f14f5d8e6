# Layer 'flight': the flight manifest, LAS point clouds, and loading a flight's points
# with its trajectory.
boresight_add_library(boresight_flight
  SOURCES flight_manifest.cc flight_manifest_write.cc flight.cc flight_open.cc flight_stream_worker.cc gps_fix_check.cc las_reader.cc las_writer.cc
    las_lidar_reader.cc
  DEPS boresight_nav boresight_lidar boresight_geometry boresight_util
  PRIVATE_DEPS yaml-cpp)
