#include "core/calibration/solver_covariance.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/util/parallel.h"

namespace boresight::detail {

Eigen::Matrix3d PseudoInverse3(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d inv = svd.singularValues();
  for (int k = 0; k < 3; ++k)
    inv(k) = inv(k) > 1e-12 * svd.singularValues()(0) ? 1.0 / inv(k) : 0.0;
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

ScaledFreeEigen::ScaledFreeEigen(const Eigen::MatrixXd& normal, const std::vector<bool>& fixed) {
  for (int k = 0; k < static_cast<int>(normal.rows()); ++k) {
    if (!fixed[k]) free.push_back(k);
  }
  const int n = static_cast<int>(free.size());
  if (n == 0) return;
  Eigen::MatrixXd s(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) s(a, b) = normal(free[a], free[b]);
  d.resize(n);
  for (int a = 0; a < n; ++a) d(a) = s(a, a) > 0 ? 1.0 / std::sqrt(s(a, a)) : 0.0;
  eig.compute(d.asDiagonal() * s * d.asDiagonal());
}

Eigen::MatrixXd ScaledFreeEigen::PseudoInverse(int count, std::vector<bool>* singular) const {
  const int n = static_cast<int>(free.size());
  Eigen::MatrixXd inverse = Eigen::MatrixXd::Zero(count, count);
  singular->assign(count, false);
  if (n == 0) return inverse;
  Eigen::VectorXd inv(n);
  for (int a = 0; a < n; ++a) {
    if (eig.eigenvalues()(a) > 1e-10 && d(a) > 0) {
      inv(a) = 1.0 / eig.eigenvalues()(a);
    } else {
      inv(a) = 0.0;
      for (int b = 0; b < n; ++b) {
        if (std::abs(eig.eigenvectors()(b, a)) > 0.1) (*singular)[free[b]] = true;
      }
    }
  }
  for (int a = 0; a < n; ++a) {
    if (d(a) == 0) (*singular)[free[a]] = true;
  }
  const Eigen::MatrixXd s_inv = d.asDiagonal() * eig.eigenvectors() * inv.asDiagonal() *
                                eig.eigenvectors().transpose() * d.asDiagonal();
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) inverse(free[a], free[b]) = s_inv(a, b);
  return inverse;
}

CovarianceAccumulator::CovarianceAccumulator(int global_count, int group_count,
                                             const CovarianceSettings& settings)
    : n_(global_count),
      settings_(settings),
      h_ee_(Eigen::MatrixXd::Zero(global_count, global_count)),
      h_ep_(group_count, Eigen::MatrixXd::Zero(global_count, 3)),
      h_pp_(group_count, Eigen::Matrix3d::Zero()) {}

void CovarianceAccumulator::AddPoint(const SparseRow& global, const Eigen::Vector3d& jp, double r,
                                     double w, int g, int line, double time_s,
                                     double point_weight) {
  const std::size_t m = global.index.size();
  for (std::size_t a = 0; a < m; ++a) {
    const int ia = global.index[a];
    const double va = w * global.value[a];
    for (std::size_t b = 0; b < m; ++b) h_ee_(ia, global.index[b]) += va * global.value[b];
    h_ep_[g].row(ia) += va * jp.transpose();
  }
  h_pp_[g] += w * jp * jp.transpose();
  weighted_sum2_ += w * r * r / point_weight;
  const long slot = static_cast<long>(std::floor(time_s / settings_.cluster_duration_s));
  ClusterScore& c = clusters_[{g, line, slot}];
  if (c.e.size() == 0) c.e = Eigen::VectorXd::Zero(n_);
  c.group = g;
  for (std::size_t a = 0; a < m; ++a) c.e(global.index[a]) += w * r * global.value[a];
  c.p += w * r * jp;
  if (settings_.jackknife) {
    PlaneLineBlock& b = blocks_[{g, line}];
    if (b.h_ep.size() == 0) {
      b.local_of.assign(static_cast<std::size_t>(n_), -1);
      b.h_ep = Eigen::MatrixXd::Zero(n_, 3);
      b.b_e = Eigen::VectorXd::Zero(n_);
    }
    b.group = g;
    int local[64];
    std::vector<int> more;  // a row wider than the stack's
    int* l = local;
    if (m > 64) {
      more.resize(m);
      l = more.data();
    }
    for (std::size_t a = 0; a < m; ++a) l[a] = b.Local(global.index[a]);
    for (std::size_t a = 0; a < m; ++a) {
      const int ia = global.index[a];
      const double va = w * global.value[a];
      for (std::size_t k = 0; k < m; ++k) b.h_ss(l[a], l[k]) += va * global.value[k];
      b.h_ep.row(ia) += va * jp.transpose();
      b.b_e(ia) += va * r;
    }
    b.h_pp += w * jp * jp.transpose();
    b.b_p += w * r * jp;
  }
}

void CovarianceAccumulator::AddInformation(int i, int j, double value) { h_ee_(i, j) += value; }

int CovarianceAccumulator::PlaneLineBlock::Local(int global_index) {
  int& at = local_of[static_cast<std::size_t>(global_index)];
  if (at < 0) {
    at = static_cast<int>(support.size());
    support.push_back(global_index);
    const Eigen::Index t = static_cast<Eigen::Index>(support.size());
    h_ss.conservativeResize(t, t);
    h_ss.row(t - 1).setZero();
    h_ss.col(t - 1).setZero();
  }
  return at;
}

CovarianceAccumulator::Result CovarianceAccumulator::Finish(const std::vector<bool>& fixed,
                                                            double dof) const {
  const int group_count = static_cast<int>(h_pp_.size());
  Result out;
  out.sigma0_m =
      dof > 0 ? std::sqrt(weighted_sum2_ / dof) : std::numeric_limits<double>::quiet_NaN();
  Eigen::MatrixXd schur = h_ee_;
  std::vector<Eigen::Matrix3d> h_pp_inv(group_count);
  for (int g = 0; g < group_count; ++g) {
    h_pp_inv[g] = PseudoInverse3(h_pp_[g]);
    schur -= h_ep_[g] * h_pp_inv[g] * h_ep_[g].transpose();
  }
  schur = 0.5 * (schur + schur.transpose()).eval();
  for (int k = 0; k < n_; ++k) {
    if (fixed[k]) {
      schur.row(k).setZero();
      schur.col(k).setZero();
    }
  }

  // Inverse over the free parameters; directions without information get infinite variance.
  const Eigen::MatrixXd schur_inv = ScaledFreeEigen(schur, fixed).PseudoInverse(n_, &out.singular);
  const double sigma0_sq = std::isfinite(out.sigma0_m) ? out.sigma0_m * out.sigma0_m : 0.0;
  const Eigen::MatrixXd formal = sigma0_sq * schur_inv;

  // Cluster-robust (sandwich) covariance: schur_inv (sum over clusters of v v^T) schur_inv,
  // v = the cluster's score with its plane marginalised. The scores go in chunks of columns
  // into one rank update (a product per cluster had been the larger part of Finish).
  Eigen::MatrixXd scores = Eigen::MatrixXd::Zero(n_, n_);
  {
    constexpr int kChunk = 256;
    Eigen::MatrixXd v(n_, kChunk);
    int filled = 0;
    auto flush = [&] {
      if (filled == 0) return;
      scores.selfadjointView<Eigen::Lower>().rankUpdate(v.leftCols(filled));
      filled = 0;
    };
    for (const auto& [key, c] : clusters_) {
      v.col(filled++) = c.e - h_ep_[c.group] * (h_pp_inv[c.group] * c.p);
      if (filled == kChunk) flush();
    }
    flush();
  }
  const Eigen::MatrixXd scores_by_inverse = scores.selfadjointView<Eigen::Lower>() * schur_inv;
  Eigen::MatrixXd sandwich = schur_inv * scores_by_inverse;
  const double cluster_count = static_cast<double>(clusters_.size());
  if (cluster_count > 1) sandwich *= cluster_count / (cluster_count - 1.0);

  // Delete-one jackknife: the step of the parameters when a set of (plane, line) blocks is
  // left out (one Newton step from the solution with each plane re-fitted to the rest),
  // Var = (C - 1) / C * sum (d - mean)(d - mean)^T over the C sets. One block at a time, it
  // sees the error a plane's own fit hides when the plane is seen in few lines; one line at a
  // time (all its blocks), an error shared by every plane of the line (the INS's).
  std::vector<int> known;  // free and determined parameters
  for (int k = 0; k < n_; ++k) {
    if (!fixed[k] && !out.singular[k]) known.push_back(k);
  }
  const int m = static_cast<int>(known.size());
  std::vector<int> place(static_cast<std::size_t>(n_), -1);  // a parameter's place in known
  for (int a = 0; a < m; ++a) place[static_cast<std::size_t>(known[a])] = a;
  auto step_without = [&](const std::vector<const PlaneLineBlock*>& left_out) {
    // S (schur over the known parameters) without the blocks: S + sum over their planes of
    //   h_ep h_pp^-1 h_ep^T - ep pp^-1 ep^T - b.h_ss  (ep, pp: the plane without the block;
    //   b.h_ss over the block's support); the first two terms of all blocks as one product
    //   A W A^T, A = [h_ep | ep] per block, W = diag(h_pp^-1, -pp^-1).
    const int count = static_cast<int>(left_out.size());
    Eigen::MatrixXd s(m, m);
    for (int a = 0; a < m; ++a)
      for (int c = 0; c < m; ++c) s(a, c) = schur(known[a], known[c]);
    Eigen::MatrixXd sides(m, 6 * count), weighted(m, 6 * count);
    Eigen::VectorXd r = Eigen::VectorXd::Zero(m);
    for (int j = 0; j < count; ++j) {
      const PlaneLineBlock& b = *left_out[static_cast<std::size_t>(j)];
      const int g = b.group;
      const Eigen::MatrixXd ep = h_ep_[g] - b.h_ep;
      const Eigen::Matrix3d pp_inv = PseudoInverse3(h_pp_[g] - b.h_pp);
      const Eigen::VectorXd rhs = b.b_e - ep * (pp_inv * b.b_p);
      for (int a = 0; a < m; ++a) {
        r(a) += rhs(known[a]);
        sides.block<1, 3>(a, 6 * j) = h_ep_[g].row(known[a]);
        sides.block<1, 3>(a, 6 * j + 3) = ep.row(known[a]);
      }
      weighted.middleCols<3>(6 * j) = sides.middleCols<3>(6 * j) * h_pp_inv[g];
      weighted.middleCols<3>(6 * j + 3) = -sides.middleCols<3>(6 * j + 3) * pp_inv;
      for (std::size_t x = 0; x < b.support.size(); ++x) {
        const int px = place[static_cast<std::size_t>(b.support[x])];
        if (px < 0) continue;
        for (std::size_t y = 0; y < b.support.size(); ++y) {
          const int py = place[static_cast<std::size_t>(b.support[y])];
          if (py >= 0) {
            s(px, py) -= b.h_ss(static_cast<Eigen::Index>(x), static_cast<Eigen::Index>(y));
          }
        }
      }
    }
    s.noalias() += weighted * sides.transpose();
    Eigen::VectorXd step = Eigen::VectorXd::Zero(n_);
    if (m > 0) {
      const Eigen::VectorXd x = s.ldlt().solve(r);
      for (int a = 0; a < m; ++a) step(known[a]) = x(a);
    }
    return step;
  };
  // One block left out changes the known parameters' matrix S by a term of low rank,
  //   U W U^T, U = [h_ep (3) | ep (3) | the block's support (t)], W = diag(h_pp^-1, -pp^-1, -h_ss)
  // (the sum above), so its step is y - Z (I + W U^T Z)^-1 W U^T y with y = S^-1 r and
  // Z = S^-1 U (Woodbury, with W not inverted): from one inverse of S instead of a solve of
  // S + U W U^T per block. Used while 6 + t stays below a third of the known parameters.
  // S over the known parameters, and its inverse (scaled to a unit diagonal for it).
  Eigen::MatrixXd s_known, s_inv;
  if (settings_.low_rank_jackknife && m > 0) {
    Eigen::MatrixXd& s = s_known;
    s.resize(m, m);
    for (int a = 0; a < m; ++a)
      for (int c = 0; c < m; ++c) s(a, c) = schur(known[a], known[c]);
    Eigen::VectorXd d(m);
    for (int a = 0; a < m; ++a) d(a) = s(a, a) > 0 ? 1.0 / std::sqrt(s(a, a)) : 1.0;
    const Eigen::MatrixXd scaled = d.asDiagonal() * s * d.asDiagonal();
    s_inv = d.asDiagonal() * scaled.ldlt().solve(Eigen::MatrixXd::Identity(m, m)) * d.asDiagonal();
  }
  auto step_without_one = [&](const PlaneLineBlock& b) -> std::optional<Eigen::VectorXd> {
    std::vector<std::pair<int, int>> support;  // (place in known, place in the block)
    for (std::size_t j = 0; j < b.support.size(); ++j) {
      const int at = place[static_cast<std::size_t>(b.support[j])];
      if (at >= 0) support.emplace_back(at, static_cast<int>(j));
    }
    const int t = static_cast<int>(support.size());
    const int k = 6 + t;
    if (s_inv.size() == 0 || 3 * k >= m) return std::nullopt;
    const int g = b.group;
    const Eigen::MatrixXd ep = h_ep_[g] - b.h_ep;
    const Eigen::Matrix3d pp_inv = PseudoInverse3(h_pp_[g] - b.h_pp);
    const Eigen::VectorXd rhs = b.b_e - ep * (pp_inv * b.b_p);
    Eigen::MatrixXd u = Eigen::MatrixXd::Zero(m, k);
    Eigen::VectorXd r(m);
    for (int a = 0; a < m; ++a) {
      u.row(a).head<3>() = h_ep_[g].row(known[a]);
      u.row(a).segment<3>(3) = ep.row(known[a]);
      r(a) = rhs(known[a]);
    }
    Eigen::MatrixXd w = Eigen::MatrixXd::Zero(k, k);
    w.topLeftCorner<3, 3>() = h_pp_inv[g];
    w.block<3, 3>(3, 3) = -pp_inv;
    for (int i = 0; i < t; ++i) {
      u(support[i].first, 6 + i) = 1.0;
      for (int j = 0; j < t; ++j) w(6 + i, 6 + j) = -b.h_ss(support[i].second, support[j].second);
    }
    Eigen::MatrixXd z(m, k);
    z.leftCols<6>() = s_inv * u.leftCols<6>();
    for (int i = 0; i < t; ++i) z.col(6 + i) = s_inv.col(support[i].first);
    const Eigen::PartialPivLU<Eigen::MatrixXd> inner(Eigen::MatrixXd::Identity(k, k) +
                                                     w * (u.transpose() * z));
    auto solve = [&](const Eigen::VectorXd& rr) -> Eigen::VectorXd {
      const Eigen::VectorXd y = s_inv * rr;
      return y - z * inner.solve(w * (u.transpose() * y));
    };
    // One step of iterative refinement against S + U W U^T itself: the explicit inverse loses
    // digits where S is ill-conditioned, the refined step is as good as a solve.
    Eigen::VectorXd x = solve(r);
    x += solve(r - s_known * x - u * (w * (u.transpose() * x)));
    Eigen::VectorXd step = Eigen::VectorXd::Zero(n_);
    for (int a = 0; a < m; ++a) step(known[a]) = x(a);
    return step;
  };
  auto jackknife_of = [&](const std::vector<std::vector<const PlaneLineBlock*>>& sets) {
    // Each set on any thread, summed in set order: the same bits for any thread count.
    std::vector<Eigen::VectorXd> steps(sets.size());
    ForEachInParallel(sets.size(), settings_.threads, [&](std::size_t i, std::size_t) {
      std::optional<Eigen::VectorXd> low_rank;
      if (sets[i].size() == 1) low_rank = step_without_one(*sets[i].front());
      steps[i] = low_rank ? std::move(*low_rank) : step_without(sets[i]);
    });
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(n_);
    for (const auto& d : steps) mean += d;
    mean /= static_cast<double>(steps.size());
    Eigen::MatrixXd var = Eigen::MatrixXd::Zero(n_, n_);
    for (const auto& d : steps) var += (d - mean) * (d - mean).transpose();
    return Eigen::MatrixXd(
        var * ((static_cast<double>(steps.size()) - 1.0) / static_cast<double>(steps.size())));
  };
  Eigen::MatrixXd jackknife = Eigen::MatrixXd::Zero(n_, n_);
  if (settings_.jackknife &&
      blocks_.size() >= static_cast<std::size_t>(settings_.jackknife_min_blocks)) {
    std::vector<std::vector<const PlaneLineBlock*>> one_each;
    for (const auto& [key, b] : blocks_) one_each.push_back({&b});
    jackknife = jackknife_of(one_each);
  }
  Eigen::MatrixXd line_jackknife = Eigen::MatrixXd::Zero(n_, n_);
  if (settings_.jackknife && settings_.jackknife_lines) {
    std::map<int, std::vector<const PlaneLineBlock*>> by_line;  // blocks_ is keyed (group, line)
    for (const auto& [key, b] : blocks_) by_line[key.second].push_back(&b);
    if (by_line.size() >= static_cast<std::size_t>(settings_.jackknife_min_lines)) {
      std::vector<std::vector<const PlaneLineBlock*>> lines;
      for (const auto& [line, set] : by_line) lines.push_back(set);
      line_jackknife = jackknife_of(lines);
    }
  }
  Eigen::VectorXd inflate = Eigen::VectorXd::Ones(n_);
  for (int k = 0; k < n_; ++k) {
    const double robust = std::max({sandwich(k, k), jackknife(k, k), line_jackknife(k, k)});
    if (formal(k, k) > 0 && robust > formal(k, k)) inflate(k) = std::sqrt(robust / formal(k, k));
  }
  out.covariance = inflate.asDiagonal() * formal * inflate.asDiagonal();
  out.schur = schur;
  return out;
}

}  // namespace boresight::detail
