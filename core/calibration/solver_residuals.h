#pragma once
// The residuals of one solve (internal to the calibration layer; solver_problem.cc builds the
// Ceres problem from them): point-to-plane, with the trajectory correction's knots or without,
// as automatic-derivative functors and as the analytic cost functions the solver uses by
// default (solver.analytic_derivatives), checked against each other in the solver tests; the
// parameter priors; the knots' Gauss-Markov prior (position and, with the attitude
// correction, attitude).

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/calibration/extrinsics_solver.h"
#include "core/util/parallel.h"

namespace boresight::detail {

constexpr int kP = kSolverParameterCount;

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
        posed_dt(point.posed_time_offset_s),
        sqrt_weight(std::sqrt(point.weight)) {}

  // The weighted residual (sqrt(weight) times the distance).
  template <typename T>
  bool operator()(const T* params, const T* plane, T* residual) const {
    Evaluate(params, plane, static_cast<const T*>(nullptr), residual);
    residual[0] *= T(sqrt_weight);
    return true;
  }
  // The distance, unweighted. With an INS attitude correction `dtheta` (small rotation of the
  // body about its origin, body frame, rad; nullptr = none): n . (R_lb (I + [dtheta]x) A q) = (m +
  // m x dtheta) . A q with m = R_lb^T n, so the rotated body-frame normal takes m's place in the
  // first term.
  template <typename T>
  bool Evaluate(const T* params, const T* plane, const T* dtheta, T* residual) const {
    T m[3];
    for (int i = 0; i < 3; ++i) {
      // (R_lb^T n)_i = sum_k R_lb(k, i) n_k
      m[i] = r_lb(0, i) * plane[0] + r_lb(1, i) * plane[1] + r_lb(2, i) * plane[2];
    }
    if (dtheta != nullptr) {
      const T m0[3] = {m[0], m[1], m[2]};
      m[0] += m0[1] * dtheta[2] - m0[2] * dtheta[1];
      m[1] += m0[2] * dtheta[0] - m0[0] * dtheta[2];
      m[2] += m0[0] * dtheta[1] - m0[1] * dtheta[0];
    }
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
    for (int i = 0; i < 3; ++i) value += m[i] * moved[i] + plane[i] * (t(i) + dt * v(i));
    residual[0] = value;
    return true;
  }

  Eigen::Vector3d p;
  Eigen::Matrix3d r_lb;
  Eigen::Vector3d t;
  Eigen::Vector3d v;
  Eigen::Vector3d w;
  double posed_dt;
  double sqrt_weight;  // of SolverPoint::weight
};

// PointToPlaneResidual with its Jacobians written out. With u = R_bl p, q = u + lever,
// A = I + dt [w]x, m = R_lb^T n and a = A^T m = m + dt (m x w):
//   d/d lever = a;  d/d angle_k = a . (axis_k x u), the axes of Rz Ry Rx being
//   (col 0 of Rz Ry, Rz e_y, e_z);  d/d dt = m . (w x q) + n . v;
//   d/d n = R_lb A q + t + dt v;  d/d offset = -1.
// With a trajectory correction (with_knots): + n . ((1 - u) c_k + u c_k+1), whose
// derivatives are (1 - u) n, u n and its value added to d/d n. With an attitude correction
// as well (with_attitude; parameters 4 and 5): theta = (1 - u) a_k + u a_k+1 (body frame)
// turns the body about its origin, m0 = R_lb^T n: m = m0 + m0 x theta in the terms above,
// d/d a_k = (1 - u) (A q x m0), u (A q x m0), and R_lb (theta x A q) added to d/d n. The
// residual and every derivative are then times sqrt(SolverPoint::weight).
class AnalyticPointToPlane {
  // Every point of a solve evaluates at the same angles: the rotation and the yaw's sine and
  // cosine, kept per thread for the last angles seen (the same bits as computing them anew;
  // about 4 % of a calibration's CPU had gone to these sines and cosines).
  struct RotationCache {
    double rpy[3] = {std::nan(""), std::nan(""), std::nan("")};
    double r[9] = {};
    double cos_yaw = 1.0, sin_yaw = 0.0;
    static const RotationCache& For(const double* rpy) {
      thread_local RotationCache cache;
      if (rpy[0] != cache.rpy[0] || rpy[1] != cache.rpy[1] || rpy[2] != cache.rpy[2]) {
        RotationFromRpy(rpy, cache.r);
        cache.cos_yaw = std::cos(rpy[2]);
        cache.sin_yaw = std::sin(rpy[2]);
        for (int i = 0; i < 3; ++i) cache.rpy[i] = rpy[i];
      }
      return cache;
    }
  };

 public:
  AnalyticPointToPlane(const SolverPoint& point, double fraction)
      : residual_(point), u_(fraction) {}
  bool Evaluate(double const* const* parameters, double* residual, double** jacobians,
                bool with_knots, bool with_attitude = false) const {
    const PointToPlaneResidual& f = residual_;
    const double* params = parameters[0];
    const double* plane = parameters[1];
    const Eigen::Map<const Eigen::Vector3d> n(plane);
    const RotationCache& cache = RotationCache::For(params);
    const double* r = cache.r;
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rot(r);
    const Eigen::Vector3d rotated = rot * f.p;
    const Eigen::Vector3d q = rotated + Eigen::Map<const Eigen::Vector3d>(params + 3);
    const double dt = params[kTimeOffsetIndex] - f.posed_dt;
    const Eigen::Vector3d w_cross_q = f.w.cross(q);
    const Eigen::Vector3d moved = q + dt * w_cross_q;
    Eigen::Vector3d theta = Eigen::Vector3d::Zero();
    if (with_attitude) {
      const Eigen::Map<const Eigen::Vector3d> a0(parameters[4]), a1(parameters[5]);
      theta = (1.0 - u_) * a0 + u_ * a1;
    }
    const Eigen::Vector3d m0 = f.r_lb.transpose() * n;
    const Eigen::Vector3d m = m0 + m0.cross(theta);
    const Eigen::Vector3d position = f.t + dt * f.v;
    Eigen::Vector3d correction = Eigen::Vector3d::Zero();
    if (with_knots) {
      const Eigen::Map<const Eigen::Vector3d> c0(parameters[2]), c1(parameters[3]);
      correction = (1.0 - u_) * c0 + u_ * c1;
    }
    const double sw = f.sqrt_weight;
    residual[0] = sw * (m.dot(moved) + n.dot(position + correction) - plane[3]);
    if (jacobians == nullptr) return true;
    if (jacobians[0] != nullptr) {
      const Eigen::Vector3d a = m + dt * m.cross(f.w);
      const double cy = cache.cos_yaw, sy = cache.sin_yaw;
      const Eigen::Vector3d roll_axis(r[0], r[3], r[6]), pitch_axis(-sy, cy, 0.0);
      double* j = jacobians[0];
      j[0] = sw * a.dot(roll_axis.cross(rotated));
      j[1] = sw * a.dot(pitch_axis.cross(rotated));
      j[2] = sw * a.dot(Eigen::Vector3d::UnitZ().cross(rotated));
      j[3] = sw * a.x();
      j[4] = sw * a.y();
      j[5] = sw * a.z();
      j[kTimeOffsetIndex] = sw * (m.dot(w_cross_q) + n.dot(f.v));
      for (int k = kTimeOffsetIndex + 1; k < kP; ++k) j[k] = 0.0;
    }
    if (jacobians[1] != nullptr) {
      const Eigen::Vector3d d_n = f.r_lb * (moved + theta.cross(moved)) + position + correction;
      jacobians[1][0] = sw * d_n.x();
      jacobians[1][1] = sw * d_n.y();
      jacobians[1][2] = sw * d_n.z();
      jacobians[1][3] = -sw;
    }
    if (with_knots) {
      for (int k = 0; k < 2; ++k) {
        if (jacobians[2 + k] == nullptr) continue;
        const double weight = sw * (k == 0 ? 1.0 - u_ : u_);
        for (int i = 0; i < 3; ++i) jacobians[2 + k][i] = weight * n(i);
      }
    }
    if (with_attitude && (jacobians[4] != nullptr || jacobians[5] != nullptr)) {
      const Eigen::Vector3d moved_cross_m0 = moved.cross(m0);
      for (int k = 0; k < 2; ++k) {
        if (jacobians[4 + k] == nullptr) continue;
        const double weight = sw * (k == 0 ? 1.0 - u_ : u_);
        for (int i = 0; i < 3; ++i) jacobians[4 + k][i] = weight * moved_cross_m0(i);
      }
    }
    return true;
  }

 private:
  PointToPlaneResidual residual_;  // the point's data (and the automatic reference)
  double u_;
};

class PointToPlaneCost : public ceres::SizedCostFunction<1, kP, 4> {
 public:
  explicit PointToPlaneCost(const SolverPoint& point) : f_(point, 0.0) {}
  bool Evaluate(double const* const* parameters, double* residual,
                double** jacobians) const override {
    return f_.Evaluate(parameters, residual, jacobians, false);
  }

 private:
  AnalyticPointToPlane f_;
};

class CorrectedPointToPlaneCost : public ceres::SizedCostFunction<1, kP, 4, 3, 3> {
 public:
  CorrectedPointToPlaneCost(const SolverPoint& point, double fraction) : f_(point, fraction) {}
  bool Evaluate(double const* const* parameters, double* residual,
                double** jacobians) const override {
    return f_.Evaluate(parameters, residual, jacobians, true);
  }

 private:
  AnalyticPointToPlane f_;
};

// The trajectory correction with the INS attitude correction: knots c (m) and a (rad).
class AttitudeCorrectedPointToPlaneCost : public ceres::SizedCostFunction<1, kP, 4, 3, 3, 3, 3> {
 public:
  AttitudeCorrectedPointToPlaneCost(const SolverPoint& point, double fraction)
      : f_(point, fraction) {}
  bool Evaluate(double const* const* parameters, double* residual,
                double** jacobians) const override {
    return f_.Evaluate(parameters, residual, jacobians, true, true);
  }

 private:
  AnalyticPointToPlane f_;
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

// Point-to-plane residual with the trajectory correction at the point's time added to its
// position: the point's knots k, k+1 and its fraction u between them.
struct CorrectedPointToPlaneResidual {
  CorrectedPointToPlaneResidual(const SolverPoint& point, double fraction)
      : base(point), u(fraction) {}
  template <typename T>
  bool operator()(const T* params, const T* plane, const T* knot0, const T* knot1,
                  T* residual) const {
    base.Evaluate(params, plane, static_cast<const T*>(nullptr), residual);
    for (int i = 0; i < 3; ++i) {
      residual[0] += plane[i] * ((1.0 - u) * knot0[i] + u * knot1[i]);
    }
    residual[0] *= T(base.sqrt_weight);
    return true;
  }
  PointToPlaneResidual base;
  double u;
};

// ... and with the attitude correction's knots a_k, a_k+1 (rad) as well.
struct AttitudeCorrectedPointToPlaneResidual {
  AttitudeCorrectedPointToPlaneResidual(const SolverPoint& point, double fraction)
      : base(point), u(fraction) {}
  template <typename T>
  bool operator()(const T* params, const T* plane, const T* knot0, const T* knot1,
                  const T* attitude0, const T* attitude1, T* residual) const {
    T theta[3];
    for (int i = 0; i < 3; ++i) theta[i] = (1.0 - u) * attitude0[i] + u * attitude1[i];
    base.Evaluate(params, plane, theta, residual);
    for (int i = 0; i < 3; ++i) {
      residual[0] += plane[i] * ((1.0 - u) * knot0[i] + u * knot1[i]);
    }
    residual[0] *= T(base.sqrt_weight);
    return true;
  }
  PointToPlaneResidual base;
  double u;
};

// The first knot's prior: weight * c_0, per axis.
struct KnotPriorResidual {
  double weight[3];
  template <typename T>
  bool operator()(const T* knot, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = T(weight[i]) * knot[i];
    return true;
  }
};

// The Gauss-Markov step between knots: weight * (c_k - phi c_k-1), per axis.
struct KnotStepResidual {
  double phi;
  double weight[3];
  template <typename T>
  bool operator()(const T* previous, const T* knot, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = T(weight[i]) * (knot[i] - T(phi) * previous[i]);
    return true;
  }
};

// Several points' residuals as one residual block, each point robust on its own as Ceres
// makes a one-row block robust: the points share their parameter blocks (the same plane and
// knots), `points` are their one-residual cost functions, and `loss` (null: none) is applied
// per point (Ceres applies a block's loss to its squared norm, not per row). Each point's row
// is sqrt(rho') r with the Jacobian sqrt(rho') J (Ceres' correction for rho'' <= 0, as with
// Huber and Cauchy), and one more row, sqrt(sum of rho - rho' r^2) with a zero Jacobian, makes
// the block's cost the points' 0.5 sum rho(r^2): the same cost, gradient and Gauss-Newton
// model as a block per point. Owns neither the points nor the loss.
//
// With `compress_rows`, a block with more rows than parameters (K, its parameter blocks'
// sizes summed) hands Ceres K + 1 rows instead: the Householder QR of [J r] on the evaluating
// thread gives R and z (R^T R = J^T J, R^T z = J^T r) and a last row rho with a zero Jacobian,
// |z|^2 + rho^2 = |r|^2: the same cost, gradient and Gauss-Newton model as the points' rows to
// rounding, and Ceres' Schur elimination, which runs on one thread, reads K + 1 rows per block
// instead of one per point. Without Jacobians the rows are zeros but the last, which carries
// the whole cost. (The normal equations, J^T J factored, take about a quarter of the
// operations but fail here: the plane's ambient columns are nearly collinear, and |z|^2 came
// out above |r|^2 in 2-13 % of `realistic`'s blocks.)
//
// Evaluated on several threads (ParallelPointsEvaluation): Prepare() computes the block at the
// values its parameter blocks hold (SetParameterBlocks) on any thread, and Evaluate() copies
// that result when Ceres asks at the same values (compared, not assumed) and computes anew
// otherwise. Either way the same bits.
class RobustPointsCost : public ceres::CostFunction {
 public:
  RobustPointsCost(std::vector<const ceres::CostFunction*> points, const ceres::LossFunction* loss,
                   bool compress_rows = false)
      : points_(std::move(points)), loss_(loss) {
    *mutable_parameter_block_sizes() = points_.front()->parameter_block_sizes();
    rows_ = static_cast<int>(points_.size()) + (loss_ != nullptr ? 1 : 0);
    for (const int size : parameter_block_sizes()) columns_ += size;
    compressed_ = compress_rows && rows_ > columns_ + 1;
    set_num_residuals(compressed_ ? columns_ + 1 : rows_);
  }
  // Whether Ceres sees the compressed rows (see above).
  bool compressed() const { return compressed_; }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (prepared_ && PreparedAt(parameters) && (jacobians == nullptr || prepared_jacobians_)) {
      std::copy(cache_residuals_.begin(), cache_residuals_.end(), residuals);
      if (jacobians == nullptr) return true;
      const std::vector<int>& sizes = parameter_block_sizes();
      std::size_t offset = 0;
      for (std::size_t b = 0; b < sizes.size(); ++b) {
        const std::size_t count = static_cast<std::size_t>(num_residuals() * sizes[b]);
        if (jacobians[b] != nullptr) {
          std::copy(cache_jacobians_.begin() + offset, cache_jacobians_.begin() + offset + count,
                    jacobians[b]);
        }
        offset += count;
      }
      return true;
    }
    return Compute(parameters, residuals, jacobians);
  }

  // The parameter blocks this block was added to the problem with (for Prepare).
  void SetParameterBlocks(std::vector<double*> blocks) { blocks_ = std::move(blocks); }
  // Computes the block at the values its parameter blocks hold now (with the Jacobians or
  // without) for the next Evaluate() at them. Any thread; one call per block at a time.
  void Prepare(bool jacobians) {
    const std::vector<int>& sizes = parameter_block_sizes();
    cache_values_.clear();
    for (std::size_t b = 0; b < sizes.size(); ++b) {
      cache_values_.insert(cache_values_.end(), blocks_[b], blocks_[b] + sizes[b]);
    }
    cache_residuals_.resize(static_cast<std::size_t>(num_residuals()));
    double* jacobian_blocks[8] = {};  // as many parameter blocks as Compute takes
    if (jacobians) {
      std::size_t total = 0;
      for (const int size : sizes) total += static_cast<std::size_t>(num_residuals() * size);
      cache_jacobians_.resize(total);
      std::size_t offset = 0;
      for (std::size_t b = 0; b < sizes.size(); ++b) {
        jacobian_blocks[b] = cache_jacobians_.data() + offset;
        offset += static_cast<std::size_t>(num_residuals() * sizes[b]);
      }
    }
    prepared_ =
        Compute(blocks_.data(), cache_residuals_.data(), jacobians ? jacobian_blocks : nullptr);
    prepared_jacobians_ = prepared_ && jacobians;
  }

 private:
  bool PreparedAt(double const* const* parameters) const {
    const std::vector<int>& sizes = parameter_block_sizes();
    std::size_t k = 0;
    for (std::size_t b = 0; b < sizes.size(); ++b) {
      for (int i = 0; i < sizes[b]; ++i, ++k) {
        if (parameters[b][i] != cache_values_[k]) return false;
      }
    }
    return true;
  }
  // The block as Ceres sees it: the points' rows, or their compression.
  bool Compute(double const* const* parameters, double* residuals, double** jacobians) const {
    if (!compressed_) return ComputeRows(parameters, residuals, jacobians);
    const std::vector<int>& sizes = parameter_block_sizes();
    const int blocks = static_cast<int>(sizes.size());
    thread_local std::vector<double> row_residuals, row_jacobians;
    row_residuals.resize(static_cast<std::size_t>(rows_));
    if (jacobians == nullptr) {
      if (!ComputeRows(parameters, row_residuals.data(), nullptr)) return false;
      std::fill(residuals, residuals + columns_, 0.0);
      residuals[columns_] = Eigen::Map<const Eigen::VectorXd>(row_residuals.data(), rows_).norm();
      return true;
    }
    // Every block's Jacobian, even one Ceres holds constant: a subset of R's columns is the
    // compression of the same columns of J.
    row_jacobians.resize(static_cast<std::size_t>(rows_) * static_cast<std::size_t>(columns_));
    double* row_blocks[8] = {};
    std::size_t offset = 0;
    for (int b = 0; b < blocks; ++b) {
      row_blocks[b] = row_jacobians.data() + offset;
      offset += static_cast<std::size_t>(rows_) * static_cast<std::size_t>(sizes[b]);
    }
    if (!ComputeRows(parameters, row_residuals.data(), row_blocks)) return false;
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    Eigen::MatrixXd j(rows_, columns_ + 1);
    for (int b = 0, column = 0; b < blocks; column += sizes[b], ++b) {
      j.middleCols(column, sizes[b]) = Eigen::Map<const RowMajor>(row_blocks[b], rows_, sizes[b]);
    }
    // Q^T [J r] = [R z; 0 rho; 0 0] (Householder, on this thread): R^T R = J^T J,
    // R^T z = J^T r and |z|^2 + rho^2 = |r|^2.
    j.col(columns_) = Eigen::Map<const Eigen::VectorXd>(row_residuals.data(), rows_);
    const Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(j);
    const auto& factor = qr.matrixQR();
    for (int i = 0; i <= columns_; ++i) residuals[i] = factor(i, columns_);
    Eigen::MatrixXd compressed =
        factor.topLeftCorner(columns_, columns_).triangularView<Eigen::Upper>();
    for (int b = 0, column = 0; b < blocks; column += sizes[b], ++b) {
      if (jacobians[b] == nullptr) continue;
      Eigen::Map<RowMajor> out(jacobians[b], columns_ + 1, sizes[b]);
      out.topRows(columns_) = compressed.middleCols(column, sizes[b]);
      out.row(columns_).setZero();
    }
    return std::isfinite(residuals[columns_]) && std::isfinite(factor(0, 0));
  }
  // The points' rows (see the class comment).
  bool ComputeRows(double const* const* parameters, double* residuals, double** jacobians) const {
    const std::vector<int>& sizes = parameter_block_sizes();
    const int blocks = static_cast<int>(sizes.size());
    // Row `row` of each parameter block's Jacobian (row-major), or null where Ceres asks none.
    double* rows[8] = {};
    auto point_rows = [&](std::size_t row) {
      for (int b = 0; b < blocks; ++b) {
        rows[b] = jacobians[b] != nullptr ? jacobians[b] + row * sizes[b] : nullptr;
      }
      return rows;
    };
    double rest = 0.0;  // sum of rho - rho' r^2
    for (std::size_t i = 0; i < points_.size(); ++i) {
      if (!points_[i]->Evaluate(parameters, residuals + i,
                                jacobians != nullptr ? point_rows(i) : nullptr)) {
        return false;
      }
      if (loss_ == nullptr) continue;
      const double s = residuals[i] * residuals[i];
      double rho[3];
      loss_->Evaluate(s, rho);
      const double scale = std::sqrt(rho[1]);
      rest += rho[0] - rho[1] * s;
      residuals[i] *= scale;
      for (int b = 0; b < blocks && jacobians != nullptr; ++b) {
        if (rows[b] == nullptr) continue;
        for (int k = 0; k < sizes[b]; ++k) rows[b][k] *= scale;
      }
    }
    if (loss_ == nullptr) return true;
    const std::size_t last = points_.size();
    residuals[last] = std::sqrt(std::max(0.0, rest));
    if (jacobians == nullptr) return true;
    point_rows(last);
    for (int b = 0; b < blocks; ++b) {
      if (rows[b] != nullptr) std::fill(rows[b], rows[b] + sizes[b], 0.0);
    }
    return true;
  }

  std::vector<const ceres::CostFunction*> points_;
  const ceres::LossFunction* loss_;
  int rows_ = 0;     // the points' rows: one per point, with a loss one more
  int columns_ = 0;  // the parameter blocks' sizes summed
  bool compressed_ = false;
  std::vector<double*> blocks_;  // SetParameterBlocks
  // Prepare's result: the parameter values it was computed at, its residuals and Jacobians
  // (per parameter block, row-major, one after the other).
  std::vector<double> cache_values_, cache_residuals_, cache_jacobians_;
  bool prepared_ = false, prepared_jacobians_ = false;
};

// Ceres' evaluation callback that computes every RobustPointsCost block on a pool of threads
// before Ceres reads them one by one on its single thread: each block writes only its own
// cache and Ceres sums in its fixed order, so a solve gives the same bits on any thread count
// (unlike Ceres' own threads, whose sums depend on how the blocks fall on the threads).
class ParallelPointsEvaluation : public ceres::EvaluationCallback {
 public:
  explicit ParallelPointsEvaluation(int threads) : pool_(threads, threads) {}
  // The blocks to compute (before the solve).
  void SetBlocks(std::vector<RobustPointsCost*> blocks) { blocks_ = std::move(blocks); }
  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override {
    if (!new_evaluation_point && (prepared_jacobians_ || !evaluate_jacobians)) return;
    // A few blocks per task: one task per block would spend its time on the shared counter.
    constexpr std::size_t kBlocksPerTask = 16;
    const std::size_t tasks = (blocks_.size() + kBlocksPerTask - 1) / kBlocksPerTask;
    pool_.ForEach(tasks, [&](std::size_t task, std::size_t) {
      const std::size_t end = std::min(blocks_.size(), (task + 1) * kBlocksPerTask);
      for (std::size_t b = task * kBlocksPerTask; b < end; ++b) {
        blocks_[b]->Prepare(evaluate_jacobians);
      }
    });
    prepared_jacobians_ = evaluate_jacobians;
  }

 private:
  std::vector<RobustPointsCost*> blocks_;
  ThreadPool pool_;
  bool prepared_jacobians_ = false;
};

}  // namespace boresight::detail
