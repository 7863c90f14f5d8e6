#pragma once
// The trajectory correction's knots for one solve (internal to the calibration layer;
// solver_problem.cc builds the problem with them): evenly spaced over the points' time span,
// with their Gauss-Markov prior in units of the point noise, for the position and, with the
// attitude correction, the attitude.

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/calibration/extrinsics_solver.h"
#include "core/geometry/pose.h"

namespace boresight::detail {

// The earliest and latest SolverPoint::time_s of `points` (not empty).
inline std::pair<double, double> TimeSpan(const std::vector<SolverPoint>& points) {
  double first = points.front().time_s, last = first;
  for (const SolverPoint& p : points) {
    first = std::min(first, p.time_s);
    last = std::max(last, p.time_s);
  }
  return {first, last};
}

// The knots of the trajectory correction over the points' time span, and their prior.
class TrajectoryKnots {
 public:
  struct Position {
    int knot = 0;           // the point lies between knot and knot + 1
    double fraction = 0.0;  // 0 at knot, 1 at knot + 1
  };
  TrajectoryKnots(const std::vector<SolverPoint>& points, const SolverOptions& options) {
    if (!options.trajectory_correction || points.empty()) return;
    const auto [first, last] = TimeSpan(points);
    if (!(last > first)) return;
    const int intervals = std::max(
        1, static_cast<int>(std::ceil((last - first) / options.trajectory_knot_spacing_s)));
    first_ = first;
    spacing_ = (last - first) / intervals;
    for (int k = 0; k <= intervals; ++k) times_.push_back(first + k * spacing_);
    phi_ = std::exp(-spacing_ / options.trajectory_correlation_time_s);
    const double first_weight = options.point_sigma_m / options.trajectory_sigma_m;
    const double step_weight =
        options.point_sigma_m / (options.trajectory_sigma_m * std::sqrt(1.0 - phi_ * phi_));
    for (int a = 0; a < 3; ++a) {
      position_.first[a] = first_weight;
      position_.step[a] = step_weight;
    }
    // The attitude error about the body's x and y (roll and pitch) and its z (heading), with
    // the position's correlation time. An axis with a zero sigma, or the heading without
    // attitude_correction_heading, is held at 0 and kept out of the covariance; a unit weight
    // keeps its (data-free) prior regular.
    const double attitude_sigma_rad[3] = {DegToRad(options.ins_sigma_roll_pitch_deg),
                                          DegToRad(options.ins_sigma_roll_pitch_deg),
                                          DegToRad(options.ins_sigma_heading_deg)};
    for (int a = 0; a < 3; ++a) {
      estimated_[a] = options.attitude_correction && attitude_sigma_rad[a] > 0 &&
                      (a < 2 || options.attitude_correction_heading);
      attitude_ = attitude_ || estimated_[a];
    }
    for (int a = 0; a < 3 && attitude_; ++a) {
      attitude_weights_.first[a] =
          estimated_[a] ? options.point_sigma_m / attitude_sigma_rad[a] : 1.0;
      attitude_weights_.step[a] = attitude_weights_.first[a] / std::sqrt(1.0 - phi_ * phi_);
    }
  }
  // The Gauss-Markov prior of one chain of knots, per axis, in units of the point noise:
  // weight `first` on c_0, weight `step` on c_k - phi c_k-1.
  struct Weights {
    double first[3] = {0, 0, 0};
    double step[3] = {0, 0, 0};
  };
  const Weights& position() const { return position_; }  // per m
  bool attitude() const { return attitude_; }
  // Whether the attitude correction estimates body axis a (x, y, z).
  bool estimated(int a) const { return attitude_ && estimated_[a]; }
  const Weights& attitude_weights() const { return attitude_weights_; }  // per rad
  int count() const { return static_cast<int>(times_.size()); }
  const std::vector<double>& times() const { return times_; }
  double phi() const { return phi_; }
  Position PositionOf(double time_s) const {
    Position p;
    const double x = (time_s - first_) / spacing_;
    p.knot = std::clamp(static_cast<int>(std::floor(x)), 0, count() - 2);
    p.fraction = std::clamp(x - p.knot, 0.0, 1.0);
    return p;
  }

 private:
  std::vector<double> times_;
  double first_ = 0.0;
  double spacing_ = 1.0;
  double phi_ = 0.0;
  Weights position_;
  bool attitude_ = false;
  bool estimated_[3] = {false, false, false};
  Weights attitude_weights_;
};

}  // namespace boresight::detail
