#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "core/calibration/extrinsics_solver.h"
#include "core/calibration/solver_covariance.h"
#include "core/calibration/solver_problem.h"

// The verdict per parameter: determined or not, and what to fly when not.
namespace boresight {
namespace {

using detail::IsAngle;
using detail::IsTime;
using detail::UnitOf;
constexpr int kP = kSolverParameterCount;

const char* kParameterWords[kP] = {"roll",        "pitch",       "yaw",        "lever arm x",
                                   "lever arm y", "lever arm z", "time offset"};

std::string AdviceFor(int i, const ParameterVerdict& v) {
  std::ostringstream s;
  s.precision(3);
  s << kParameterWords[i] << " is not determined by this flight (";
  if (std::isfinite(v.sigma)) {
    s << "1 sigma " << v.sigma << UnitOf(i);
  } else {
    s << "no information at all";
  }
  if (v.most_correlated_with >= 0 && std::abs(v.correlation) > 0.5) {
    s << ", correlated " << std::abs(v.correlation) << " with "
      << kParameterWords[v.most_correlated_with];
  }
  s << "): ";
  switch (i) {
    case 0:
    case 1:
      s << "fly opposite line pairs over sloped roofs and vertical facades";
      break;
    case 2:
      s << "add a same-heading pair with a large lateral offset over vertical facades";
      break;
    case 3:
      s << "fly the opposite pair again at a second, clearly different height and speed (the "
           "UAV's pitch must differ between the pairs) and one line tail first, or fix x to "
           "your measured value";
      break;
    case 4:
      s << "add a perpendicular crossing set over sloped roofs and facades, or fix y to your "
           "measured value";
      break;
    case kTimeOffsetIndex:
      s << "the LiDAR time offset moves every point along the travel, as lever arm x does on "
           "lines flown nose first at one speed; it only separates through speed changes, "
           "turns and attitude rates, so fly one line tail first or an opposite pair at a "
           "clearly different speed, or fix it (solver.fixed.time_offset_s) or give it as a "
           "prior (solver.prior.time_offset_s) from a measured latency";
      break;
    default:
      s << "z only shows where the UAV's tilt changes against its heading, so fly one line "
           "tail first (nose against the travel) over vertical facades, or another opposite "
           "pair at a clearly different speed, or fix z to your measured value or give it as a "
           "prior";
      break;
  }
  s << ".";
  return s.str();
}

// The sentence for a parameter the INS trajectory's allowed wander limits (see
// ParameterVerdict::trajectory_note).
std::string TrajectoryNoteFor(int i, double inflation) {
  std::ostringstream s;
  s.precision(2);
  s << kParameterWords[i] << ": its formal 1 sigma is " << inflation
    << " times what an exact INS trajectory would give";
  if (i == 2) {
    s << " (turning the whole survey about the vertical moves the points as a slowly wandering "
         "INS position would, 0.01 deg being 1.7 cm 100 m from the survey's centre, and only "
         "the changes of the UAV's tilt tell the two apart: the bank in the turns, lines at "
         "other pitches)";
  }
  s << ".";
  return s.str();
}

// The diagonal of the pseudo-inverse of a normal matrix (ScaledFreeEigen::PseudoInverse; a
// parameter without information gives infinity), NaN for fixed ones.
ParameterVector FreeInverseDiagonal(const detail::ScaledFreeEigen& normal,
                                    const std::array<bool, kP>& fixed) {
  std::vector<bool> singular;
  const Eigen::MatrixXd inverse = normal.PseudoInverse(kP, &singular);
  ParameterVector out;
  for (int i = 0; i < kP; ++i) {
    out(i) = fixed[i]      ? std::numeric_limits<double>::quiet_NaN()
             : singular[i] ? std::numeric_limits<double>::infinity()
                           : inverse(i, i);
  }
  return out;
}

}  // namespace

std::string ObservabilityReport::Summary() const {
  std::string out;
  for (int i = 0; i < kP; ++i) {
    if (!parameters[i].determined && !parameters[i].advice.empty())
      out += parameters[i].advice + "\n";
  }
  if (out.empty()) out = "all free parameters are determined by this flight\n";
  bool limited = false;
  for (int i = 0; i < kP; ++i) {
    if (parameters[i].trajectory_note.empty()) continue;
    out += parameters[i].trajectory_note + "\n";
    limited = true;
  }
  if (limited) {
    out +=
        "The INS wander the solver allows for (the manifest's "
        "trajectory.position_error_sigma_m, and solver.ins_sigma_* with the attitude "
        "correction) takes up what the flight shows of these: a better trajectory narrows them "
        "(post-processed against a nearby base station, ground control), and so does stating "
        "a smaller wander when the INS is known to be better.\n";
  }
  return out;
}

ObservabilityReport AnalyzeObservability(const ParameterMatrix& normal,
                                         const ParameterMatrix& covariance,
                                         const std::array<bool, kP>& fixed,
                                         const SolverOptions& options,
                                         const ParameterMatrix* normal_exact_trajectory) {
  ObservabilityReport report;
  const std::vector<bool> held(fixed.begin(), fixed.end());
  const detail::ScaledFreeEigen scaled(normal, held);
  ParameterVector inverse_free, inverse_exact;
  if (normal_exact_trajectory != nullptr) {
    inverse_free = FreeInverseDiagonal(scaled, fixed);
    inverse_exact =
        FreeInverseDiagonal(detail::ScaledFreeEigen(*normal_exact_trajectory, held), fixed);
  }
  const std::vector<int>& free = scaled.free;
  const int n = static_cast<int>(free.size());
  if (n > 0) {
    const Eigen::VectorXd ev = scaled.eig.eigenvalues();
    report.condition_number =
        ev(0) > 0 ? ev(n - 1) / ev(0) : std::numeric_limits<double>::infinity();
    for (int a = 0; a < n; ++a) {
      report.normal_eigenvalues(free[a]) = ev(a);
      for (int b = 0; b < n; ++b)
        report.normal_eigenvectors(free[b], free[a]) = scaled.eig.eigenvectors()(b, a);
    }
  }
  for (int i = 0; i < kP; ++i) {
    ParameterVerdict& v = report.parameters[i];
    if (fixed[i]) {
      v.determined = true;
      v.sigma = 0.0;
      continue;
    }
    const double var = covariance(i, i);
    v.sigma = std::isfinite(var) ? std::sqrt(std::max(0.0, var))
                                 : std::numeric_limits<double>::infinity();
    v.variance_inflation = normal(i, i) > 0 && std::isfinite(var) && var > 0
                               ? std::sqrt(var * normal(i, i))
                               : std::numeric_limits<double>::infinity();
    double best = 0.0;
    for (int j = 0; j < kP; ++j) {
      if (j == i || fixed[j]) continue;
      const double c = covariance(i, j) / std::sqrt(covariance(i, i) * covariance(j, j));
      if (std::isfinite(c) && std::abs(c) > std::abs(best)) {
        best = c;
        v.most_correlated_with = j;
      }
    }
    v.correlation = best;
    if (normal_exact_trajectory != nullptr && inverse_exact(i) > 0 &&
        std::isfinite(inverse_exact(i)) && std::isfinite(inverse_free(i))) {
      v.trajectory_inflation = std::sqrt(inverse_free(i) / inverse_exact(i));
    }
    const double limit = IsAngle(i)  ? options.max_sigma_angle_deg
                         : IsTime(i) ? options.max_sigma_time_offset_s
                                     : options.max_sigma_lever_m;
    v.determined = std::isfinite(v.sigma) && v.sigma <= limit;
  }
  // A parameter tied (|correlation| > max_correlation) to an undetermined one is only known
  // through whatever holds that one (a prior, the initial value): not determined either.
  std::array<bool, kP> determined_by_sigma;
  for (int i = 0; i < kP; ++i) determined_by_sigma[i] = report.parameters[i].determined;
  for (int i = 0; i < kP; ++i) {
    ParameterVerdict& v = report.parameters[i];
    if (fixed[i] || !v.determined) continue;
    for (int j = 0; j < kP; ++j) {
      if (j == i || fixed[j] || determined_by_sigma[j]) continue;
      const double c = covariance(i, j) / std::sqrt(covariance(i, i) * covariance(j, j));
      if (std::isfinite(c) && std::abs(c) > options.max_correlation) {
        v.determined = false;
        v.most_correlated_with = j;
        v.correlation = c;
      }
    }
  }
  for (int i = 0; i < kP; ++i) {
    ParameterVerdict& v = report.parameters[i];
    if (!fixed[i] && !v.determined) v.advice = AdviceFor(i, v);
    if (!fixed[i] && v.determined && v.trajectory_inflation >= kTrajectoryLimitedInflation)
      v.trajectory_note = TrajectoryNoteFor(i, v.trajectory_inflation);
  }
  return report;
}
}  // namespace boresight
