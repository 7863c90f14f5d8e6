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
// Schur complement; the bound is the inverse.
//   - slow INS error (FloorNoise::slow_*, optional): a Gauss-Markov position error (local
//     frame) and attitude error (body frame) shared by every point within a correlation time,
//     linear between knots kFloorSlowKnotSpacingS apart over the flight (at most
//     kFloorMaxSlowKnots), with its prior, marginalised like the planes. Its part common to
//     the whole flight turns the LiDAR as the boresight does: the angles' floor then holds it.
// Association mistakes are not in it: the reported sigma is at or above the floor, and far
// above it says the processing, not the flight, loses information.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/calibration/extrinsics_solver.h"

namespace boresight {

// A beam hitting its plane at a grazing angle moves the point along the plane, not off it;
// its weight is capped as if it met the plane at acos(0.1) = 84 deg (|cos incidence|).
constexpr double kFloorMinBeamIncidence = 0.1;
constexpr double kFloorSlowKnotSpacingS = 2.0;  // s, or wider to stay within the count below
constexpr int kFloorMaxSlowKnots = 200;

// Noise of the floor (1 sigma). Defaults: a VLP-16 (range) and a post-processed GNSS/INS per
// 200 Hz record.
struct FloorNoise {
  double range_sigma_m = 0.015;             // along the beam, m
  double ins_sigma_horizontal_m = 0.02;     // position per record, east and north, m
  double ins_sigma_vertical_m = 0.03;       // position per record, up, m
  double ins_sigma_roll_pitch_deg = 0.005;  // attitude per record, about the level axes, deg
  double ins_sigma_heading_deg = 0.01;      // attitude per record, about the vertical, deg
  // The slow INS error (0 = none; the pipeline sets it from the solver's trajectory options
  // when the trajectory correction is on): Gauss-Markov, 1 sigma per axis.
  double slow_position_sigma_m = 0.0;      // local east, north, up, m
  double slow_roll_pitch_sigma_deg = 0.0;  // about the body's x and y, deg
  double slow_heading_sigma_deg = 0.0;     // about the body's z, deg
  double slow_correlation_time_s = 60.0;   // s
  bool Slow() const {
    return slow_position_sigma_m > 0 || slow_roll_pitch_sigma_deg > 0 || slow_heading_sigma_deg > 0;
  }
  void Check() const;  // throws Error for negative or non-finite values
};

class InformationFloor {
 public:
  // `planes`: per group (normal, offset) in the local frame; `plane_centres_m`: a point on or
  // near each (conditioning only); the extrinsics and time offset correction to evaluate at;
  // `fixed`: per solver parameter, fixed ones are known (not in the bound). With a slow INS
  // error (noise.Slow()), its knots span [slow_begin_s, slow_end_s] in the points' time
  // (SolverPoint::time_s); points outside take the nearest end.
  InformationFloor(const std::vector<Eigen::Vector4d>& planes,
                   const std::vector<Eigen::Vector3d>& plane_centres_m,
                   const Extrinsics& extrinsics, double time_offset_s,
                   const std::array<bool, kSolverParameterCount>& fixed, const FloorNoise& noise,
                   double slow_begin_s = 0.0, double slow_end_s = 0.0);

  // The points posed from one trajectory record (they share its INS error); call once per
  // record, in any order. A point's group indexes `planes`.
  void AddRecord(const std::vector<SolverPoint>& points);

  // Adds what `other` (made with the same planes, extrinsics and noise) has accumulated: one
  // floor per cloud filled on its own thread, merged in a fixed order, gives the same bits
  // whatever the thread count.
  void Merge(const InformationFloor& other);

  std::size_t point_count() const { return points_; }
  int slow_knot_count() const { return slow_knots_; }
  std::size_t record_count() const { return records_; }

  // The floor's 1 sigma per solver parameter (deg, m, s): NaN for fixed parameters, infinity
  // where the points carry no information.
  ParameterVector Sigma() const;

 private:
  int PlaneColumn(int group) const { return kSolverParameterCount + 3 * group; }
  int SlowDims() const { return static_cast<int>(slow_sigma_.size()); }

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
  // The slow error: its components (0-2 position, 3-5 attitude) and their 1 sigma (m, rad);
  // knots; the information between the columns above and the knots' (SlowDims() per knot),
  // and among the knots (a knot meets only its neighbours): diagonal and upper blocks.
  std::vector<int> slow_component_;
  std::vector<double> slow_sigma_;
  int slow_knots_ = 0;
  double slow_begin_s_ = 0.0, slow_spacing_s_ = 1.0, slow_phi_ = 0.0;
  Eigen::MatrixXd slow_cross_;
  std::vector<Eigen::MatrixXd> slow_diagonal_, slow_upper_;
};

}  // namespace boresight
