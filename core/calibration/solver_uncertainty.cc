#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "core/calibration/solver_problem.h"

namespace boresight::detail {

namespace {
constexpr int kP = kSolverParameterCount;
}  // namespace

void SetUncertainty(const CovarianceAccumulator::Result& cov,
                    const std::vector<SolverPoint>& points,
                    const std::vector<TrajectoryKnots::Position>& positions,
                    const TrajectoryKnots& knots, const Eigen::Vector3d* knot_values,
                    const Eigen::Vector3d* attitude_values,
                    const std::array<bool, kSolverParameterCount>& fixed,
                    const SolverOptions& options, SolverResult* result) {
  const int knot_count = knots.count();
  result->sigma0_m = cov.sigma0_m;
  const double sigma0_sq =
      std::isfinite(result->sigma0_m) ? result->sigma0_m * result->sigma0_m : 0.0;
  result->covariance = cov.covariance.topLeftCorner<kP, kP>();
  // The knots' uncertainty and the correction per line.
  if (knot_count > 0) {
    result->trajectory.knot_sigma_m.resize(knot_count);
    for (int k = 0; k < knot_count; ++k) {
      double s = 0.0;
      for (int a = 0; a < 3; ++a) s = std::max(s, cov.covariance(kP + 3 * k + a, kP + 3 * k + a));
      result->trajectory.knot_sigma_m[k] = std::sqrt(s);
    }
    std::map<int, std::pair<TrajectoryCorrection::Line, std::size_t>> lines;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const TrajectoryKnots::Position& at = positions[i];
      const Eigen::Vector3d c =
          (1.0 - at.fraction) * knot_values[at.knot] + at.fraction * knot_values[at.knot + 1];
      auto& [line, n] = lines[points[i].line_id];
      line.line_id = points[i].line_id;
      line.mean_m += c;
      if (attitude_values != nullptr) {
        line.mean_attitude_deg += kDegPerRad * ((1.0 - at.fraction) * attitude_values[at.knot] +
                                                at.fraction * attitude_values[at.knot + 1]);
      }
      line.max_m = std::max(line.max_m, c.norm());
      line.sigma_m = std::max({line.sigma_m, result->trajectory.knot_sigma_m[at.knot],
                               result->trajectory.knot_sigma_m[at.knot + 1]});
      ++n;
    }
    for (auto& [id, entry] : lines) {
      entry.first.mean_m /= static_cast<double>(entry.second);
      entry.first.mean_attitude_deg /= static_cast<double>(entry.second);
      result->trajectory.lines.push_back(entry.first);
    }
  }
  // The INS attitude error of the axes the attitude correction does not estimate (all three
  // without it, the yaw without its heading): its share no flight averages away.
  const bool corrected[3] = {knots.estimated(0), knots.estimated(1), knots.estimated(2)};
  if (!corrected[0] || !corrected[2]) {
    std::set<int> lines;
    for (const SolverPoint& p : points) lines.insert(p.line_id);
    const auto [first_s, last_s] = TimeSpan(points);
    const double share = InsAttitudeErrorShare(
        lines.size(), last_s - first_s,
        options.trajectory_correction ? options.trajectory_correlation_time_s : 0.0);
    const double ins[3] = {options.ins_sigma_roll_pitch_deg, options.ins_sigma_roll_pitch_deg,
                           options.ins_sigma_heading_deg};
    for (int k = 0; k < 3; ++k) {
      if (!fixed[k] && !corrected[k]) result->covariance(k, k) += ins[k] * ins[k] * share;
    }
  }
  for (int k = 0; k < kP; ++k) {
    if (cov.singular[k]) {
      result->covariance.row(k).setConstant(std::numeric_limits<double>::infinity());
      result->covariance.col(k).setConstant(std::numeric_limits<double>::infinity());
    }
  }
  result->correlation.setIdentity();
  for (int a = 0; a < kP; ++a) {
    for (int b = 0; b < kP; ++b) {
      if (a == b || fixed[a] || fixed[b] || cov.singular[a] || cov.singular[b]) continue;
      const double den = std::sqrt(result->covariance(a, a) * result->covariance(b, b));
      result->correlation(a, b) = den > 0 ? result->covariance(a, b) / den : 0.0;
    }
  }
  // The solver parameters' information with the knots marginalised as well.
  const ParameterMatrix normal_exact_trajectory = cov.schur.topLeftCorner<kP, kP>();
  ParameterMatrix normal = normal_exact_trajectory;
  if (knot_count > 0) {
    const int knot_parameters = static_cast<int>(cov.schur.rows()) - kP;
    const Eigen::MatrixXd s_gc = cov.schur.topRightCorner(kP, knot_parameters);
    const Eigen::MatrixXd s_cc = cov.schur.bottomRightCorner(knot_parameters, knot_parameters);
    normal -= s_gc * s_cc.ldlt().solve(s_gc.transpose());
  }
  const ParameterMatrix exact = normal_exact_trajectory / std::max(sigma0_sq, 1e-30);
  result->observability =
      AnalyzeObservability(normal / std::max(sigma0_sq, 1e-30), result->covariance, fixed, options,
                           knot_count > 0 ? &exact : nullptr);
}

}  // namespace boresight::detail
