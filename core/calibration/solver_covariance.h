#pragma once
// The uncertainty of the solver's global parameters (the extrinsics, the time offset and the
// trajectory correction knots) with the planes marginalised, from the Jacobians at the
// solution (internal to the calibration layer; see extrinsics_solver.h for the method):
//   formal     sigma0^2 (Schur complement of the IRLS normal matrix)^-1
//   sandwich   cluster-robust, one cluster per (plane group, line, cluster_duration_s slot)
//   jackknife  delete-one-(plane group, line), one Newton step from the solution; with
//              jackknife_lines also delete-one-line (all of a line's blocks at once)
// Each parameter's variance is the largest of the three (the formal correlations kept).

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cstddef>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

namespace boresight::detail {

struct CovarianceSettings {
  double cluster_duration_s = 2.0;
  bool jackknife = true;
  int jackknife_min_blocks = 20;
  bool jackknife_lines = true;  // also delete-one-line (every plane group of one line)
  int jackknife_min_lines = 6;
  int threads = 0;  // the jackknife's left-out sets at once (0: one per core, at most 4)
  // A left-out set's step (one block, or one line's blocks) from one inverse and a low-rank
  // update where its rank is small (false: a solve per set; the same steps to rounding).
  bool low_rank_jackknife = true;
  // Global parameters from this index on (the trajectory correction's knots, which their
  // priors make positive definite) are eliminated first, by a Cholesky factorization, and
  // only the leading ones' Schur complement is eigen-decomposed (FreeInverse); 0: one eigen
  // decomposition of them all.
  int knots_begin = 0;
};

// Global parameters touched by one residual: their indices and Jacobian entries (reported
// units: deg, m, s).
struct SparseRow {
  std::vector<int> index;
  std::vector<double> value;
  void Clear() {
    index.clear();
    value.clear();
  }
  void Push(int i, double v) {
    index.push_back(i);
    value.push_back(v);
  }
};

class CovarianceAccumulator {
 public:
  CovarianceAccumulator(int global_count, int group_count, const CovarianceSettings& settings);
  // Not copied: it points into its own maps (AddPoint's last cluster and block).
  CovarianceAccumulator(const CovarianceAccumulator&) = delete;
  CovarianceAccumulator& operator=(const CovarianceAccumulator&) = delete;

  // One point's residual r (m) with robust weight w, its global row and its plane Jacobian in
  // the plane's tangent space (two normal directions, offset). `point_weight`: the point's own
  // weight (SolverPoint::weight), already in r and the Jacobians; sigma0 is that of the
  // points' distances (r / sqrt(point_weight)), a lone point's noise.
  void AddPoint(const SparseRow& global, const Eigen::Vector3d& plane, double r, double w,
                int group, int line, double time_s, double point_weight = 1.0);
  // AddPoint's arguments, for AddPoints.
  struct PointTerms {
    SparseRow global;
    Eigen::Vector3d plane = Eigen::Vector3d::Zero();
    double r = 0.0, w = 1.0;
    int group = 0, line = 0;
    double time_s = 0.0, point_weight = 1.0;
  };
  // The first `count` of `points`, as AddPoint one after the other would add them (the same
  // bits), each (plane group, line) block's points on one of `threads` threads: every sum is
  // kept per block, in its points' order, and the blocks are summed in their order by
  // Finish, so the bits do not depend on the thread count.
  void AddPoints(const std::vector<PointTerms>& points, std::size_t count, int threads);
  // A prior's information on parameter pairs (reported units): h(i, j) += value.
  void AddInformation(int i, int j, double value);

  struct Result {
    Eigen::MatrixXd schur;       // global normal matrix with the planes marginalised
    Eigen::MatrixXd covariance;  // the reported one (largest of the three, per parameter)
    std::vector<bool> singular;  // free parameters without information
    // Each global parameter's variance by the three estimates (reported units; 0 where one
    // did not run): the covariance's diagonal is the largest of them and the formal one.
    Eigen::VectorXd sandwich_variance, jackknife_variance, line_jackknife_variance;
    double sigma0_m = 0.0;  // a-posteriori residual sigma
  };
  // `fixed`: per global parameter; `dof`: points minus unknowns.
  Result Finish(const std::vector<bool>& fixed, double dof) const;

 private:
  struct ClusterScore {
    int group = 0;
    Eigen::VectorXd e;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
  };
  struct PlaneLineBlock {
    int group = 0;
    // The block's own information among the global parameters its points touch (a line's
    // knots, not the flight's): `support` in the order first touched, `local_of` a global
    // index's place in it (-1: untouched), h_ss over it.
    std::vector<int> support;
    std::vector<int> local_of;
    Eigen::MatrixXd h_ss;
    int Local(int global_index);  // its place, added when new
    Eigen::MatrixXd h_ep;
    Eigen::Matrix3d h_pp = Eigen::Matrix3d::Zero();
    Eigen::VectorXd b_e;
    Eigen::Vector3d b_p = Eigen::Vector3d::Zero();
    double weighted_sum2 = 0.0;  // w r^2 / point_weight summed
  };
  // The whole flight's sums, from the blocks in key order and the priors (h_ee_).
  struct Sums {
    Eigen::MatrixXd h_ee;
    std::vector<Eigen::MatrixXd> h_ep;  // per group, n x 3
    std::vector<Eigen::Matrix3d> h_pp;
    double weighted_sum2 = 0.0;
  };
  Sums Summed() const;

  int n_;
  int group_count_;
  CovarianceSettings settings_;
  Eigen::MatrixXd h_ee_;  // the priors' information (AddInformation); the points' are per block
  std::map<std::tuple<int, int, long>, ClusterScore> clusters_;
  std::map<std::pair<int, int>, PlaneLineBlock> blocks_;
  // The last point's cluster and block (the points come mostly grouped by plane and line, so
  // most points skip the maps' searches; map entries do not move).
  std::tuple<int, int, long> last_cluster_key_;
  ClusterScore* last_cluster_ = nullptr;
  std::pair<int, int> last_block_key_;
  PlaneLineBlock* last_block_ = nullptr;
};

// A normal matrix over its free parameters (not `fixed`), scaled to a unit diagonal (d: one
// over the square root of each diagonal entry, 0 where it is not positive), and the scaled
// matrix's eigen decomposition.
struct ScaledFreeEigen {
  ScaledFreeEigen(const Eigen::MatrixXd& normal, const std::vector<bool>& fixed);
  std::vector<int> free;  // the free parameters' indices, in order
  Eigen::VectorXd d;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig;
  // The pseudo-inverse over the free parameters in the `count` x `count` layout (fixed ones'
  // rows and columns 0); eigenvalues below 1e-10 are left out, and `singular` (resized to
  // `count`) marks the free parameters in such a direction.
  Eigen::MatrixXd PseudoInverse(int count, std::vector<bool>* singular) const;
};

// ScaledFreeEigen(normal, fixed).PseudoInverse(count, singular), to rounding where the
// leading parameters [0, knots_begin) are not singular, with the parameters from knots_begin
// on eliminated first by a Cholesky factorization (falls back to the eigen decomposition of
// them all when that block is not positive definite, or when knots_begin <= 0). With 823
// parameters (a ten-minute flight's) the eigen decomposition took 0.54 s, this 0.06-0.1 s.
// `threads`: for the knots' inverse, in column chunks (the same bits for any count).
Eigen::MatrixXd FreeInverse(const Eigen::MatrixXd& normal, const std::vector<bool>& fixed,
                            int knots_begin, int threads, std::vector<bool>* singular);

// Of a symmetric positive semi-definite 3x3 matrix; directions below 1e-12 of the largest
// singular value count as empty.
Eigen::Matrix3d PseudoInverse3(const Eigen::Matrix3d& m);

}  // namespace boresight::detail
