#include "core/calibration/information_floor.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>

#include "core/calibration/solver_problem.h"
#include "core/util/error.h"

namespace boresight {

namespace {

constexpr int kP = kSolverParameterCount;

}  // namespace

void FloorNoise::Check() const {
  const std::pair<const char*, double> values[] = {
      {"range_sigma_m", range_sigma_m},
      {"ins_sigma_horizontal_m", ins_sigma_horizontal_m},
      {"ins_sigma_vertical_m", ins_sigma_vertical_m},
      {"ins_sigma_roll_pitch_deg", ins_sigma_roll_pitch_deg},
      {"ins_sigma_heading_deg", ins_sigma_heading_deg}};
  for (const auto& [name, v] : values) {
    Require(std::isfinite(v) && v >= 0,
            std::string("information_floor.") + name + " must be finite and >= 0");
  }
  Require(range_sigma_m > 0, "information_floor.range_sigma_m must be > 0");
}

InformationFloor::InformationFloor(const std::vector<Eigen::Vector4d>& planes,
                                   const std::vector<Eigen::Vector3d>& plane_centres_m,
                                   const Extrinsics& extrinsics, double time_offset_s,
                                   const std::array<bool, kSolverParameterCount>& fixed,
                                   const FloorNoise& noise)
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
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(m, m);                      // J^T W J
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(m, 6);                      // J^T W J_ins
  Eigen::Matrix<double, 6, 6> c = Eigen::Matrix<double, 6, 6>::Zero();  // J_ins^T W J_ins
  Eigen::VectorXd row(m);
  for (const SolverPoint& p : points) {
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
    // The INS error's effect: a position error e moves x by e, a rotation phi by phi x (x - t).
    Eigen::Matrix<double, 6, 1> ins;
    ins.head<3>() = n;
    ins.tail<3>() = (x - p.local_from_body_translation_m).cross(n);
    const Eigen::Vector3d beam_local = r_lb * (body_from_lidar_rotation_ * p.point_in_lidar_m);
    const double range = beam_local.norm();
    const double incidence =
        range > 0 ? std::max(std::abs(n.dot(beam_local) / range), kFloorMinBeamIncidence) : 1.0;
    const double sigma = noise_.range_sigma_m * incidence;
    const double w = 1.0 / (sigma * sigma);
    a.selfadjointView<Eigen::Lower>().rankUpdate(row, w);
    b.noalias() += (w * row) * ins.transpose();
    c.noalias() += (w * ins) * ins.transpose();
  }
  a = a.selfadjointView<Eigen::Lower>();
  if (ins_noise_) {
    const Eigen::Matrix<double, 6, 6> s = ins_information_ + c;
    a -= b * s.ldlt().solve(b.transpose());
  }
  // Scatter into the flight's information.
  std::vector<int> global(static_cast<std::size_t>(m));
  for (int i = 0; i < kP; ++i) global[static_cast<std::size_t>(i)] = i;
  for (const auto& entry : local_of_group) {
    for (int k = 0; k < 3; ++k)
      global[static_cast<std::size_t>(entry.second + k)] = PlaneColumn(entry.first) + k;
  }
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      information_(global[static_cast<std::size_t>(i)], global[static_cast<std::size_t>(j)]) +=
          a(i, j);
    }
  }
}

void InformationFloor::Merge(const InformationFloor& other) {
  Require(other.information_.rows() == information_.rows(),
          "information floor: merging a floor of other planes");
  information_ += other.information_;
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
  if (planes > 0) {
    // Planes without points carry no information and are left out of the Schur complement.
    std::vector<int> used;
    for (int k = 0; k < planes; ++k) {
      if (information_(kP + k, kP + k) > 0) used.push_back(kP + k);
    }
    const int u = static_cast<int>(used.size());
    Eigen::MatrixXd hpp(u, u), hep(f, u);
    for (int i = 0; i < u; ++i) {
      for (int j = 0; j < u; ++j) hpp(i, j) = information_(used[i], used[j]);
      for (int j = 0; j < f; ++j) hep(j, i) = information_(free[j], used[i]);
    }
    if (u > 0) h -= hep * hpp.ldlt().solve(hep.transpose());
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
