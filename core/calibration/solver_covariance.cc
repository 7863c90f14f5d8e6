#include "core/calibration/solver_covariance.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

#include "core/util/parallel.h"

namespace boresight::detail {

Eigen::Matrix3d PseudoInverse3(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d inv = svd.singularValues();
  for (int k = 0; k < 3; ++k)
    inv(k) = inv(k) > 1e-12 * svd.singularValues()(0) ? 1.0 / inv(k) : 0.0;
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

namespace {

// One over each eigenvalue of a scaled normal matrix, 0 below 1e-10; the parameters
// (`index[b]`) with a component above 0.1 in such a direction, and those without any
// information (scale d 0), are marked in `singular`.
Eigen::VectorXd InverseEigenvalues(const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>& eig,
                                   const std::vector<int>& index, const Eigen::VectorXd& d,
                                   std::vector<bool>* singular) {
  const int n = static_cast<int>(index.size());
  Eigen::VectorXd inv(n);
  for (int a = 0; a < n; ++a) {
    if (eig.eigenvalues()(a) > 1e-10) {
      inv(a) = 1.0 / eig.eigenvalues()(a);
      continue;
    }
    inv(a) = 0.0;
    for (int b = 0; b < n; ++b) {
      if (std::abs(eig.eigenvectors()(b, a)) > 0.1) (*singular)[index[b]] = true;
    }
  }
  for (int a = 0; a < n; ++a) {
    if (d(a) == 0) (*singular)[index[a]] = true;
  }
  return inv;
}

}  // namespace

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
  const Eigen::VectorXd inv = InverseEigenvalues(eig, free, d, singular);
  const Eigen::MatrixXd s_inv = d.asDiagonal() * eig.eigenvectors() * inv.asDiagonal() *
                                eig.eigenvectors().transpose() * d.asDiagonal();
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) inverse(free[a], free[b]) = s_inv(a, b);
  return inverse;
}

Eigen::MatrixXd FreeInverse(const Eigen::MatrixXd& normal, const std::vector<bool>& fixed,
                            int knots_begin, int threads, std::vector<bool>* singular) {
  const int count = static_cast<int>(normal.rows());
  std::vector<int> free, lead;  // free: the leading free parameters first, then the knots
  for (int k = 0; k < count && k < knots_begin; ++k) {
    if (!fixed[k]) lead.push_back(k);
  }
  free = lead;
  for (int k = std::max(knots_begin, 0); k < count; ++k) {
    if (!fixed[k]) free.push_back(k);
  }
  const int nl = static_cast<int>(lead.size());
  const int nf = static_cast<int>(free.size());
  const int nr = nf - nl;
  auto eigen_path = [&] { return ScaledFreeEigen(normal, fixed).PseudoInverse(count, singular); };
  if (knots_begin <= 0 || nr == 0) return eigen_path();
  Eigen::VectorXd d(nf);
  for (int a = 0; a < nf; ++a) {
    const double diagonal = normal(free[a], free[a]);
    d(a) = diagonal > 0 ? 1.0 / std::sqrt(diagonal) : 0.0;
    if (a >= nl && d(a) == 0) return eigen_path();
  }
  Eigen::MatrixXd s(nf, nf);  // scaled to a unit diagonal
  for (int a = 0; a < nf; ++a)
    for (int b = 0; b < nf; ++b) s(a, b) = d(a) * normal(free[a], free[b]) * d(b);
  const Eigen::LLT<Eigen::MatrixXd> knots(s.bottomRightCorner(nr, nr));
  if (knots.info() != Eigen::Success) return eigen_path();
  const Eigen::MatrixXd g = knots.solve(s.bottomLeftCorner(nr, nl));  // C^-1 B^T
  Eigen::MatrixXd m = s.topLeftCorner(nl, nl) - s.topRightCorner(nl, nr) * g;
  m = 0.5 * (m + m.transpose()).eval();
  // The leading parameters' pseudo-inverse, as ScaledFreeEigen's (eigenvalues below 1e-10
  // left out, the parameters in such a direction marked).
  singular->assign(count, false);
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(nl, nl);
  if (nl > 0) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m);
    const Eigen::VectorXd inv = InverseEigenvalues(eig, lead, d.head(nl), singular);
    p = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
  }
  // [P, -P G^T; -G P, C^-1 + G P G^T]; C^-1 in column chunks of a fixed width on the threads
  // (the same bits for any count).
  Eigen::MatrixXd x(nf, nf);
  x.topLeftCorner(nl, nl) = p;
  const Eigen::MatrixXd gp = g * p;
  x.bottomLeftCorner(nr, nl) = -gp;
  x.topRightCorner(nl, nr) = -gp.transpose();
  constexpr int kChunk = 64;
  const int chunks = (nr + kChunk - 1) / kChunk;
  ForEachInParallel(static_cast<std::size_t>(chunks), threads, [&](std::size_t c, std::size_t) {
    const int begin = static_cast<int>(c) * kChunk;
    const int width = std::min(kChunk, nr - begin);
    x.block(nl, nl + begin, nr, width) =
        knots.solve(Eigen::MatrixXd::Identity(nr, nr).middleCols(begin, width)) +
        gp * g.middleRows(begin, width).transpose();
  });
  Eigen::MatrixXd inverse = Eigen::MatrixXd::Zero(count, count);
  for (int a = 0; a < nf; ++a)
    for (int b = 0; b < nf; ++b) inverse(free[a], free[b]) = d(a) * x(a, b) * d(b);
  return inverse;
}

CovarianceAccumulator::CovarianceAccumulator(int global_count, int group_count,
                                             const CovarianceSettings& settings)
    : n_(global_count),
      group_count_(group_count),
      settings_(settings),
      h_ee_(Eigen::MatrixXd::Zero(global_count, global_count)) {}

void CovarianceAccumulator::AddPoint(const SparseRow& global, const Eigen::Vector3d& jp, double r,
                                     double w, int g, int line, double time_s,
                                     double point_weight) {
  AddPoints({PointTerms{global, jp, r, w, g, line, time_s, point_weight}}, 1, 1);
}

void CovarianceAccumulator::AddPoints(const std::vector<PointTerms>& points, std::size_t count,
                                      int threads) {
  // Each point's block and cluster, found here (the maps are not for several threads), and
  // the points grouped by block in their order.
  std::vector<std::pair<PlaneLineBlock*, std::vector<std::size_t>>> tasks;
  std::vector<ClusterScore*> cluster_of(count);
  std::unordered_map<const PlaneLineBlock*, std::size_t> task_of;
  std::size_t task = 0;
  const PlaneLineBlock* task_block = nullptr;
  for (std::size_t i = 0; i < count; ++i) {
    const PointTerms& t = points[i];
    const long slot = static_cast<long>(std::floor(t.time_s / settings_.cluster_duration_s));
    const std::tuple<int, int, long> cluster_key{t.group, t.line, slot};
    if (last_cluster_ == nullptr || cluster_key != last_cluster_key_) {
      last_cluster_ = &clusters_[cluster_key];
      last_cluster_key_ = cluster_key;
      if (last_cluster_->e.size() == 0) last_cluster_->e = Eigen::VectorXd::Zero(n_);
      last_cluster_->group = t.group;
    }
    cluster_of[i] = last_cluster_;
    const std::pair<int, int> block_key{t.group, t.line};
    if (last_block_ == nullptr || block_key != last_block_key_) {
      last_block_ = &blocks_[block_key];
      last_block_key_ = block_key;
      PlaneLineBlock& b = *last_block_;
      if (b.h_ep.size() == 0) {
        b.local_of.assign(static_cast<std::size_t>(n_), -1);
        b.h_ep = Eigen::MatrixXd::Zero(n_, 3);
        b.b_e = Eigen::VectorXd::Zero(n_);
      }
      b.group = t.group;
    }
    if (last_block_ != task_block) {  // a new block, or this call's first point
      const auto [at, added] = task_of.emplace(last_block_, tasks.size());
      if (added) tasks.push_back({last_block_, {}});
      task = at->second;
      task_block = last_block_;
    }
    tasks[task].second.push_back(i);
  }
  ForEachInParallel(tasks.size(), threads, [&](std::size_t k, std::size_t) {
    PlaneLineBlock& b = *tasks[k].first;
    std::vector<int> local;
    for (const std::size_t i : tasks[k].second) {
      const PointTerms& t = points[i];
      const SparseRow& global = t.global;
      const std::size_t m = global.index.size();
      local.resize(m);
      for (std::size_t a = 0; a < m; ++a) local[a] = b.Local(global.index[a]);
      const double w = t.w, r = t.r;
      const Eigen::Vector3d& jp = t.plane;
      for (std::size_t a = 0; a < m; ++a) {
        const int ia = global.index[a];
        const double va = w * global.value[a];
        for (std::size_t c = 0; c < m; ++c) b.h_ss(local[a], local[c]) += va * global.value[c];
        b.h_ep.row(ia) += va * jp.transpose();
        b.b_e(ia) += va * r;
      }
      b.h_pp += w * jp * jp.transpose();
      b.b_p += w * r * jp;
      b.weighted_sum2 += w * r * r / t.point_weight;
      ClusterScore& cluster = *cluster_of[i];
      for (std::size_t a = 0; a < m; ++a) cluster.e(global.index[a]) += w * r * global.value[a];
      cluster.p += w * r * jp;
    }
  });
}

CovarianceAccumulator::Sums CovarianceAccumulator::Summed() const {
  Sums sums;
  sums.h_ee = h_ee_;
  sums.h_ep.assign(static_cast<std::size_t>(group_count_), Eigen::MatrixXd::Zero(n_, 3));
  sums.h_pp.assign(static_cast<std::size_t>(group_count_), Eigen::Matrix3d::Zero());
  for (const auto& [key, b] : blocks_) {  // in key order: the same bits for any thread count
    for (std::size_t x = 0; x < b.support.size(); ++x) {
      for (std::size_t y = 0; y < b.support.size(); ++y) {
        sums.h_ee(b.support[x], b.support[y]) +=
            b.h_ss(static_cast<Eigen::Index>(x), static_cast<Eigen::Index>(y));
      }
    }
    sums.h_ep[static_cast<std::size_t>(b.group)] += b.h_ep;
    sums.h_pp[static_cast<std::size_t>(b.group)] += b.h_pp;
    sums.weighted_sum2 += b.weighted_sum2;
  }
  return sums;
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
  const int group_count = group_count_;
  const Sums sums = Summed();
  const Eigen::MatrixXd& h_ee = sums.h_ee;
  const std::vector<Eigen::MatrixXd>& h_ep = sums.h_ep;
  const std::vector<Eigen::Matrix3d>& h_pp = sums.h_pp;
  Result out;
  out.sigma0_m =
      dof > 0 ? std::sqrt(sums.weighted_sum2 / dof) : std::numeric_limits<double>::quiet_NaN();
  // The planes marginalised: h_ee - H W H^T, H = [h_ep per group], W = diag(h_pp^-1), as one
  // product.
  Eigen::MatrixXd schur = h_ee;
  std::vector<Eigen::Matrix3d> h_pp_inv(group_count);
  {
    Eigen::MatrixXd h(n_, 3 * group_count), hw(n_, 3 * group_count);
    for (int g = 0; g < group_count; ++g) {
      h_pp_inv[g] = PseudoInverse3(h_pp[g]);
      h.middleCols<3>(3 * g) = h_ep[g];
      hw.middleCols<3>(3 * g) = h_ep[g] * h_pp_inv[g];
    }
    schur.noalias() -= hw * h.transpose();
  }
  schur = 0.5 * (schur + schur.transpose()).eval();
  for (int k = 0; k < n_; ++k) {
    if (fixed[k]) {
      schur.row(k).setZero();
      schur.col(k).setZero();
    }
  }

  // Inverse over the free parameters; directions without information get infinite variance.
  const Eigen::MatrixXd schur_inv =
      FreeInverse(schur, fixed, settings_.knots_begin, settings_.threads, &out.singular);
  const double sigma0_sq = std::isfinite(out.sigma0_m) ? out.sigma0_m * out.sigma0_m : 0.0;
  const Eigen::MatrixXd formal = sigma0_sq * schur_inv;

  // Cluster-robust (sandwich) variances: the diagonal of schur_inv (sum over clusters of
  // v v^T) schur_inv, v = the cluster's score with its plane marginalised, that is the sum of
  // (schur_inv v)^2; the scores in chunks of a fixed width on the threads, summed in chunk
  // order (the same bits for any count).
  Eigen::VectorXd sandwich = Eigen::VectorXd::Zero(n_);
  {
    std::vector<const ClusterScore*> scores;
    scores.reserve(clusters_.size());
    for (const auto& [key, c] : clusters_) scores.push_back(&c);
    constexpr std::size_t kChunk = 256;
    const std::size_t chunks = (scores.size() + kChunk - 1) / kChunk;
    std::vector<Eigen::VectorXd> sums(chunks);
    ForEachInParallel(chunks, settings_.threads, [&](std::size_t c, std::size_t) {
      const std::size_t begin = c * kChunk;
      const std::size_t width = std::min(kChunk, scores.size() - begin);
      Eigen::MatrixXd v(n_, static_cast<Eigen::Index>(width));
      for (std::size_t j = 0; j < width; ++j) {
        const ClusterScore& score = *scores[begin + j];
        v.col(static_cast<Eigen::Index>(j)) =
            score.e - h_ep[score.group] * (h_pp_inv[score.group] * score.p);
      }
      sums[c] = (schur_inv * v).rowwise().squaredNorm();
    });
    for (const Eigen::VectorXd& sum : sums) sandwich += sum;
  }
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
      const Eigen::MatrixXd ep = h_ep[g] - b.h_ep;
      const Eigen::Matrix3d pp_inv = PseudoInverse3(h_pp[g] - b.h_pp);
      const Eigen::VectorXd rhs = b.b_e - ep * (pp_inv * b.b_p);
      for (int a = 0; a < m; ++a) {
        r(a) += rhs(known[a]);
        sides.block<1, 3>(a, 6 * j) = h_ep[g].row(known[a]);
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
  // Leaving out a set of blocks of distinct planes (one block, or one line's) changes the
  // known parameters' matrix S by a term of low rank, U W U^T, with per block
  // [h_ep (3) | ep (3)] in U and diag(h_pp^-1, -pp^-1) in W, then the union of the blocks'
  // supports (t unit columns) with minus the sum of their h_ss (the sum in step_without).
  // The step is y - Z (I + W U^T Z)^-1 W U^T y with y = S^-1 r and Z = S^-1 U (Woodbury,
  // with W not inverted): from one inverse of S instead of a solve of S + U W U^T per set.
  // Used while the rank stays below a third of the known parameters. A block's h_ep and b_e
  // are zero off its support, so Z and y come from S^-1 h_ep of each plane (once per plane)
  // and from S^-1's columns on the supports.
  // S over the known parameters, and its inverse: schur_inv's where every free parameter is
  // known, else its own (scaled to a unit diagonal for it).
  Eigen::MatrixXd s_known, s_inv;
  std::vector<Eigen::MatrixXd> s_inv_h_ep(static_cast<std::size_t>(group_count));
  if (settings_.low_rank_jackknife && m > 0) {
    Eigen::MatrixXd& s = s_known;
    s.resize(m, m);
    for (int a = 0; a < m; ++a)
      for (int c = 0; c < m; ++c) s(a, c) = schur(known[a], known[c]);
    bool all_free_known = true;
    for (int k = 0; k < n_; ++k) all_free_known = all_free_known && (fixed[k] || !out.singular[k]);
    if (all_free_known) {
      s_inv.resize(m, m);
      for (int a = 0; a < m; ++a)
        for (int c = 0; c < m; ++c) s_inv(a, c) = schur_inv(known[a], known[c]);
    } else {
      Eigen::VectorXd d(m);
      for (int a = 0; a < m; ++a) d(a) = s(a, a) > 0 ? 1.0 / std::sqrt(s(a, a)) : 1.0;
      const Eigen::MatrixXd scaled = d.asDiagonal() * s * d.asDiagonal();
      s_inv =
          d.asDiagonal() * scaled.ldlt().solve(Eigen::MatrixXd::Identity(m, m)) * d.asDiagonal();
    }
    ForEachInParallel(static_cast<std::size_t>(group_count), settings_.threads,
                      [&](std::size_t g, std::size_t) {
                        Eigen::MatrixXd h(m, 3);
                        for (int a = 0; a < m; ++a) h.row(a) = h_ep[g].row(known[a]);
                        s_inv_h_ep[g] = s_inv * h;
                      });
  }
  auto step_without_low_rank =
      [&](const std::vector<const PlaneLineBlock*>& left_out) -> std::optional<Eigen::VectorXd> {
    if (s_inv.size() == 0) return std::nullopt;
    const int count = static_cast<int>(left_out.size());
    std::vector<int> at;                                     // the supports' places in known
    std::vector<int> slot(static_cast<std::size_t>(m), -1);  // a place's column after 6 count
    for (const PlaneLineBlock* b : left_out) {
      for (const int global : b->support) {
        const int a = place[static_cast<std::size_t>(global)];
        if (a < 0 || slot[static_cast<std::size_t>(a)] >= 0) continue;
        slot[static_cast<std::size_t>(a)] = static_cast<int>(at.size());
        at.push_back(a);
      }
    }
    const int t = static_cast<int>(at.size());
    const int head = 6 * count;
    const int k = head + t;
    if (3 * k >= m) return std::nullopt;
    Eigen::MatrixXd u_head(m, head), z(m, k);  // U's first 6 count columns; Z = S^-1 U
    Eigen::MatrixXd w = Eigen::MatrixXd::Zero(k, k);
    Eigen::VectorXd r = Eigen::VectorXd::Zero(m), y = Eigen::VectorXd::Zero(m);
    Eigen::VectorXd b_e_support = Eigen::VectorXd::Zero(t);
    for (int j = 0; j < count; ++j) {
      const PlaneLineBlock& b = *left_out[static_cast<std::size_t>(j)];
      const int g = b.group;
      const Eigen::Matrix3d pp_inv = PseudoInverse3(h_pp[g] - b.h_pp);
      const Eigen::Vector3d c = pp_inv * b.b_p;
      for (int a = 0; a < m; ++a) {
        u_head.row(a).segment<3>(6 * j) = h_ep[g].row(known[a]);
        u_head.row(a).segment<3>(6 * j + 3) = h_ep[g].row(known[a]) - b.h_ep.row(known[a]);
      }
      w.block<3, 3>(6 * j, 6 * j) = h_pp_inv[g];
      w.block<3, 3>(6 * j + 3, 6 * j + 3) = -pp_inv;
      // S^-1 ep = S^-1 h_ep - S^-1 (the block's h_ep, on its support).
      z.middleCols<3>(6 * j) = s_inv_h_ep[static_cast<std::size_t>(g)];
      z.middleCols<3>(6 * j + 3) = z.middleCols<3>(6 * j);
      for (std::size_t x = 0; x < b.support.size(); ++x) {
        const int gx = b.support[x];
        const int a = place[static_cast<std::size_t>(gx)];
        if (a < 0) continue;
        const int sx = slot[static_cast<std::size_t>(a)];
        z.middleCols<3>(6 * j + 3).noalias() -= s_inv.col(a) * b.h_ep.row(gx);
        r(a) += b.b_e(gx);
        b_e_support(sx) += b.b_e(gx);
        for (std::size_t q = 0; q < b.support.size(); ++q) {
          const int aq = place[static_cast<std::size_t>(b.support[q])];
          if (aq < 0) continue;
          w(head + sx, head + slot[static_cast<std::size_t>(aq)]) -=
              b.h_ss(static_cast<Eigen::Index>(x), static_cast<Eigen::Index>(q));
        }
      }
      // r = sum of b_e - ep c over the known parameters; y = S^-1 r.
      r.noalias() -= u_head.middleCols<3>(6 * j + 3) * c;
      y.noalias() -= z.middleCols<3>(6 * j + 3) * c;
    }
    for (int i = 0; i < t; ++i) z.col(head + i) = s_inv.col(at[static_cast<std::size_t>(i)]);
    y.noalias() += z.rightCols(t) * b_e_support;
    auto u_transpose_times = [&](const Eigen::MatrixXd& x) {  // U^T x
      Eigen::MatrixXd out(k, x.cols());
      out.topRows(head).noalias() = u_head.transpose() * x;
      for (int i = 0; i < t; ++i) out.row(head + i) = x.row(at[static_cast<std::size_t>(i)]);
      return out;
    };
    auto u_times = [&](const Eigen::VectorXd& v) {  // U v
      Eigen::VectorXd out = u_head * v.head(head);
      for (int i = 0; i < t; ++i) out(at[static_cast<std::size_t>(i)]) += v(head + i);
      return out;
    };
    const Eigen::PartialPivLU<Eigen::MatrixXd> inner(Eigen::MatrixXd::Identity(k, k) +
                                                     w * u_transpose_times(z));
    auto correct = [&](const Eigen::VectorXd& s_inv_rhs) -> Eigen::VectorXd {
      return s_inv_rhs - z * inner.solve(w * u_transpose_times(s_inv_rhs));
    };
    // One step of iterative refinement against S + U W U^T itself: the explicit inverse loses
    // digits where S is ill-conditioned, the refined step is as good as a solve.
    Eigen::VectorXd x = correct(y);
    const Eigen::VectorXd residual = r - s_known * x - u_times(w * u_transpose_times(x));
    x += correct(s_inv * residual);
    Eigen::VectorXd step = Eigen::VectorXd::Zero(n_);
    for (int a = 0; a < m; ++a) step(known[a]) = x(a);
    return step;
  };
  auto jackknife_of = [&](const std::vector<std::vector<const PlaneLineBlock*>>& sets) {
    // Each set on any thread, summed in set order: the same bits for any thread count.
    std::vector<Eigen::VectorXd> steps(sets.size());
    ForEachInParallel(sets.size(), settings_.threads, [&](std::size_t i, std::size_t) {
      std::optional<Eigen::VectorXd> low_rank = step_without_low_rank(sets[i]);
      steps[i] = low_rank ? std::move(*low_rank) : step_without(sets[i]);
    });
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(n_);
    for (const auto& d : steps) mean += d;
    mean /= static_cast<double>(steps.size());
    Eigen::VectorXd var = Eigen::VectorXd::Zero(n_);  // the variances only
    for (const auto& d : steps) var += (d - mean).cwiseAbs2();
    return Eigen::VectorXd(
        var * ((static_cast<double>(steps.size()) - 1.0) / static_cast<double>(steps.size())));
  };
  Eigen::VectorXd jackknife = Eigen::VectorXd::Zero(n_);
  if (settings_.jackknife &&
      blocks_.size() >= static_cast<std::size_t>(settings_.jackknife_min_blocks)) {
    std::vector<std::vector<const PlaneLineBlock*>> one_each;
    for (const auto& [key, b] : blocks_) one_each.push_back({&b});
    jackknife = jackknife_of(one_each);
  }
  Eigen::VectorXd line_jackknife = Eigen::VectorXd::Zero(n_);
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
    const double robust = std::max({sandwich(k), jackknife(k), line_jackknife(k)});
    if (formal(k, k) > 0 && robust > formal(k, k)) inflate(k) = std::sqrt(robust / formal(k, k));
  }
  out.covariance = inflate.asDiagonal() * formal * inflate.asDiagonal();
  out.sandwich_variance = std::move(sandwich);
  out.jackknife_variance = std::move(jackknife);
  out.line_jackknife_variance = std::move(line_jackknife);
  out.schur = schur;
  return out;
}

}  // namespace boresight::detail
