#pragma once
// The flight's information floor: the Cramer-Rao bound of the extrinsics and the time offset,
// the best 1 sigma any processing of these points could reach, from the flight's own geometry
// and the stated noise.
//   - every point on an associated plane counts (not only the solver's sample), with the
//     plane's normal and offset as nuisance parameters;
//   - range noise: sigma_range along the beam, so a point's distance to its plane varies by
//     sigma_range |n . beam|;
//   - INS noise: an independent position and attitude error per trajectory record (white),
//     shared by all points posed from that record and marginalised record by record.
// Fisher information J^T C^-1 J summed over records (C per record: range noise plus the
// record's INS error, inverted by the Woodbury identity), the planes then eliminated by the
// Schur complement; the bound is the inverse. Correlated (slow) INS errors and association
// mistakes are not in it: the reported sigma is at or above the floor, and far above it says
// the processing, not the flight, loses information.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/calibration/extrinsics_solver.h"

namespace boresight {

// A beam hitting its plane at a grazing angle moves the point along the plane, not off it;
// its weight is capped as if it met the plane at acos(0.1) = 84 deg (|cos incidence|).
constexpr double kFloorMinBeamIncidence = 0.1;

// Noise of the floor (1 sigma). Defaults: a VLP-16 (range) and a post-processed GNSS/INS per
// 200 Hz record.
struct FloorNoise {
  double range_sigma_m = 0.015;             // along the beam, m
  double ins_sigma_horizontal_m = 0.02;     // position per record, east and north, m
  double ins_sigma_vertical_m = 0.03;       // position per record, up, m
  double ins_sigma_roll_pitch_deg = 0.005;  // attitude per record, about the level axes, deg
  double ins_sigma_heading_deg = 0.01;      // attitude per record, about the vertical, deg
  void Check() const;                       // throws Error for negative or non-finite values
};

class InformationFloor {
 public:
  // `planes`: per group (normal, offset) in the local frame; `plane_centres_m`: a point on or
  // near each (conditioning only); the extrinsics and time offset correction to evaluate at;
  // `fixed`: per solver parameter, fixed ones are known (not in the bound).
  InformationFloor(const std::vector<Eigen::Vector4d>& planes,
                   const std::vector<Eigen::Vector3d>& plane_centres_m,
                   const Extrinsics& extrinsics, double time_offset_s,
                   const std::array<bool, kSolverParameterCount>& fixed, const FloorNoise& noise);

  // The points posed from one trajectory record (they share its INS error); call once per
  // record, in any order. A point's group indexes `planes`.
  void AddRecord(const std::vector<SolverPoint>& points);

  // Adds what `other` (made with the same planes, extrinsics and noise) has accumulated: one
  // floor per cloud filled on its own thread, merged in a fixed order, gives the same bits
  // whatever the thread count.
  void Merge(const InformationFloor& other);

  std::size_t point_count() const { return points_; }
  std::size_t record_count() const { return records_; }

  // The floor's 1 sigma per solver parameter (deg, m, s): NaN for fixed parameters, infinity
  // where the points carry no information.
  ParameterVector Sigma() const;

 private:
  int PlaneColumn(int group) const { return kSolverParameterCount + 3 * group; }

  std::vector<Eigen::Vector4d> planes_;
  std::vector<Eigen::Vector3d> centres_;
  std::vector<Eigen::Vector3d> tangent1_, tangent2_;
  Eigen::Matrix3d body_from_lidar_rotation_;
  Eigen::Vector3d lever_arm_m_;
  std::array<Eigen::Matrix3d, 3> rotation_per_degree_;  // d R_bl / d angle (per deg)
  double time_offset_s_ = 0.0;
  std::array<bool, kSolverParameterCount> fixed_{};
  FloorNoise noise_;
  Eigen::Matrix<double, 6, 6> ins_information_;  // inverse INS prior covariance (0: exact)
  bool ins_noise_ = false;
  Eigen::MatrixXd information_;  // 7 + 3 per group
  std::size_t points_ = 0, records_ = 0;
};

}  // namespace boresight
