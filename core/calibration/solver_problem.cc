#include "core/calibration/solver_problem.h"

#include <ceres/ceres.h>
#include <ceres/product_manifold.h>
#include <ceres/sphere_manifold.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include "core/calibration/solver_residuals.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace boresight::detail {
namespace {

class CallbackAdapter : public ceres::IterationCallback {
 public:
  CallbackAdapter(const double* extrinsics, const SolverIterationCallback* callback,
                  std::vector<SolverIteration>* log, bool* cancelled, const SolverOptions& options)
      : extrinsics_(extrinsics),
        callback_(callback),
        log_(log),
        cancelled_(cancelled),
        options_(options) {}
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
    if (s.iteration > 0 && s.step_is_successful) {
      small_steps_ = SmallStep(it) ? small_steps_ + 1 : 0;
      if (small_steps_ >= kSmallStepsToStop) {
        stopped_on_small_steps_ = true;
        return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
      }
    }
    if (s.step_is_successful) last_ = it;
    return ceres::SOLVER_CONTINUE;
  }
  // True when the solve ended because the calibration parameters stopped moving
  // (SolverOptions::extrinsics_step_tolerance_*), not on Ceres' own criteria.
  bool StoppedOnSmallSteps() const { return stopped_on_small_steps_; }

 private:
  static constexpr int kSmallStepsToStop = 2;
  bool SmallStep(const SolverIteration& it) const {
    for (int i = 0; i < 6; ++i) {
      const double tolerance = IsAngle(i) ? options_.extrinsics_step_tolerance_deg
                                          : options_.extrinsics_step_tolerance_m;
      if (!(std::abs(it.estimate[i] - last_.estimate[i]) <= tolerance)) return false;
    }
    return std::abs(it.time_offset_s - last_.time_offset_s) <= options_.extrinsics_step_tolerance_s;
  }
  const double* extrinsics_;
  const SolverIterationCallback* callback_;
  std::vector<SolverIteration>* log_;
  bool* cancelled_;
  const SolverOptions& options_;
  SolverIteration last_;
  int small_steps_ = 0;
  bool stopped_on_small_steps_ = false;
};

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

}  // namespace

SolverResult SolveOnce(const std::vector<SolverPoint>& points,
                       const std::vector<Eigen::Vector4d>& initial_planes,
                       const Extrinsics& initial, double initial_time_offset_s,
                       const SolverOptions& options, const SolverIterationCallback& callback,
                       const IsFinalSolve& is_final) {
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

  // The trajectory correction's knots (TrajectoryKnots), or none.
  const TrajectoryKnots knots(points, options);
  const int knot_count = knots.count();
  // ... then the attitude correction's knots (rad), at the same times, or none. One block of
  // memory: Ceres orders the parameter blocks of a group by address, so two allocations
  // could come in either order and the solve would differ in its last bits from run to run.
  const bool attitude = knot_count > 0 && knots.attitude();
  const int attitude_count = attitude ? knot_count : 0;
  std::vector<Eigen::Vector3d> knot_storage(knot_count + attitude_count, Eigen::Vector3d::Zero());
  Eigen::Vector3d* const knot_values = knot_storage.data();
  Eigen::Vector3d* const attitude_values = knot_storage.data() + knot_count;

  // The points' cost functions and the loss function are owned here, not by the problem:
  // Ceres counts the references of what it owns in a hash map, one entry per residual block.
  // Declared before the problem, so that they outlive it.
  std::unique_ptr<ceres::LossFunction> loss_function;
  if (options.loss == RobustLoss::kHuber) {
    loss_function = std::make_unique<ceres::HuberLoss>(options.loss_scale_m);
  }
  if (options.loss == RobustLoss::kCauchy) {
    loss_function = std::make_unique<ceres::CauchyLoss>(options.loss_scale_m);
  }
  std::vector<std::unique_ptr<ceres::CostFunction>> point_costs;
  point_costs.reserve(points.size());
  std::vector<std::unique_ptr<ceres::CostFunction>> other_costs;  // the blocks and the priors
  auto own = [&other_costs](ceres::CostFunction* cost) {
    other_costs.emplace_back(cost);
    return cost;
  };
  // The points' blocks (points_per_residual_block > 1), evaluated on `threads` threads by
  // ParallelPointsEvaluation when there are more than one. Declared before the problem.
  std::vector<RobustPointsCost*> point_blocks;
  const int threads = static_cast<int>(ParallelThreads(options.num_threads));
  std::unique_ptr<ParallelPointsEvaluation> parallel_evaluation;
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  // Ceres asks for the evaluation callback when the problem is made, the blocks come later:
  // it is set up empty and given them below.
  if (threads > 1 && options.points_per_residual_block > 1) {
    parallel_evaluation = std::make_unique<ParallelPointsEvaluation>(threads);
    problem_options.evaluation_callback = parallel_evaluation.get();
  }
  ceres::Problem problem(problem_options);
  std::vector<TrajectoryKnots::Position> positions(points.size());
  const std::vector<double> weights = PointWeights(points, initial_planes, initial, options);
  for (std::size_t i = 0; i < points.size(); ++i) {
    SolverPoint p = points[i];
    p.weight = weights[i];
    ceres::CostFunction* cost = nullptr;
    if (attitude) {
      positions[i] = knots.PositionOf(p.time_s);
      cost = options.analytic_derivatives
                 ? static_cast<ceres::CostFunction*>(
                       new AttitudeCorrectedPointToPlaneCost(p, positions[i].fraction))
                 : new ceres::AutoDiffCostFunction<AttitudeCorrectedPointToPlaneResidual, 1, kP, 4,
                                                   3, 3, 3, 3>(
                       new AttitudeCorrectedPointToPlaneResidual(p, positions[i].fraction));
    } else if (knot_count > 0) {
      positions[i] = knots.PositionOf(p.time_s);
      cost = options.analytic_derivatives
                 ? static_cast<ceres::CostFunction*>(
                       new CorrectedPointToPlaneCost(p, positions[i].fraction))
                 : new ceres::AutoDiffCostFunction<CorrectedPointToPlaneResidual, 1, kP, 4, 3, 3>(
                       new CorrectedPointToPlaneResidual(p, positions[i].fraction));
    } else {
      cost = options.analytic_derivatives
                 ? static_cast<ceres::CostFunction*>(new PointToPlaneCost(p))
                 : new ceres::AutoDiffCostFunction<PointToPlaneResidual, 1, kP, 4>(
                       new PointToPlaneResidual(p));
    }
    point_costs.emplace_back(cost);
  }
  // The parameter blocks of point i: the extrinsics, its plane, with the trajectory
  // correction its knots.
  auto params_of = [&](std::size_t i, double** params) {
    params[0] = extrinsics;
    params[1] = planes[points[i].group].data();
    if (knot_count > 0) {
      params[2] = knot_values[positions[i].knot].data();
      params[3] = knot_values[positions[i].knot + 1].data();
    }
    if (attitude) {
      params[4] = attitude_values[positions[i].knot].data();
      params[5] = attitude_values[positions[i].knot + 1].data();
    }
  };
  const int blocks_per_point = attitude ? 6 : knot_count > 0 ? 4 : 2;
  if (options.points_per_residual_block <= 1) {
    // A residual block per point, with Ceres' loss.
    for (std::size_t i = 0; i < points.size(); ++i) {
      double* params[6];
      params_of(i, params);
      problem.AddResidualBlock(point_costs[i].get(), loss_function.get(), params, blocks_per_point);
    }
  } else {
    // Points with the same parameter blocks (plane, knot interval) share a residual block of
    // up to points_per_residual_block rows, in their order: a residual block per point had
    // spent most of a solve in Ceres' per-block bookkeeping.
    const std::size_t points_per_block =
        static_cast<std::size_t>(options.points_per_residual_block);
    auto key = [&](std::size_t i) {
      return std::make_pair(points[i].group, knot_count > 0 ? positions[i].knot : 0);
    };
    // In the order of key(i), ties in index order.
    std::vector<int> knot_of(points.size(), 0), group_of(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      group_of[i] = points[i].group;
      if (knot_count > 0) knot_of[i] = positions[i].knot;
    }
    const std::vector<std::size_t> order =
        OrderByKeys(group_of, group_count, knot_of, std::max(knot_count, 1));
    for (std::size_t begin = 0; begin < order.size();) {
      std::size_t end = begin + 1;
      while (end < order.size() && end - begin < points_per_block &&
             key(order[end]) == key(order[begin])) {
        ++end;
      }
      std::vector<const ceres::CostFunction*> members;
      members.reserve(end - begin);
      for (std::size_t k = begin; k < end; ++k) members.push_back(point_costs[order[k]].get());
      double* params[6];
      params_of(order[begin], params);
      auto* block = new RobustPointsCost(std::move(members), loss_function.get(),
                                         options.compress_residual_blocks);
      block->SetParameterBlocks(std::vector<double*>(params, params + blocks_per_point));
      point_blocks.push_back(block);
      problem.AddResidualBlock(own(block), nullptr, params, blocks_per_point);
      begin = end;
    }
    if (parallel_evaluation) parallel_evaluation->SetBlocks(point_blocks);
  }
  // The Gauss-Markov prior of each chain of knots, in units of the point noise.
  auto add_chain_prior = [&](Eigen::Vector3d* values, int count,
                             const TrajectoryKnots::Weights& w) {
    for (int k = 0; k < count; ++k) {
      if (k == 0) {
        problem.AddResidualBlock(own(new ceres::AutoDiffCostFunction<KnotPriorResidual, 3, 3>(
                                     new KnotPriorResidual{{w.first[0], w.first[1], w.first[2]}})),
                                 nullptr, values[0].data());
      } else {
        problem.AddResidualBlock(
            own(new ceres::AutoDiffCostFunction<KnotStepResidual, 3, 3, 3>(
                new KnotStepResidual{knots.phi(), {w.step[0], w.step[1], w.step[2]}})),
            nullptr, values[k - 1].data(), values[k].data());
      }
    }
  };
  add_chain_prior(knot_values, knot_count, knots.position());
  add_chain_prior(attitude_values, attitude_count, knots.attitude_weights());
  std::vector<int> held_axes;
  for (int a = 0; a < 3 && attitude; ++a) {
    if (!knots.estimated(a)) held_axes.push_back(a);
  }
  if (!held_axes.empty()) {
    for (int k = 0; k < attitude_count; ++k)
      problem.SetManifold(attitude_values[k].data(), new ceres::SubsetManifold(3, held_axes));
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
    const double center = IsTime(i)                         ? 0.0  // the manifest's offset
                          : !options.has_stabilizing_center ? extrinsics[i]
                          : IsAngle(i) ? DegToRad(options.stabilizing_center[i])
                                       : options.stabilizing_center[i];
    priors.push_back({i, center, options.point_sigma_m / sigma});
  }
  for (const ParameterPriorResidual& prior : priors) {
    problem.AddResidualBlock(own(new ceres::AutoDiffCostFunction<ParameterPriorResidual, 1, kP>(
                                 new ParameterPriorResidual(prior))),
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

  // Points in chunks on `threads` threads, each result stored by index: the same bits for any
  // count.
  constexpr std::size_t kChunkPoints = 4096;
  auto for_each_point = [&](std::size_t begin, std::size_t end, const auto& task) {
    const std::size_t chunks = (end - begin + kChunkPoints - 1) / kChunkPoints;
    ForEachInParallel(chunks, threads, [&](std::size_t c, std::size_t) {
      for (std::size_t i = begin + c * kChunkPoints;
           i < std::min(end, begin + (c + 1) * kChunkPoints); ++i) {
        task(i);
      }
    });
  };
  auto residuals_now = [&]() {
    std::vector<double> r(points.size());
    for_each_point(0, points.size(), [&](std::size_t i) {
      double* params[6];
      params_of(i, params);
      point_costs[i]->Evaluate(params, &r[i], nullptr);
      r[i] /= std::sqrt(weights[i]);  // the distance
    });
    return r;
  };
  // Plain residuals before.
  result.residuals_before = ResidualStatistics::Of(residuals_now());

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (int g = 0; g < group_count; ++g) ordering->AddElementToGroup(planes[g].data(), 0);
  ordering->AddElementToGroup(extrinsics, 1);
  for (int k = 0; k < knot_count; ++k) ordering->AddElementToGroup(knot_values[k].data(), 1);
  for (int k = 0; k < attitude_count; ++k)
    ordering->AddElementToGroup(attitude_values[k].data(), 1);
  solver_options.linear_solver_ordering.reset(ordering);
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.gradient_tolerance = 1e-14;
  solver_options.num_threads = 1;  // more would change the bits (ParallelPointsEvaluation)
  solver_options.update_state_every_iteration = true;
  solver_options.logging_type = ceres::SILENT;
  bool cancelled = false;
  CallbackAdapter adapter(extrinsics, &callback, &result.iterations, &cancelled, options);
  solver_options.callbacks.push_back(&adapter);

  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  result.cancelled = cancelled;
  result.converged = !cancelled && (summary.termination_type == ceres::CONVERGENCE ||
                                    adapter.StoppedOnSmallSteps());
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  for (int i = 0; i < 6; ++i)
    result.estimate[i] = IsAngle(i) ? extrinsics[i] * kDegPerRad : extrinsics[i];
  result.time_offset_s = extrinsics[kTimeOffsetIndex];
  result.planes.resize(group_count);
  for (int g = 0; g < group_count; ++g) result.planes[g] = planes[g];
  result.message = summary.BriefReport();
  if (adapter.StoppedOnSmallSteps())
    result.message += " (the calibration parameters stopped moving)";
  if (summary.termination_type == ceres::FAILURE || !std::isfinite(summary.final_cost)) {
    result.usable = false;
    result.message = "solver failed: " + summary.message;
    result.covariance.setConstant(std::numeric_limits<double>::infinity());
    return result;
  }
  if (knot_count > 0) {
    result.trajectory.knot_times_s = knots.times();
    result.trajectory.knot_offsets_m.assign(knot_values, knot_values + knot_count);
    for (int k = 0; k < attitude_count; ++k)
      result.trajectory.knot_attitude_deg.push_back(attitude_values[k] * kDegPerRad);
  }
  const std::vector<double> residuals = residuals_now();
  result.residuals_after = ResidualStatistics::Of(residuals);
  if (is_final && !is_final(result)) return result;  // an outlier pass: no covariance

  // --- covariance: Schur complement of the IRLS normal matrix, planes marginalised --------
  // Global parameters: the kP solver parameters (deg, m, s), then 3 per knot (m), then with
  // the attitude correction 3 per knot (rad). Plane tangent space: 2 normal directions +
  // offset.
  const int attitude_base = kP + 3 * knot_count;
  const int global_count = attitude_base + (attitude ? 3 * knot_count : 0);
  CovarianceSettings settings;
  settings.cluster_duration_s = options.cluster_duration_s;
  settings.jackknife = options.jackknife;
  settings.jackknife_min_blocks = options.jackknife_min_blocks;
  settings.jackknife_lines = options.jackknife_lines;
  settings.jackknife_min_lines = options.jackknife_min_lines;
  settings.threads = threads;
  settings.knots_begin = kP;
  CovarianceAccumulator accumulator(global_count, group_count, settings);
  std::vector<Eigen::Vector3d> b1(group_count), b2(group_count);
  for (int g = 0; g < group_count; ++g) TangentBasis(planes[g].head<3>(), &b1[g], &b2[g]);
  // Each point's residual, Jacobians and covariance terms, a batch at a time on the threads,
  // then added to the accumulator (each plane-line block's points on one thread, in order).
  constexpr std::size_t kBatchPoints = 4 * kChunkPoints;
  std::vector<CovarianceAccumulator::PointTerms> batch(std::min(points.size(), kBatchPoints));
  for (std::size_t begin = 0; begin < points.size(); begin += kBatchPoints) {
    const std::size_t end = std::min(points.size(), begin + kBatchPoints);
    for_each_point(begin, end, [&](std::size_t i) {
      double r = 0.0;
      double j_e[kP], j_plane[4], j_k0[3], j_k1[3], j_a0[3], j_a1[3];
      double* params[6];
      params_of(i, params);
      double* jac[6] = {j_e, j_plane, j_k0, j_k1, j_a0, j_a1};
      point_costs[i]->Evaluate(params, &r, jac);
      CovarianceAccumulator::PointTerms& t = batch[i - begin];
      SparseRow& row = t.global;
      row.Clear();
      for (int k = 0; k < kP; ++k) {
        if (!fixed[k]) row.Push(k, j_e[k] * ToSolverUnits(k));
      }
      if (knot_count > 0) {
        const int base = kP + 3 * positions[i].knot;
        for (int a = 0; a < 3; ++a) row.Push(base + a, j_k0[a]);
        for (int a = 0; a < 3; ++a) row.Push(base + 3 + a, j_k1[a]);
      }
      if (attitude) {
        const int base = attitude_base + 3 * positions[i].knot;
        for (int a = 0; a < 3; ++a) {
          if (knots.estimated(a)) row.Push(base + a, j_a0[a]);
        }
        for (int a = 0; a < 3; ++a) {
          if (knots.estimated(a)) row.Push(base + 3 + a, j_a1[a]);
        }
      }
      const int g = points[i].group;
      const Eigen::Vector3d jn(j_plane[0], j_plane[1], j_plane[2]);
      t.plane = Eigen::Vector3d(jn.dot(b1[g]), jn.dot(b2[g]), j_plane[3]);
      t.r = r;
      t.w = RobustWeight(options.loss, options.loss_scale_m, r);
      t.group = g;
      t.line = points[i].line_id;
      t.time_s = points[i].time_s;
      t.point_weight = weights[i];
    });
    accumulator.AddPoints(batch, end - begin, threads);
  }
  for (const ParameterPriorResidual& p : priors) {
    // The prior enters with the weight it has in the cost (point_sigma / prior_sigma).
    const double unit = ToSolverUnits(p.component);  // the weight per deg for angles
    accumulator.AddInformation(p.component, p.component, p.weight * p.weight * unit * unit);
  }
  // The same priors' information, for a chain whose knot k, axis a is parameter base + 3k + a.
  auto add_chain_information = [&](int base, const TrajectoryKnots::Weights& w) {
    for (int k = 0; k < knot_count; ++k) {
      for (int a = 0; a < 3; ++a) {
        const int i = base + 3 * k + a;
        if (k == 0) {
          accumulator.AddInformation(i, i, w.first[a] * w.first[a]);
          continue;
        }
        const int j = i - 3;  // the previous knot, same axis: w (c_k - phi c_k-1)
        const double w2 = w.step[a] * w.step[a];
        accumulator.AddInformation(i, i, w2);
        accumulator.AddInformation(j, j, w2 * knots.phi() * knots.phi());
        accumulator.AddInformation(i, j, -w2 * knots.phi());
        accumulator.AddInformation(j, i, -w2 * knots.phi());
      }
    }
  };
  add_chain_information(kP, knots.position());
  if (attitude) add_chain_information(attitude_base, knots.attitude_weights());
  std::vector<bool> global_fixed(global_count, false);
  int free_count = 0;
  for (int k = 0; k < kP; ++k) {
    global_fixed[k] = fixed[k];
    free_count += fixed[k] ? 0 : 1;
  }
  const double dof = static_cast<double>(points.size()) - free_count - 3.0 * group_count;
  const CovarianceAccumulator::Result cov = accumulator.Finish(global_fixed, dof);
  SetUncertainty(cov, points, positions, knots, knot_values, attitude ? attitude_values : nullptr,
                 fixed, options, &result);
  result.usable = !cancelled && std::isfinite(result.sigma0_m);
  for (int k = 0; k < 6; ++k) {
    if (!std::isfinite(result.estimate[k])) result.usable = false;
  }
  if (!std::isfinite(result.time_offset_s)) result.usable = false;
  if (cancelled)
    result.message = "cancelled after " + std::to_string(result.iterations.size()) + " iterations";
  return result;
}

std::vector<std::size_t> OrderByKeys(const std::vector<int>& major, int major_count,
                                     const std::vector<int>& minor, int minor_count) {
  const std::size_t n = major.size();
  auto counting_pass = [n](const std::vector<int>& key, int count,
                           const std::vector<std::size_t>& in) {
    std::vector<std::size_t> start(static_cast<std::size_t>(count) + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++start[static_cast<std::size_t>(key[i]) + 1];
    for (int k = 0; k < count; ++k) start[k + 1] += start[k];
    std::vector<std::size_t> out(n);
    for (std::size_t i : in) out[start[static_cast<std::size_t>(key[i])]++] = i;
    return out;
  };
  std::vector<std::size_t> identity(n);
  for (std::size_t i = 0; i < n; ++i) identity[i] = i;
  return counting_pass(major, major_count, counting_pass(minor, minor_count, identity));
}

void TangentBasis(const Eigen::Vector3d& n, Eigen::Vector3d* b1, Eigen::Vector3d* b2) {
  const Eigen::Vector3d a =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *b1 = n.cross(a).normalized();
  *b2 = n.cross(*b1);
}

}  // namespace boresight::detail
