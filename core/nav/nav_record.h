#pragma once
// One INS/GNSS solution, as an SBET record holds it, in SI units and radians.

#include <Eigen/Core>

#include "core/geometry/geodesy.h"

namespace boresight {

struct NavRecord {
  double time_gps_sow = 0.0;  // GPS seconds of week, s
  Geodetic position;          // WGS 84 latitude/longitude (rad), height (m)
  Eigen::Vector3d velocity_ned_mps = Eigen::Vector3d::Zero();  // north, east, down, m/s
  double roll_rad = 0.0;  // R_nav_from_body = Rz(heading) Ry(pitch) Rx(roll)
  double pitch_rad = 0.0;
  double heading_rad = 0.0;  // true heading (from north, clockwise)
  double wander_rad = 0.0;   // as stored in the file (0 when written by us)
  Eigen::Vector3d acceleration_body_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rate_body_radps = Eigen::Vector3d::Zero();
};

}  // namespace boresight
