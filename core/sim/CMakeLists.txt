# Layer 'sim': simulated calibration flights (scene, ray casting, true trajectory, VLP-16 and
# INS models) written as real Velodyne pcap + SBET files with a flight manifest.
boresight_add_library(boresight_sim
  SOURCES scene.cc ray_caster.cc flight_path.cc scenarios.cc simulator.cc flight_export.cc
  DEPS boresight_flight boresight_nav boresight_lidar boresight_geometry boresight_util
  PRIVATE_DEPS yaml-cpp)
