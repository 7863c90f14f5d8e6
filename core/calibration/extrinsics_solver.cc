#include "core/calibration/extrinsics_solver.h"

#include <ceres/ceres.h>
#include <ceres/product_manifold.h>
#include <ceres/sphere_manifold.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "core/util/error.h"

namespace boresight {
namespace {

constexpr double kDegPerRad = 180.0 / kPi;
constexpr int kP = kSolverParameterCount;
using ParamBy3 = Eigen::Matrix<double, kP, 3>;

bool IsAngle(int i) { return i < 3; }
bool IsTime(int i) { return i == kTimeOffsetIndex; }
// Solver units (rad, m, s) per reported unit (deg, m, s).
double ToSolverUnits(int i) { return IsAngle(i) ? 1.0 / kDegPerRad : 1.0; }
const char* UnitOf(int i) { return IsAngle(i) ? " deg" : IsTime(i) ? " s" : " m"; }

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// R = Rz(yaw) Ry(pitch) Rx(roll), angles in radians, row-major 3x3 into r.
template <typename T>
void RotationFromRpy(const T* rpy, T* r) {
  using std::cos;
  using std::sin;
  const T cr = cos(rpy[0]), sr = sin(rpy[0]);
  const T cp = cos(rpy[1]), sp = sin(rpy[1]);
  const T cy = cos(rpy[2]), sy = sin(rpy[2]);
  r[0] = cy * cp;
  r[1] = cy * sp * sr - sy * cr;
  r[2] = cy * sp * cr + sy * sr;
  r[3] = sy * cp;
  r[4] = sy * sp * sr + cy * cr;
  r[5] = sy * sp * cr - cy * sr;
  r[6] = -sp;
  r[7] = cp * sr;
  r[8] = cp * cr;
}

// Residual n . (R_lb (I + dt [w]x) q + t + dt v) - d with q = R_bl p + lever and dt the time
// offset correction minus the one the pose was taken at, rewritten as
// (R_lb^T n) . (q + dt w x q) + n . t + dt n . v - d.
struct PointToPlaneResidual {
  PointToPlaneResidual(const SolverPoint& point)
      : p(point.point_in_lidar_m),
        r_lb(point.local_from_body_rotation),
        t(point.local_from_body_translation_m),
        v(point.velocity_local_mps),
        w(point.angular_rate_body_radps),
        posed_dt(point.posed_time_offset_s) {}

  template <typename T>
  bool operator()(const T* params, const T* plane, T* residual) const {
    const T* normal = plane;
    T r[9];
    RotationFromRpy(params, r);
    T q[3];
    for (int i = 0; i < 3; ++i) {
      q[i] = r[3 * i] * p.x() + r[3 * i + 1] * p.y() + r[3 * i + 2] * p.z() + params[3 + i];
    }
    const T dt = params[kTimeOffsetIndex] - T(posed_dt);
    const T moved[3] = {q[0] + dt * (w.y() * q[2] - w.z() * q[1]),
                        q[1] + dt * (w.z() * q[0] - w.x() * q[2]),
                        q[2] + dt * (w.x() * q[1] - w.y() * q[0])};
    T value = -plane[3];
    for (int i = 0; i < 3; ++i) {
      // (R_lb^T n)_i = sum_k R_lb(k, i) n_k
      const T m = r_lb(0, i) * normal[0] + r_lb(1, i) * normal[1] + r_lb(2, i) * normal[2];
      value += m * moved[i] + normal[i] * (t(i) + dt * v(i));
    }
    residual[0] = value;
    return true;
  }

  Eigen::Vector3d p;
  Eigen::Matrix3d r_lb;
  Eigen::Vector3d t;
  Eigen::Vector3d v;
  Eigen::Vector3d w;
  double posed_dt;
};

// A prior value on one solver parameter (a lever-arm prior, the time offset's, or a weak
// stabilizing prior on any parameter), in the solver's units.
struct ParameterPriorResidual {
  int component;  // 0 .. kP-1 (roll .. time offset)
  double value;   // rad, m or s
  double weight;  // point_sigma / prior_sigma, per solver unit
  template <typename T>
  bool operator()(const T* extrinsics, T* residual) const {
    residual[0] = (extrinsics[component] - T(value)) * T(weight);
    return true;
  }
};

class CallbackAdapter : public ceres::IterationCallback {
 public:
  CallbackAdapter(const double* extrinsics, const SolverIterationCallback* callback,
                  std::vector<SolverIteration>* log, bool* cancelled)
      : extrinsics_(extrinsics), callback_(callback), log_(log), cancelled_(cancelled) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    SolverIteration it;
    it.iteration = s.iteration;
    it.cost = s.cost;
    it.cost_change = s.cost_change;
    it.gradient_norm = s.gradient_norm;
    it.step_norm = s.step_norm;
    it.step_successful = s.step_is_successful;
    for (int i = 0; i < 6; ++i)
      it.estimate[i] = IsAngle(i) ? extrinsics_[i] * kDegPerRad : extrinsics_[i];
    it.time_offset_s = extrinsics_[kTimeOffsetIndex];
    log_->push_back(it);
    if (*callback_ && !(*callback_)(it)) {
      *cancelled_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const double* extrinsics_;
  const SolverIterationCallback* callback_;
  std::vector<SolverIteration>* log_;
  bool* cancelled_;
};

// Two unit vectors completing n to an orthonormal basis.
void TangentBasis(const Eigen::Vector3d& n, Eigen::Vector3d* b1, Eigen::Vector3d* b2) {
  const Eigen::Vector3d a =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *b1 = n.cross(a).normalized();
  *b2 = n.cross(*b1);
}

double RobustWeight(RobustLoss loss, double scale, double r) {
  const double a = std::abs(r);
  switch (loss) {
    case RobustLoss::kNone:
      return 1.0;
    case RobustLoss::kHuber:
      return a <= scale ? 1.0 : scale / a;
    case RobustLoss::kCauchy:
      return 1.0 / (1.0 + (r / scale) * (r / scale));
  }
  return 1.0;
}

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
  Require(num_threads >= 1, "solver.num_threads must be >= 1");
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
  Require(std::isfinite(stabilizing_time_offset_s),
          "solver.stabilizing_time_offset_s must be finite");
}

ResidualStatistics ResidualStatistics::Of(std::vector<double> residuals_m) {
  ResidualStatistics s;
  s.count = residuals_m.size();
  if (residuals_m.empty()) return s;
  double sum2 = 0;
  for (double& r : residuals_m) {
    sum2 += r * r;
    r = std::abs(r);
  }
  s.rms_m = std::sqrt(sum2 / residuals_m.size());
  std::sort(residuals_m.begin(), residuals_m.end());
  auto q = [&](double f) {
    const double pos = f * (residuals_m.size() - 1);
    const std::size_t k = static_cast<std::size_t>(pos);
    const double frac = pos - k;
    return k + 1 < residuals_m.size() ? residuals_m[k] * (1 - frac) + residuals_m[k + 1] * frac
                                      : residuals_m[k];
  };
  s.q0_m = residuals_m.front();
  s.q1_m = q(0.25);
  s.median_m = q(0.5);
  s.q3_m = q(0.75);
  s.q4_m = residuals_m.back();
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
      << " +- " << sigma[i]
      << (observability.parameters[i].determined ? "" : "  (not determined)") << "\n";
  }
  if (!message.empty()) s << "  " << message << "\n";
  return s.str();
}

std::string ObservabilityReport::Summary() const {
  std::string out;
  for (int i = 0; i < kP; ++i) {
    if (!parameters[i].determined && !parameters[i].advice.empty())
      out += parameters[i].advice + "\n";
  }
  return out.empty() ? "all free parameters are determined by this flight\n" : out;
}

ObservabilityReport AnalyzeObservability(const ParameterMatrix& normal,
                                         const ParameterMatrix& covariance,
                                         const std::array<bool, kP>& fixed,
                                         const SolverOptions& options) {
  ObservabilityReport report;
  std::vector<int> free;
  for (int i = 0; i < kP; ++i) {
    if (!fixed[i]) free.push_back(i);
  }
  const int n = static_cast<int>(free.size());
  if (n > 0) {
    Eigen::MatrixXd s(n, n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) s(a, b) = normal(free[a], free[b]);
    Eigen::VectorXd d(n);
    for (int a = 0; a < n; ++a) d(a) = s(a, a) > 0 ? 1.0 / std::sqrt(s(a, a)) : 0.0;
    const Eigen::MatrixXd scaled = d.asDiagonal() * s * d.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
    const Eigen::VectorXd ev = eig.eigenvalues();
    report.condition_number =
        ev(0) > 0 ? ev(n - 1) / ev(0) : std::numeric_limits<double>::infinity();
    for (int a = 0; a < n; ++a) {
      report.normal_eigenvalues(free[a]) = ev(a);
      for (int b = 0; b < n; ++b)
        report.normal_eigenvectors(free[b], free[a]) = eig.eigenvectors()(b, a);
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
  }
  return report;
}

namespace {
// Of a symmetric positive semi-definite 3x3 matrix; directions below 1e-12 of the largest
// singular value count as empty.
Eigen::Matrix3d PseudoInverse3(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d inv = svd.singularValues();
  for (int k = 0; k < 3; ++k)
    inv(k) = inv(k) > 1e-12 * svd.singularValues()(0) ? 1.0 / inv(k) : 0.0;
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

SolverResult SolveOnce(const std::vector<SolverPoint>& points,
                       const std::vector<Eigen::Vector4d>& initial_planes,
                       const Extrinsics& initial, double initial_time_offset_s,
                       const SolverOptions& options, const SolverIterationCallback& callback);
}  // namespace

constexpr int kOutlierPasses = 3;  // solves after the first, at most

double PointToPlaneDistance(const SolverPoint& p, const Rigid3d& body_from_lidar,
                            const Eigen::Vector4d& plane, double time_offset_s) {
  const double dt = time_offset_s - p.posed_time_offset_s;
  const Eigen::Vector3d q = body_from_lidar * p.point_in_lidar_m;
  const Eigen::Vector3d x =
      p.local_from_body_rotation * (q + dt * p.angular_rate_body_radps.cross(q)) +
      p.local_from_body_translation_m + dt * p.velocity_local_mps;
  return plane.head<3>().dot(x) - plane(3);
}

SolverResult SolveExtrinsics(const std::vector<SolverPoint>& points,
                             const std::vector<Eigen::Vector4d>& initial_planes,
                             const Extrinsics& initial, const SolverOptions& options,
                             const SolverIterationCallback& callback,
                             double initial_time_offset_s) {
  options.Check();
  Require(std::isfinite(initial_time_offset_s), "solver: the initial time offset must be finite");
  SolverResult result =
      SolveOnce(points, initial_planes, initial, initial_time_offset_s, options, callback);
  if (options.outlier_rejection_sigma <= 0) return result;
  // Points beyond k robust sigmas of the latest solve (wrongly associated pieces, edges) are
  // left out and the solve repeated from its result, a few times, re-admitting points that
  // fit again; never a group's last points.
  SolverOptions again = options;
  if (!again.has_stabilizing_center) {
    again.has_stabilizing_center = true;
    again.stabilizing_center = initial;
  }
  std::vector<SolverIteration> iterations = result.iterations;
  const double initial_cost = result.initial_cost;
  const ResidualStatistics residuals_before = result.residuals_before;
  std::vector<char> kept_before(points.size(), 1);
  for (int pass = 0; pass < kOutlierPasses; ++pass) {
    if (result.cancelled || !std::isfinite(result.final_cost)) break;
    const Rigid3d body_from_lidar = result.estimate.ToBodyFromLidar();
    std::vector<double> abs_r(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      abs_r[i] = std::abs(PointToPlaneDistance(points[i], body_from_lidar,
                                               result.planes[points[i].group], result.time_offset_s));
    std::vector<double> sorted = abs_r;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double limit =
        std::max(options.outlier_rejection_sigma * 1.4826 * sorted[sorted.size() / 2],
                 options.outlier_floor_m);
    std::vector<int> kept_per_group(initial_planes.size(), 0);
    for (std::size_t i = 0; i < points.size(); ++i)
      kept_per_group[points[i].group] += abs_r[i] <= limit;
    std::vector<char> keep(points.size(), 0);
    std::vector<SolverPoint> kept;
    kept.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      keep[i] = abs_r[i] <= limit || kept_per_group[points[i].group] < 3;
      if (keep[i]) kept.push_back(points[i]);
    }
    if (keep == kept_before) break;
    kept_before = keep;
    const int offset = iterations.empty() ? 0 : iterations.back().iteration + 1;
    const SolverIterationCallback renumbered = [&](const SolverIteration& it) {
      if (!callback) return true;
      SolverIteration shifted = it;
      shifted.iteration += offset;
      return callback(shifted);
    };
    SolverResult next = SolveOnce(kept, result.planes, result.estimate, result.time_offset_s,
                                  again, renumbered);
    for (SolverIteration& it : next.iterations) {
      it.iteration += offset;
      iterations.push_back(it);
    }
    result = std::move(next);
    result.outliers_rejected = points.size() - kept.size();
    result.outlier_limit_m = limit;
  }
  result.iterations = std::move(iterations);
  result.initial = initial;
  result.initial_time_offset_s = initial_time_offset_s;
  result.initial_cost = initial_cost;
  result.residuals_before = residuals_before;
  return result;
}

namespace {
SolverResult SolveOnce(const std::vector<SolverPoint>& points,
                       const std::vector<Eigen::Vector4d>& initial_planes,
                       const Extrinsics& initial, double initial_time_offset_s,
                       const SolverOptions& options, const SolverIterationCallback& callback) {
  const int group_count = static_cast<int>(initial_planes.size());
  Require(!points.empty(), "solver: no points on associated planes");
  Require(group_count > 0, "solver: no plane groups");
  for (const SolverPoint& p : points) {
    Require(p.group >= 0 && p.group < group_count, "solver: point with a bad plane group index");
  }

  SolverResult result;
  result.initial = initial;
  result.initial_time_offset_s = initial_time_offset_s;
  result.point_count = points.size();
  result.group_count = group_count;
  // The time offset is held when asked, or when no point moves with it (clouds without a
  // trajectory, a hovering platform).
  std::array<bool, kP> fixed = options.AllFixed();
  bool any_motion = false;
  for (const SolverPoint& p : points) {
    if (p.velocity_local_mps.squaredNorm() > 0 || p.angular_rate_body_radps.squaredNorm() > 0) {
      any_motion = true;
      break;
    }
  }
  if (!any_motion) fixed[kTimeOffsetIndex] = true;
  result.time_offset_estimated = !fixed[kTimeOffsetIndex];

  double extrinsics[kP];  // solver units: rad, m, s
  for (int i = 0; i < 6; ++i) extrinsics[i] = IsAngle(i) ? DegToRad(initial[i]) : initial[i];
  extrinsics[kTimeOffsetIndex] = initial_time_offset_s;
  std::vector<Eigen::Vector4d> planes(group_count);  // normal (unit), offset
  for (int g = 0; g < group_count; ++g) {
    Require(initial_planes[g].head<3>().norm() > 0.5, "solver: initial plane without a normal");
    planes[g].head<3>() = initial_planes[g].head<3>().normalized();
    planes[g](3) = initial_planes[g](3) / initial_planes[g].head<3>().norm();
  }

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  std::vector<ceres::CostFunction*> cost_functions;
  cost_functions.reserve(points.size());
  for (const SolverPoint& p : points) {
    auto* cost =
        new ceres::AutoDiffCostFunction<PointToPlaneResidual, 1, kP, 4>(new PointToPlaneResidual(p));
    cost_functions.push_back(cost);
    ceres::LossFunction* loss = nullptr;
    const double s = options.loss_scale_m;
    if (options.loss == RobustLoss::kHuber) loss = new ceres::HuberLoss(s);
    if (options.loss == RobustLoss::kCauchy) loss = new ceres::CauchyLoss(s);
    problem.AddResidualBlock(cost, loss, extrinsics, planes[p.group].data());
  }
  using PlaneManifold =
      ceres::ProductManifold<ceres::SphereManifold<3>, ceres::EuclideanManifold<1>>;
  for (int g = 0; g < group_count; ++g) {
    problem.SetManifold(planes[g].data(), new PlaneManifold(ceres::SphereManifold<3>(),
                                                            ceres::EuclideanManifold<1>()));
  }
  std::vector<ParameterPriorResidual> priors;
  for (int i = 0; i < 3; ++i) {
    const LeverArmPrior& prior = options.lever_arm_prior[i];
    if (!prior.enabled || fixed[3 + i]) continue;
    priors.push_back({3 + i, prior.value_m, options.point_sigma_m / prior.sigma_m});
  }
  const LeverArmPrior& time_prior = options.time_offset_prior;
  if (time_prior.enabled && !fixed[kTimeOffsetIndex]) {
    priors.push_back(
        {kTimeOffsetIndex, time_prior.value_m, options.point_sigma_m / time_prior.sigma_m});
  }
  for (int i = 0; i < kP; ++i) {
    // The time offset's stabilizing prior: its search range as 1 sigma, at the manifest's value.
    const double sigma = IsAngle(i)  ? DegToRad(options.stabilizing_sigma_deg)
                         : IsTime(i) ? options.time_offset_range_s
                                     : options.stabilizing_sigma_m;
    if (fixed[i] || sigma <= 0) continue;
    if (i >= 3 && i < 6 && options.lever_arm_prior[i - 3].enabled) continue;
    if (IsTime(i) && time_prior.enabled) continue;
    const double center = IsTime(i)                         ? options.stabilizing_time_offset_s
                          : !options.has_stabilizing_center ? extrinsics[i]
                          : IsAngle(i) ? DegToRad(options.stabilizing_center[i])
                                       : options.stabilizing_center[i];
    priors.push_back({i, center, options.point_sigma_m / sigma});
  }
  for (const ParameterPriorResidual& prior : priors) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ParameterPriorResidual, 1, kP>(
            new ParameterPriorResidual(prior)),
        nullptr, extrinsics);
  }
  std::vector<int> fixed_indices;
  for (int i = 0; i < kP; ++i) {
    if (fixed[i]) fixed_indices.push_back(i);
  }
  if (fixed_indices.size() == static_cast<std::size_t>(kP)) {
    problem.SetParameterBlockConstant(extrinsics);
  } else if (!fixed_indices.empty()) {
    problem.SetManifold(extrinsics, new ceres::SubsetManifold(kP, fixed_indices));
  }

  // Plain residuals before.
  auto residuals_now = [&]() {
    std::vector<double> r(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double* params[2] = {extrinsics, planes[points[i].group].data()};
      cost_functions[i]->Evaluate(params, &r[i], nullptr);
    }
    return r;
  };
  result.residuals_before = ResidualStatistics::Of(residuals_now());

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (int g = 0; g < group_count; ++g) ordering->AddElementToGroup(planes[g].data(), 0);
  ordering->AddElementToGroup(extrinsics, 1);
  solver_options.linear_solver_ordering.reset(ordering);
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.gradient_tolerance = 1e-14;
  solver_options.num_threads = options.num_threads;
  solver_options.update_state_every_iteration = true;
  solver_options.logging_type = ceres::SILENT;
  bool cancelled = false;
  CallbackAdapter adapter(extrinsics, &callback, &result.iterations, &cancelled);
  solver_options.callbacks.push_back(&adapter);

  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  result.cancelled = cancelled;
  result.converged = summary.termination_type == ceres::CONVERGENCE && !cancelled;
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  for (int i = 0; i < 6; ++i)
    result.estimate[i] = IsAngle(i) ? extrinsics[i] * kDegPerRad : extrinsics[i];
  result.time_offset_s = extrinsics[kTimeOffsetIndex];
  result.planes.resize(group_count);
  for (int g = 0; g < group_count; ++g) result.planes[g] = planes[g];
  result.message = summary.BriefReport();
  if (summary.termination_type == ceres::FAILURE || !std::isfinite(summary.final_cost)) {
    result.usable = false;
    result.message = "solver failed: " + summary.message;
    result.covariance.setConstant(std::numeric_limits<double>::infinity());
    return result;
  }
  const std::vector<double> residuals = residuals_now();
  result.residuals_after = ResidualStatistics::Of(residuals);

  // --- covariance: Schur complement of the IRLS normal matrix, planes marginalised --------
  // Jacobians in deg (angles) and m; plane tangent space: 2 normal directions + offset.
  ParameterMatrix h_ee = ParameterMatrix::Zero();
  std::vector<ParamBy3> h_ep(group_count, ParamBy3::Zero());
  std::vector<Eigen::Matrix3d> h_pp(group_count, Eigen::Matrix3d::Zero());
  std::vector<Eigen::Vector3d> b1(group_count), b2(group_count);
  for (int g = 0; g < group_count; ++g) TangentBasis(planes[g].head<3>(), &b1[g], &b2[g]);
  struct ClusterScore {
    int group;
    ParameterVector e = ParameterVector::Zero();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
  };
  std::map<std::tuple<int, int, long>, ClusterScore> clusters;
  // Per (plane group, line): its share of the normal matrix and of the gradient, for the
  // jackknife below.
  struct PlaneLineBlock {
    int group = 0;
    ParameterMatrix h_ee = ParameterMatrix::Zero();
    ParamBy3 h_ep = ParamBy3::Zero();
    Eigen::Matrix3d h_pp = Eigen::Matrix3d::Zero();
    ParameterVector b_e = ParameterVector::Zero();
    Eigen::Vector3d b_p = Eigen::Vector3d::Zero();
  };
  std::map<std::pair<int, int>, PlaneLineBlock> plane_lines;
  double weighted_sum2 = 0.0;
  double weight_sum = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int g = points[i].group;
    const double* params[2] = {extrinsics, planes[g].data()};
    double r;
    double j_e[kP], j_plane[4];
    double* jac[2] = {j_e, j_plane};
    cost_functions[i]->Evaluate(params, &r, jac);
    ParameterVector je;
    for (int k = 0; k < kP; ++k) je(k) = j_e[k] * ToSolverUnits(k);
    for (int k = 0; k < kP; ++k) {
      if (fixed[k]) je(k) = 0.0;
    }
    const Eigen::Vector3d jn(j_plane[0], j_plane[1], j_plane[2]);
    const Eigen::Vector3d jp(jn.dot(b1[g]), jn.dot(b2[g]), j_plane[3]);
    const double w = RobustWeight(options.loss, options.loss_scale_m, r);
    h_ee += w * je * je.transpose();
    h_ep[g] += w * je * jp.transpose();
    h_pp[g] += w * jp * jp.transpose();
    weighted_sum2 += w * r * r;
    weight_sum += w;
    const long slot = static_cast<long>(std::floor(points[i].time_s / options.cluster_duration_s));
    ClusterScore& c = clusters[{g, points[i].line_id, slot}];
    c.group = g;
    c.e += w * r * je;
    c.p += w * r * jp;
    if (options.jackknife) {
      PlaneLineBlock& b = plane_lines[{g, points[i].line_id}];
      b.group = g;
      b.h_ee += w * je * je.transpose();
      b.h_ep += w * je * jp.transpose();
      b.h_pp += w * jp * jp.transpose();
      b.b_e += w * r * je;
      b.b_p += w * r * jp;
    }
  }
  int free_count = 0;
  for (int k = 0; k < kP; ++k) free_count += fixed[k] ? 0 : 1;
  const double dof = static_cast<double>(points.size()) - free_count - 3.0 * group_count;
  result.sigma0_m =
      dof > 0 ? std::sqrt(weighted_sum2 / dof) : std::numeric_limits<double>::quiet_NaN();
  for (const ParameterPriorResidual& p : priors) {
    // The prior enters with the weight it has in the cost (point_sigma / prior_sigma).
    const double unit = ToSolverUnits(p.component);  // the weight per deg for angles
    h_ee(p.component, p.component) += p.weight * p.weight * unit * unit;
  }
  ParameterMatrix schur = h_ee;
  std::vector<Eigen::Matrix3d> h_pp_inv(group_count);
  for (int g = 0; g < group_count; ++g) {
    h_pp_inv[g] = PseudoInverse3(h_pp[g]);
    schur -= h_ep[g] * h_pp_inv[g] * h_ep[g].transpose();
  }
  schur = 0.5 * (schur + schur.transpose()).eval();

  // Inverse over the free parameters; directions without information get infinite variance.
  std::vector<int> free;
  for (int k = 0; k < kP; ++k) {
    if (!fixed[k]) free.push_back(k);
  }
  const int n = static_cast<int>(free.size());
  ParameterMatrix schur_inv = ParameterMatrix::Zero();
  std::array<bool, kP> singular;
  singular.fill(false);
  if (n > 0) {
    Eigen::MatrixXd s(n, n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) s(a, b) = schur(free[a], free[b]);
    Eigen::VectorXd d(n);
    for (int a = 0; a < n; ++a) d(a) = s(a, a) > 0 ? 1.0 / std::sqrt(s(a, a)) : 0.0;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(d.asDiagonal() * s * d.asDiagonal());
    Eigen::VectorXd inv(n);
    for (int a = 0; a < n; ++a) {
      if (eig.eigenvalues()(a) > 1e-10 && d(a) > 0) {
        inv(a) = 1.0 / eig.eigenvalues()(a);
      } else {
        inv(a) = 0.0;
        for (int b = 0; b < n; ++b) {
          if (std::abs(eig.eigenvectors()(b, a)) > 0.1) singular[free[b]] = true;
        }
      }
    }
    for (int a = 0; a < n; ++a) {
      if (d(a) == 0) singular[free[a]] = true;
    }
    const Eigen::MatrixXd s_inv = d.asDiagonal() * eig.eigenvectors() * inv.asDiagonal() *
                                  eig.eigenvectors().transpose() * d.asDiagonal();
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) schur_inv(free[a], free[b]) = s_inv(a, b);
  }
  const double sigma0_sq = std::isfinite(result.sigma0_m) ? result.sigma0_m * result.sigma0_m : 0.0;
  ParameterMatrix formal = sigma0_sq * schur_inv;
  // Cluster-robust (sandwich) covariance of the extrinsics.
  ParameterMatrix sandwich = ParameterMatrix::Zero();
  for (const auto& [key, c] : clusters) {
    const ParameterVector u =
        schur_inv * (c.e - h_ep[c.group] * h_pp_inv[c.group] * c.p);
    sandwich += u * u.transpose();
  }
  const double cluster_count = static_cast<double>(clusters.size());
  if (cluster_count > 1) sandwich *= cluster_count / (cluster_count - 1.0);
  // Delete-one-(plane, line) jackknife: the step of the extrinsics when one line's points of
  // one plane are left out (one Newton step from the solution with that plane re-fitted to
  // the rest), Var = (C - 1) / C * sum (d - mean)(d - mean)^T over the C blocks. Unlike the
  // sandwich it sees the error a plane's own fit hides when the plane is seen in few lines.
  ParameterMatrix jackknife = ParameterMatrix::Zero();
  if (options.jackknife &&
      plane_lines.size() >= static_cast<std::size_t>(options.jackknife_min_blocks)) {
    std::vector<int> known;  // free and determined parameters
    for (int k = 0; k < kP; ++k) {
      if (!fixed[k] && !singular[k]) known.push_back(k);
    }
    const int m = static_cast<int>(known.size());
    std::vector<ParameterVector> steps;
    steps.reserve(plane_lines.size());
    for (const auto& [key, b] : plane_lines) {
      const int g = b.group;
      const ParamBy3 ep = h_ep[g] - b.h_ep;
      const Eigen::Matrix3d pp_inv = PseudoInverse3(h_pp[g] - b.h_pp);
      const ParameterMatrix s_without = schur +
                                                    h_ep[g] * h_pp_inv[g] * h_ep[g].transpose() -
                                                    b.h_ee - ep * pp_inv * ep.transpose();
      const ParameterVector rhs = b.b_e - ep * pp_inv * b.b_p;
      Eigen::MatrixXd s(m, m);
      Eigen::VectorXd r(m);
      for (int a = 0; a < m; ++a) {
        r(a) = rhs(known[a]);
        for (int c = 0; c < m; ++c) s(a, c) = s_without(known[a], known[c]);
      }
      ParameterVector step = ParameterVector::Zero();
      if (m > 0) {
        const Eigen::VectorXd x = s.ldlt().solve(r);
        for (int a = 0; a < m; ++a) step(known[a]) = x(a);
      }
      steps.push_back(step);
    }
    ParameterVector mean = ParameterVector::Zero();
    for (const auto& d : steps) mean += d;
    mean /= static_cast<double>(steps.size());
    for (const auto& d : steps) jackknife += (d - mean) * (d - mean).transpose();
    jackknife *= (static_cast<double>(steps.size()) - 1.0) / static_cast<double>(steps.size());
  }
  ParameterVector inflate = ParameterVector::Ones();
  for (int k = 0; k < kP; ++k) {
    const double robust = std::max(sandwich(k, k), jackknife(k, k));
    if (formal(k, k) > 0 && robust > formal(k, k)) inflate(k) = std::sqrt(robust / formal(k, k));
  }
  result.covariance = inflate.asDiagonal() * formal * inflate.asDiagonal();
  {
    std::set<int> lines;
    for (const SolverPoint& p : points) lines.insert(p.line_id);
    const double n_lines = static_cast<double>(std::max<std::size_t>(1, lines.size()));
    const double ins[3] = {options.ins_sigma_roll_pitch_deg, options.ins_sigma_roll_pitch_deg,
                           options.ins_sigma_heading_deg};
    for (int k = 0; k < 3; ++k) {
      if (!fixed[k]) result.covariance(k, k) += ins[k] * ins[k] / n_lines;
    }
  }
  for (int k = 0; k < kP; ++k) {
    if (singular[k]) {
      result.covariance.row(k).setConstant(std::numeric_limits<double>::infinity());
      result.covariance.col(k).setConstant(std::numeric_limits<double>::infinity());
    }
  }
  result.correlation.setIdentity();
  for (int a = 0; a < kP; ++a) {
    for (int b = 0; b < kP; ++b) {
      if (a == b || fixed[a] || fixed[b] || singular[a] || singular[b]) continue;
      const double den = std::sqrt(result.covariance(a, a) * result.covariance(b, b));
      result.correlation(a, b) = den > 0 ? result.covariance(a, b) / den : 0.0;
    }
  }
  result.observability =
      AnalyzeObservability(schur / std::max(sigma0_sq, 1e-30), result.covariance, fixed, options);
  result.usable = !cancelled && std::isfinite(result.sigma0_m);
  for (int k = 0; k < 6; ++k) {
    if (!std::isfinite(result.estimate[k])) result.usable = false;
  }
  if (!std::isfinite(result.time_offset_s)) result.usable = false;
  if (cancelled)
    result.message = "cancelled after " + std::to_string(result.iterations.size()) + " iterations";
  return result;
}

}  // namespace

}  // namespace boresight
