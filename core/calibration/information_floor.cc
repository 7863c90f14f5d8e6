#include "core/calibration/information_floor.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <utility>

#include "core/calibration/solver_problem.h"
#include "core/util/error.h"

namespace boresight {

namespace {

constexpr int kP = kSolverParameterCount;

}  // namespace

void FloorNoise::Check() const {
  // The per-record sigmas are options (information_floor.*); the slow ones the pipeline sets.
  const std::tuple<const char*, const char*, double> values[] = {
      {"information_floor.", "range_sigma_m", range_sigma_m},
      {"information_floor.", "ins_sigma_horizontal_m", ins_sigma_horizontal_m},
      {"information_floor.", "ins_sigma_vertical_m", ins_sigma_vertical_m},
      {"information_floor.", "ins_sigma_roll_pitch_deg", ins_sigma_roll_pitch_deg},
      {"information_floor.", "ins_sigma_heading_deg", ins_sigma_heading_deg},
      {"information floor: ", "slow_position_sigma_m", slow_position_sigma_m},
      {"information floor: ", "slow_roll_pitch_sigma_deg", slow_roll_pitch_sigma_deg},
      {"information floor: ", "slow_heading_sigma_deg", slow_heading_sigma_deg}};
  for (const auto& [prefix, name, v] : values) {
    Require(std::isfinite(v) && v >= 0, std::string(prefix) + name + " must be finite and >= 0");
  }
  Require(range_sigma_m > 0, "information_floor.range_sigma_m must be > 0");
  Require(!Slow() || (std::isfinite(slow_correlation_time_s) && slow_correlation_time_s > 0),
          "information floor: the slow INS error's correlation time must be > 0");
}

InformationFloor::InformationFloor(const std::vector<Eigen::Vector4d>& planes,
                                   const std::vector<Eigen::Vector3d>& plane_centres_m,
                                   const Extrinsics& extrinsics, double time_offset_s,
                                   const std::array<bool, kSolverParameterCount>& fixed,
                                   const FloorNoise& noise, double slow_begin_s, double slow_end_s)
    : planes_(planes),
      centres_(plane_centres_m),
      time_offset_s_(time_offset_s),
      fixed_(fixed),
      noise_(noise) {
  noise.Check();
  Require(planes.size() == plane_centres_m.size(),
          "information floor: one centre per plane is needed");
  for (const Eigen::Vector4d& p : planes_) {
    Eigen::Vector3d b1, b2;
    detail::TangentBasis(p.head<3>().normalized(), &b1, &b2);
    tangent1_.push_back(b1);
    tangent2_.push_back(b2);
  }
  const Rigid3d body_from_lidar = extrinsics.ToBodyFromLidar();
  body_from_lidar_rotation_ = body_from_lidar.rotation;
  lever_arm_m_ = body_from_lidar.translation;
  constexpr double kStepDeg = 1e-4;
  for (int i = 0; i < 3; ++i) {
    Extrinsics plus = extrinsics, minus = extrinsics;
    plus[i] += kStepDeg;
    minus[i] -= kStepDeg;
    rotation_per_degree_[i] =
        (plus.ToBodyFromLidar().rotation - minus.ToBodyFromLidar().rotation) / (2 * kStepDeg);
  }
  // INS error per record: local position (east, north, up), then a small local rotation
  // (about east, north: roll/pitch; about up: heading), rad.
  const double sigma[6] = {noise.ins_sigma_horizontal_m,
                           noise.ins_sigma_horizontal_m,
                           noise.ins_sigma_vertical_m,
                           noise.ins_sigma_roll_pitch_deg * kPi / 180.0,
                           noise.ins_sigma_roll_pitch_deg * kPi / 180.0,
                           noise.ins_sigma_heading_deg * kPi / 180.0};
  ins_information_.setZero();
  for (int i = 0; i < 6; ++i) {
    // A zero sigma is an exact component: an information so large it is not marginalised.
    ins_information_(i, i) = sigma[i] > 0 ? 1.0 / (sigma[i] * sigma[i]) : 1e30;
    ins_noise_ = ins_noise_ || sigma[i] > 0;
  }
  const int n = kP + 3 * static_cast<int>(planes_.size());
  information_ = Eigen::MatrixXd::Zero(n, n);
  if (!noise.Slow()) return;
  Require(std::isfinite(slow_begin_s) && std::isfinite(slow_end_s) && slow_end_s >= slow_begin_s,
          "information floor: the slow INS error needs a time span");
  const double slow_sigma[6] = {noise.slow_position_sigma_m,
                                noise.slow_position_sigma_m,
                                noise.slow_position_sigma_m,
                                noise.slow_roll_pitch_sigma_deg * kPi / 180.0,
                                noise.slow_roll_pitch_sigma_deg * kPi / 180.0,
                                noise.slow_heading_sigma_deg * kPi / 180.0};
  for (int c = 0; c < 6; ++c) {
    if (slow_sigma[c] > 0) {
      slow_component_.push_back(c);
      slow_sigma_.push_back(slow_sigma[c]);
    }
  }
  const double span = slow_end_s - slow_begin_s;
  const int intervals =
      std::min(std::max(1, static_cast<int>(std::ceil(span / kFloorSlowKnotSpacingS))),
               kFloorMaxSlowKnots - 1);
  slow_knots_ = intervals + 1;
  slow_begin_s_ = slow_begin_s;
  slow_spacing_s_ = span > 0 ? span / intervals : 1.0;
  slow_phi_ = std::exp(-slow_spacing_s_ / noise.slow_correlation_time_s);
  const int d = SlowDims();
  slow_cross_ = Eigen::MatrixXd::Zero(n, d * slow_knots_);
  slow_diagonal_.assign(static_cast<std::size_t>(slow_knots_), Eigen::MatrixXd::Zero(d, d));
  slow_upper_.assign(static_cast<std::size_t>(slow_knots_ - 1), Eigen::MatrixXd::Zero(d, d));
}

void InformationFloor::AddRecord(const std::vector<SolverPoint>& points) {
  if (points.empty()) return;
  ++records_;
  points_ += points.size();
  // The record's columns: the seven parameters, then three per plane group it touches.
  std::map<int, int> local_of_group;
  for (const SolverPoint& p : points) {
    Require(p.group >= 0 && p.group < static_cast<int>(planes_.size()),
            "information floor: a point's plane group is out of range");
    local_of_group.emplace(p.group, 0);
  }
  int m = kP;
  for (auto& entry : local_of_group) {
    entry.second = m;
    m += 3;
  }
  // ... then SlowDims() per slow-error knot the record's points lie between.
  const int d = SlowDims();
  const int core = m;
  std::map<int, int> local_of_knot;
  std::vector<std::pair<int, double>> knot_of_point;  // (knot k, fraction u towards k + 1)
  if (d > 0) {
    for (const SolverPoint& p : points) {
      const double x = (p.time_s - slow_begin_s_) / slow_spacing_s_;
      const int k = std::clamp(static_cast<int>(std::floor(x)), 0, slow_knots_ - 2);
      knot_of_point.emplace_back(k, std::clamp(x - k, 0.0, 1.0));
      local_of_knot.emplace(k, 0);
      local_of_knot.emplace(k + 1, 0);
    }
    for (auto& entry : local_of_knot) {
      entry.second = m;
      m += d;
    }
  }
  // Each point's row of J and of J_ins, weighted by sqrt(w): the record's J^T W J, J^T W J_ins
  // and J_ins^T W J_ins as three products after the loop (a rank-one update per point had
  // been 3 % of a calibration's CPU samples).
  const Eigen::Index rows = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd weighted_j = Eigen::MatrixXd::Zero(rows, m);
  Eigen::Matrix<double, Eigen::Dynamic, 6> weighted_ins(rows, 6);
  Eigen::VectorXd row(m);
  for (std::size_t pi = 0; pi < points.size(); ++pi) {
    const SolverPoint& p = points[pi];
    const Eigen::Vector3d n = planes_[static_cast<std::size_t>(p.group)].head<3>().normalized();
    const double dt = time_offset_s_ - p.posed_time_offset_s;
    const Eigen::Matrix3d& r_lb = p.local_from_body_rotation;
    const Eigen::Vector3d q = body_from_lidar_rotation_ * p.point_in_lidar_m + lever_arm_m_;
    const Eigen::Vector3d moved = q + dt * p.angular_rate_body_radps.cross(q);
    const Eigen::Vector3d x =
        r_lb * moved + p.local_from_body_translation_m + dt * p.velocity_local_mps;
    const Eigen::Vector3d n_body = r_lb.transpose() * n;
    row.setZero();
    for (int i = 0; i < 3; ++i) row(i) = n_body.dot(rotation_per_degree_[i] * p.point_in_lidar_m);
    for (int i = 0; i < 3; ++i) row(3 + i) = n_body(i);
    row(kTimeOffsetIndex) =
        n_body.dot(p.angular_rate_body_radps.cross(q)) + n.dot(p.velocity_local_mps);
    for (int i = 0; i < kP; ++i) {
      if (fixed_[static_cast<std::size_t>(i)]) row(i) = 0.0;
    }
    const int g = local_of_group.at(p.group);
    const Eigen::Vector3d rel = x - centres_[static_cast<std::size_t>(p.group)];
    row(g) = tangent1_[static_cast<std::size_t>(p.group)].dot(rel);
    row(g + 1) = tangent2_[static_cast<std::size_t>(p.group)].dot(rel);
    row(g + 2) = -1.0;
    if (d > 0) {
      // The slow error's effect: a position error e moves x by e; a body rotation theta by
      // R_lb (theta x moved), so d r / d theta = moved x (R_lb^T n).
      const Eigen::Vector3d turn = moved.cross(n_body);
      const auto [k, u] = knot_of_point[pi];
      const int k0 = local_of_knot.at(k), k1 = local_of_knot.at(k + 1);
      for (int j = 0; j < d; ++j) {
        const int c = slow_component_[static_cast<std::size_t>(j)];
        const double effect = c < 3 ? n(c) : turn(c - 3);
        row(k0 + j) = (1.0 - u) * effect;
        row(k1 + j) = u * effect;
      }
    }
    // The INS error's effect: a position error e moves x by e, a rotation phi by phi x (x - t).
    Eigen::Matrix<double, 6, 1> ins;
    ins.head<3>() = n;
    ins.tail<3>() = (x - p.local_from_body_translation_m).cross(n);
    const Eigen::Vector3d beam_local = r_lb * (body_from_lidar_rotation_ * p.point_in_lidar_m);
    const double range = beam_local.norm();
    const double incidence =
        range > 0 ? std::max(std::abs(n.dot(beam_local) / range), kFloorMinBeamIncidence) : 1.0;
    const double sigma = noise_.range_sigma_m * incidence;
    const Eigen::Index at = static_cast<Eigen::Index>(pi);
    weighted_j.row(at) = row.transpose() / sigma;  // sqrt(w) = 1 / sigma
    weighted_ins.row(at) = ins.transpose() / sigma;
  }
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(m, m);  // J^T W J
  a.selfadjointView<Eigen::Lower>().rankUpdate(weighted_j.transpose());
  a = a.selfadjointView<Eigen::Lower>();
  const Eigen::MatrixXd b = weighted_j.transpose() * weighted_ins;                // J^T W J_ins
  const Eigen::Matrix<double, 6, 6> c = weighted_ins.transpose() * weighted_ins;  // J_ins^T W J_ins
  if (ins_noise_) {
    const Eigen::Matrix<double, 6, 6> s = ins_information_ + c;
    a -= b * s.ldlt().solve(b.transpose());
  }
  // Scatter into the flight's information.
  std::vector<int> global(static_cast<std::size_t>(core));
  for (int i = 0; i < kP; ++i) global[static_cast<std::size_t>(i)] = i;
  for (const auto& entry : local_of_group) {
    for (int k = 0; k < 3; ++k)
      global[static_cast<std::size_t>(entry.second + k)] = PlaneColumn(entry.first) + k;
  }
  for (int i = 0; i < core; ++i) {
    for (int j = 0; j < core; ++j) {
      information_(global[static_cast<std::size_t>(i)], global[static_cast<std::size_t>(j)]) +=
          a(i, j);
    }
  }
  for (const auto& [k, local] : local_of_knot) {
    for (int i = 0; i < core; ++i) {
      slow_cross_.block(global[static_cast<std::size_t>(i)], d * k, 1, d) +=
          a.block(i, local, 1, d);
    }
    slow_diagonal_[static_cast<std::size_t>(k)] += a.block(local, local, d, d);
    auto next = local_of_knot.find(k + 1);
    if (next != local_of_knot.end())
      slow_upper_[static_cast<std::size_t>(k)] += a.block(local, next->second, d, d);
  }
}

void InformationFloor::Merge(const InformationFloor& other) {
  Require(other.information_.rows() == information_.rows(),
          "information floor: merging a floor of other planes");
  Require(other.slow_knots_ == slow_knots_ && other.SlowDims() == SlowDims(),
          "information floor: merging a floor of another slow error");
  information_ += other.information_;
  if (slow_knots_ > 0) {
    slow_cross_ += other.slow_cross_;
    for (std::size_t k = 0; k < slow_diagonal_.size(); ++k)
      slow_diagonal_[k] += other.slow_diagonal_[k];
    for (std::size_t k = 0; k < slow_upper_.size(); ++k) slow_upper_[k] += other.slow_upper_[k];
  }
  points_ += other.points_;
  records_ += other.records_;
}

ParameterVector InformationFloor::Sigma() const {
  ParameterVector sigma;
  std::vector<int> free;
  for (int i = 0; i < kP; ++i) {
    if (fixed_[static_cast<std::size_t>(i)]) {
      sigma(i) = std::numeric_limits<double>::quiet_NaN();
    } else {
      free.push_back(i);
    }
  }
  const int f = static_cast<int>(free.size());
  const int planes = static_cast<int>(information_.rows()) - kP;
  Eigen::MatrixXd h(f, f);
  for (int i = 0; i < f; ++i)
    for (int j = 0; j < f; ++j) h(i, j) = information_(free[i], free[j]);
  // The nuisance: the planes with points (planes without carry no information and are left
  // out of the Schur complement), then the slow error's knots with their Gauss-Markov prior.
  std::vector<int> used;
  for (int k = 0; k < planes; ++k) {
    if (information_(kP + k, kP + k) > 0) used.push_back(kP + k);
  }
  const int u = static_cast<int>(used.size());
  const int d = SlowDims();
  const int nn = u + d * slow_knots_;
  if (nn > 0) {
    Eigen::MatrixXd hnn = Eigen::MatrixXd::Zero(nn, nn), hfn(f, nn);
    for (int i = 0; i < u; ++i) {
      for (int j = 0; j < u; ++j) hnn(i, j) = information_(used[i], used[j]);
      for (int j = 0; j < f; ++j) hfn(j, i) = information_(free[j], used[i]);
    }
    if (d > 0) {
      const int dk = d * slow_knots_;
      for (int i = 0; i < u; ++i) hnn.block(i, u, 1, dk) = slow_cross_.row(used[i]);
      hnn.block(u, 0, dk, u) = hnn.block(0, u, u, dk).transpose();
      for (int j = 0; j < f; ++j) hfn.block(j, u, 1, dk) = slow_cross_.row(free[j]);
      for (int k = 0; k < slow_knots_; ++k) {
        hnn.block(u + d * k, u + d * k, d, d) += slow_diagonal_[static_cast<std::size_t>(k)];
        if (k + 1 < slow_knots_) {
          const Eigen::MatrixXd& up = slow_upper_[static_cast<std::size_t>(k)];
          hnn.block(u + d * k, u + d * (k + 1), d, d) += up;
          hnn.block(u + d * (k + 1), u + d * k, d, d) += up.transpose();
        }
      }
      // The prior: e_0 ~ N(0, s^2), e_k - phi e_k-1 ~ N(0, s^2 (1 - phi^2)), per component.
      const double phi = slow_phi_;
      for (int j = 0; j < d; ++j) {
        const double s2 =
            slow_sigma_[static_cast<std::size_t>(j)] * slow_sigma_[static_cast<std::size_t>(j)];
        const double q = 1.0 / (s2 * (1.0 - phi * phi));
        hnn(u + j, u + j) += 1.0 / s2;
        for (int k = 1; k < slow_knots_; ++k) {
          const int i1 = u + d * k + j, i0 = i1 - d;
          hnn(i1, i1) += q;
          hnn(i0, i0) += phi * phi * q;
          hnn(i0, i1) -= phi * q;
          hnn(i1, i0) -= phi * q;
        }
      }
    }
    h -= hfn * hnn.ldlt().solve(hfn.transpose());
  }
  // Eigen-decomposition of the scaled information: directions without information (relative
  // eigenvalue below 1e-12) make the parameters they touch undetermined.
  Eigen::VectorXd scale(f);
  for (int i = 0; i < f; ++i) scale(i) = h(i, i) > 0 ? 1.0 / std::sqrt(h(i, i)) : 1.0;
  const Eigen::MatrixXd hs = scale.asDiagonal() * h * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(hs);
  const double largest = f > 0 ? eig.eigenvalues().maxCoeff() : 0.0;
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(f, f);
  std::vector<bool> unobservable(static_cast<std::size_t>(f), false);
  for (int k = 0; k < f; ++k) {
    const double lambda = eig.eigenvalues()(k);
    const Eigen::VectorXd v = eig.eigenvectors().col(k);
    if (!(lambda > 1e-12 * largest)) {
      for (int i = 0; i < f; ++i) {
        if (std::abs(v(i)) > 1e-3) unobservable[static_cast<std::size_t>(i)] = true;
      }
      continue;
    }
    covariance += v * v.transpose() / lambda;
  }
  for (int i = 0; i < f; ++i) {
    sigma(free[i]) = unobservable[static_cast<std::size_t>(i)] || !(h(i, i) > 0)
                         ? std::numeric_limits<double>::infinity()
                         : std::sqrt(covariance(i, i)) * scale(i);
  }
  return sigma;
}

}  // namespace boresight
