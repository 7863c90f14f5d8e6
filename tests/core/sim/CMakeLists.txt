# WHOLE: the simulator tests share one simulated flight (SetUpTestSuite).
boresight_add_test(test_sim WHOLE
  SOURCES scene_raycast_test.cc flight_path_test.cc simulator_test.cc
  DEPS boresight_sim boresight_flight boresight_lidar boresight_nav
  LABELS core TIMEOUT 240)
