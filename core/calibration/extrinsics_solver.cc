#include "core/calibration/extrinsics_solver.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <sstream>

#include "core/calibration/solver_problem.h"
#include "core/util/error.h"

namespace boresight {
namespace {

using detail::IsAngle;
using detail::IsTime;
constexpr int kP = kSolverParameterCount;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

const char* SolverParameterName(int i) {
  return i == kTimeOffsetIndex ? "time_offset_s" : Extrinsics::ParameterName(i);
}

std::array<bool, kP> SolverOptions::AllFixed() const {
  std::array<bool, kP> all;
  for (int i = 0; i < 6; ++i) all[i] = fixed[i];
  all[kTimeOffsetIndex] = fix_time_offset;
  return all;
}

const char* ToString(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone:
      return "none";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
  }
  return "?";
}

RobustLoss RobustLossFromString(const std::string& name) {
  const std::string n = Lower(name);
  if (n == "none") return RobustLoss::kNone;
  if (n == "huber") return RobustLoss::kHuber;
  if (n == "cauchy") return RobustLoss::kCauchy;
  throw Error("unknown robust loss '" + name + "' (valid: none, huber, cauchy)");
}

void SolverOptions::Check() const {
  Require(loss_scale_m > 0 && std::isfinite(loss_scale_m), "solver.loss_scale_m must be > 0");
  Require(max_iterations >= 1, "solver.max_iterations must be >= 1");
  Require(function_tolerance > 0, "solver.function_tolerance must be > 0");
  Require(parameter_tolerance > 0, "solver.parameter_tolerance must be > 0");
  Require(extrinsics_step_tolerance_deg >= 0 && extrinsics_step_tolerance_m >= 0 &&
              extrinsics_step_tolerance_s >= 0,
          "solver.extrinsics_step_tolerance_deg, _m and _s must be >= 0 (0 = off)");
  Require(num_threads >= 0, "solver.num_threads must be >= 0 (0 = one per core)");
  Require(points_per_residual_block >= 1 && points_per_residual_block <= 4096,
          "solver.points_per_residual_block must be in 1..4096");
  Require(cluster_duration_s > 0, "solver.cluster_duration_s must be > 0");
  Require(jackknife_min_blocks >= 2, "solver.jackknife_min_blocks must be >= 2");
  Require(max_sigma_angle_deg > 0, "solver.max_sigma_angle_deg must be > 0");
  Require(max_sigma_lever_m > 0, "solver.max_sigma_lever_m must be > 0");
  Require(max_correlation > 0 && max_correlation <= 1, "solver.max_correlation must be in (0, 1]");
  Require(point_sigma_m > 0, "solver.point_sigma_m must be > 0");
  Require(outlier_rejection_sigma >= 0 && outlier_floor_m >= 0,
          "solver.outlier_rejection_sigma and solver.outlier_floor_m must be >= 0");
  Require(ins_sigma_roll_pitch_deg >= 0 && ins_sigma_heading_deg >= 0,
          "solver.ins_sigma_*_deg must be >= 0");
  Require(stabilizing_sigma_deg >= 0 && stabilizing_sigma_m >= 0,
          "solver.stabilizing_sigma_deg and _m must be >= 0");
  for (int i = 0; i < 3; ++i) {
    const LeverArmPrior& p = lever_arm_prior[i];
    Require(!p.enabled || (p.sigma_m > 0 && std::isfinite(p.sigma_m) && std::isfinite(p.value_m)),
            std::string("solver.prior.") + Extrinsics::ParameterName(3 + i) +
                ": sigma_m must be > 0 and the value finite");
  }
  const LeverArmPrior& t = time_offset_prior;
  Require(!t.enabled || (t.sigma_m > 0 && std::isfinite(t.sigma_m) && std::isfinite(t.value_m)),
          "solver.prior.time_offset_s: sigma_s must be > 0 and the value finite");
  Require(time_offset_range_s > 0 && std::isfinite(time_offset_range_s),
          "solver.time_offset_range_s must be > 0");
  Require(max_sigma_time_offset_s > 0 && std::isfinite(max_sigma_time_offset_s),
          "solver.max_sigma_time_offset_s must be > 0");
  Require(trajectory_sigma_m > 0 && std::isfinite(trajectory_sigma_m),
          "solver.trajectory_sigma_m must be > 0 (the INS position accuracy, m)");
  Require(trajectory_correlation_time_s > 0 && std::isfinite(trajectory_correlation_time_s),
          "solver.trajectory_correlation_time_s must be > 0 (how long an INS error lasts, s)");
  Require(trajectory_knot_spacing_s > 0 && std::isfinite(trajectory_knot_spacing_s),
          "solver.trajectory_knot_spacing_s must be > 0");
}

ResidualStatistics ResidualStatistics::Of(std::vector<double> residuals_m) {
  ResidualStatistics s;
  s.count = residuals_m.size();
  if (residuals_m.empty()) return s;
  double sum2 = 0;
  double smallest = std::numeric_limits<double>::infinity(), largest = 0.0;
  for (double& r : residuals_m) {
    sum2 += r * r;
    r = std::abs(r);
    smallest = std::min(smallest, r);
    largest = std::max(largest, r);
  }
  s.rms_m = std::sqrt(sum2 / residuals_m.size());
  // The order statistics the quartiles interpolate between, each put in place on what is left
  // above the one before (a full sort had been 1 % of a run's CPU, on one core).
  const std::size_t n = residuals_m.size();
  const double fractions[3] = {0.25, 0.5, 0.75};
  std::size_t ranks[6];
  for (int i = 0; i < 3; ++i) {
    ranks[2 * i] = static_cast<std::size_t>(fractions[i] * (n - 1));
    ranks[2 * i + 1] = std::min(n - 1, ranks[2 * i] + 1);
  }
  std::sort(std::begin(ranks), std::end(ranks));
  std::size_t placed = 0;  // [0, placed) hold the smallest, in place
  for (const std::size_t k : ranks) {
    if (k < placed) continue;
    std::nth_element(residuals_m.begin() + placed, residuals_m.begin() + k, residuals_m.end());
    placed = k + 1;
  }
  auto q = [&](double f) {
    const double pos = f * (n - 1);
    const std::size_t k = static_cast<std::size_t>(pos);
    const double frac = pos - k;
    return k + 1 < n ? residuals_m[k] * (1 - frac) + residuals_m[k + 1] * frac : residuals_m[k];
  };
  s.q0_m = smallest;
  s.q1_m = q(0.25);
  s.median_m = q(0.5);
  s.q3_m = q(0.75);
  s.q4_m = largest;
  return s;
}

std::array<double, kP> SolverResult::Sigma() const {
  std::array<double, kP> s;
  for (int i = 0; i < kP; ++i) s[i] = std::sqrt(std::max(0.0, covariance(i, i)));
  for (int i = 0; i < kP; ++i) {
    if (!std::isfinite(covariance(i, i))) s[i] = std::numeric_limits<double>::infinity();
  }
  return s;
}

double InsAttitudeErrorShare(std::size_t lines, double duration_s, double tau_s) {
  const double per_line = 1.0 / static_cast<double>(std::max<std::size_t>(1, lines));
  if (!(tau_s > 0) || !(duration_s > 0)) return per_line;
  const double r = tau_s / duration_s;
  const double mean_variance = 2.0 * r * (1.0 - r * (1.0 - std::exp(-1.0 / r)));
  return std::clamp(std::max(per_line, mean_variance), 0.0, 1.0);
}

std::string SolverResult::BriefReport() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s << (usable ? "usable" : "NOT usable") << (converged ? ", converged" : "")
    << (cancelled ? ", cancelled" : "") << "; " << iterations.size() << " iterations, "
    << point_count << " points on " << group_count << " planes, cost " << initial_cost << " -> "
    << final_cost << ", sigma0 " << sigma0_m * 1000 << " mm\n";
  const auto sigma = Sigma();
  for (int i = 0; i < kP; ++i) {
    s.precision(IsAngle(i) ? 5 : IsTime(i) ? 6 : 4);
    s << "  " << SolverParameterName(i) << " = " << (IsTime(i) ? time_offset_s : estimate[i])
      << " +- " << sigma[i] << (observability.parameters[i].determined ? "" : "  (not determined)")
      << "\n";
  }
  if (!message.empty()) s << "  " << message << "\n";
  return s.str();
}

double PointToPlaneDistance(const SolverPoint& p, const Rigid3d& body_from_lidar,
                            const Eigen::Vector4d& plane, double time_offset_s) {
  const double dt = time_offset_s - p.posed_time_offset_s;
  const Eigen::Vector3d q = body_from_lidar * p.point_in_lidar_m;
  const Eigen::Vector3d x =
      p.local_from_body_rotation * (q + dt * p.angular_rate_body_radps.cross(q)) +
      p.local_from_body_translation_m + dt * p.velocity_local_mps;
  return plane.head<3>().dot(x) - plane(3);
}

TimeOffsetScan ScanTimeOffset(const std::vector<SolverPoint>& points,
                              const std::vector<Eigen::Vector4d>& planes,
                              const Extrinsics& extrinsics, double centre_s, double range_s,
                              double step_s, double gate_m) {
  Require(std::isfinite(centre_s) && range_s > 0 && step_s > 0 && step_s <= range_s && gate_m > 0,
          "time offset scan: needs a finite centre and positive range, step and gate");
  const Rigid3d body_from_lidar = extrinsics.ToBodyFromLidar();
  // Each point's distance is linear in the correction: a + b (dt - centre).
  std::vector<double> a(points.size()), b(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector4d& plane = planes.at(static_cast<std::size_t>(points[i].group));
    a[i] = PointToPlaneDistance(points[i], body_from_lidar, plane, centre_s);
    b[i] = PointToPlaneDistance(points[i], body_from_lidar, plane, centre_s + 1.0) - a[i];
  }
  const double gate2 = gate_m * gate_m;
  auto evaluate = [&](double offset, std::size_t* on_plane) {
    double cost = 0.0;
    std::size_t on = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const double r = a[i] + b[i] * offset;
      const double r2 = r * r;
      on += r2 < gate2;
      cost += std::min(r2, gate2);
    }
    if (on_plane != nullptr) *on_plane = on;
    return cost;
  };
  const int half = static_cast<int>(std::floor(range_s / step_s));
  std::vector<double> cost(2 * half + 1);
  int best = half;
  for (int k = -half; k <= half; ++k) {
    cost[k + half] = evaluate(k * step_s, nullptr);
    if (cost[k + half] < cost[best]) best = k + half;
  }
  double offset = (best - half) * step_s;
  if (best > 0 && best < 2 * half) {
    const double c0 = cost[best - 1], c1 = cost[best], c2 = cost[best + 1];
    const double curvature = c0 - 2 * c1 + c2;
    if (curvature > 0) offset += 0.5 * step_s * (c0 - c2) / curvature;
  }
  TimeOffsetScan scan;
  scan.cost = evaluate(offset, &scan.points_on_plane);
  if (scan.cost > cost[best]) {  // the parabola's vertex is worse than the grid point
    offset = (best - half) * step_s;
    scan.cost = evaluate(offset, &scan.points_on_plane);
  }
  scan.time_offset_s = centre_s + offset;
  scan.cost_at_centre = evaluate(0.0, &scan.points_at_centre);
  return scan;
}

SolverResult SolveExtrinsics(const std::vector<SolverPoint>& points,
                             const std::vector<Eigen::Vector4d>& initial_planes,
                             const Extrinsics& initial, const SolverOptions& options,
                             const SolverIterationCallback& callback,
                             double initial_time_offset_s) {
  options.Check();
  Require(std::isfinite(initial_time_offset_s), "solver: the initial time offset must be finite");
  if (options.outlier_rejection_sigma <= 0) {
    return detail::SolveOnce(points, initial_planes, initial, initial_time_offset_s, options,
                             callback);
  }
  // Points beyond k robust sigmas of the latest solve (wrongly associated pieces, edges) are
  // left out and the solve repeated from its result, a few times, re-admitting points that
  // fit again; never a group's last points.
  SolverOptions again = options;
  if (!again.has_stabilizing_center) {
    again.has_stabilizing_center = true;
    again.stabilizing_center = initial;
  }
  // A solve is the last when it keeps the points it was given, is the last pass allowed, was
  // cancelled or failed: only its covariance is computed (IsFinalSolve). Asked as each solve's
  // Ceres run ends, the split also gives the next solve's points (`keep`, `limit`).
  std::vector<char> kept_before(points.size(), 1);  // the points of the solve running
  std::vector<char> keep;
  double limit = 0.0;
  int solve_index = 0;
  bool final_solve = true;  // stays true when a solve fails before asking
  const detail::IsFinalSolve is_final = [&](const SolverResult& r) {
    final_solve = solve_index == kMaxOutlierPasses || r.cancelled || !std::isfinite(r.final_cost);
    if (final_solve) return true;
    const Rigid3d body_from_lidar = r.estimate.ToBodyFromLidar();
    std::vector<double> abs_r(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      abs_r[i] = std::abs(PointToPlaneDistance(points[i], body_from_lidar,
                                               r.planes[points[i].group], r.time_offset_s));
    std::vector<double> sorted = abs_r;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    limit = std::max(options.outlier_rejection_sigma * 1.4826 * sorted[sorted.size() / 2],
                     options.outlier_floor_m);
    std::vector<int> kept_per_group(initial_planes.size(), 0);
    for (std::size_t i = 0; i < points.size(); ++i)
      kept_per_group[points[i].group] += abs_r[i] <= limit;
    keep.assign(points.size(), 0);
    for (std::size_t i = 0; i < points.size(); ++i)
      keep[i] = abs_r[i] <= limit || kept_per_group[points[i].group] < 3;
    final_solve = keep == kept_before;
    return final_solve;
  };
  SolverResult result = detail::SolveOnce(points, initial_planes, initial, initial_time_offset_s,
                                          options, callback, is_final);
  std::vector<SolverIteration> iterations = result.iterations;
  const double initial_cost = result.initial_cost;
  const ResidualStatistics residuals_before = result.residuals_before;
  while (!final_solve) {
    kept_before = keep;
    const double limit_used = limit;
    std::vector<SolverPoint> kept;
    kept.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (keep[i]) kept.push_back(points[i]);
    }
    const int offset = iterations.empty() ? 0 : iterations.back().iteration + 1;
    const SolverIterationCallback renumbered = [&](const SolverIteration& it) {
      if (!callback) return true;
      SolverIteration shifted = it;
      shifted.iteration += offset;
      return callback(shifted);
    };
    ++solve_index;
    final_solve = true;
    SolverResult next = detail::SolveOnce(kept, result.planes, result.estimate,
                                          result.time_offset_s, again, renumbered, is_final);
    for (SolverIteration& it : next.iterations) {
      it.iteration += offset;
      iterations.push_back(it);
    }
    result = std::move(next);
    result.outliers_rejected = points.size() - kept.size();
    result.outlier_limit_m = limit_used;
  }
  result.iterations = std::move(iterations);
  result.initial = initial;
  result.initial_time_offset_s = initial_time_offset_s;
  result.initial_cost = initial_cost;
  result.residuals_before = residuals_before;
  return result;
}

}  // namespace boresight
