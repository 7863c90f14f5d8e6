#pragma once
// One LiDAR return as the readers deliver it: sensor-frame coordinates and its own time.
// Kept small (24 bytes): a 10-minute VLP-16 flight has ~180 million of them.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace boresight {

struct LidarPoint {
  double time_gps_sow = 0.0;         // GPS seconds of week at the firing, s
  Eigen::Vector3f point_in_lidar_m;  // sensor frame (core/geometry/pose.h), m
  std::uint8_t intensity = 0;        // calibrated reflectivity, 0..255
  std::uint8_t laser_id = 0;         // laser (ring) index as numbered by the sensor
  std::uint8_t return_index = 0;     // 0 = strongest (or only), 1 = the other return (dual mode)
  std::uint8_t reserved = 0;
};

using LidarPoints = std::vector<LidarPoint>;

}  // namespace boresight
