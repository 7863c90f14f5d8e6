#include "core/calibration/solver_residuals.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstddef>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "core/calibration/solver_problem.h"

namespace boresight::detail {
namespace {

// J^T J of a Ceres Jacobian with `columns` columns.
Eigen::MatrixXd Normal(const ceres::CRSMatrix& j) {
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(j.num_rows, j.num_cols);
  for (int r = 0; r < j.num_rows; ++r) {
    for (int k = j.rows[r]; k < j.rows[r + 1]; ++k) dense(r, j.cols[k]) = j.values[k];
  }
  return dense.transpose() * dense;
}

// A block of points on one plane gives Ceres the cost, gradient and Gauss-Newton matrix of a
// block per point with the same robust loss, outliers included (the solver relies on it to
// take the same steps).
TEST(RobustPointsCost, HasTheCostGradientAndGaussNewtonModelOfABlockPerPoint) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<SolverPoint> points(40);
  for (SolverPoint& p : points) {
    p.point_in_lidar_m = Eigen::Vector3d(20 * u(rng), 20 * u(rng), -30 + 5 * u(rng));
    p.local_from_body_rotation =
        Eigen::AngleAxisd(0.1 * u(rng), Eigen::Vector3d(u(rng), u(rng), 1).normalized())
            .toRotationMatrix();
    p.local_from_body_translation_m = Eigen::Vector3d(50 * u(rng), 50 * u(rng), 40);
    p.velocity_local_mps = Eigen::Vector3d(6 * u(rng), 6 * u(rng), 0.5 * u(rng));
    p.angular_rate_body_radps = Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 0.3 * u(rng));
  }
  double extrinsics[kP] = {0.02, -0.01, 0.03, 0.1, -0.05, 0.2, 0.003};
  // Each point moved along the plane's normal to a residual of -20..20 cm: on both sides of
  // Huber's 5 cm bend.
  const Eigen::Vector3d normal = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  double plane[4] = {normal.x(), normal.y(), normal.z(), 1.5};
  for (SolverPoint& p : points) {
    double r = 0.0;
    const double* params[2] = {extrinsics, plane};
    PointToPlaneCost(p).Evaluate(params, &r, nullptr);
    p.local_from_body_translation_m += (0.2 * u(rng) - r) * normal;
  }
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<const ceres::CostFunction*> members;
  for (const SolverPoint& p : points) {
    costs.push_back(std::make_unique<PointToPlaneCost>(p));
    members.push_back(costs.back().get());
  }
  ceres::HuberLoss loss(0.05);
  ceres::Problem::Options options;
  options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem per_point(options), grouped(options);
  for (const auto& cost : costs) per_point.AddResidualBlock(cost.get(), &loss, extrinsics, plane);
  RobustPointsCost block(members, &loss);
  grouped.AddResidualBlock(&block, nullptr, extrinsics, plane);

  int inliers = 0, outliers = 0;
  for (const SolverPoint& p : points) {
    double r = 0.0;
    const double* params[2] = {extrinsics, plane};
    PointToPlaneCost(p).Evaluate(params, &r, nullptr);
    (std::abs(r) <= 0.05 ? inliers : outliers)++;
  }
  ASSERT_GT(inliers, 2);
  ASSERT_GT(outliers, 10);

  double cost_a = 0, cost_b = 0;
  std::vector<double> gradient_a, gradient_b;
  ceres::CRSMatrix jacobian_a, jacobian_b;
  per_point.Evaluate(ceres::Problem::EvaluateOptions(), &cost_a, nullptr, &gradient_a, &jacobian_a);
  grouped.Evaluate(ceres::Problem::EvaluateOptions(), &cost_b, nullptr, &gradient_b, &jacobian_b);
  EXPECT_NEAR(cost_b, cost_a, 1e-12 * cost_a);
  ASSERT_EQ(gradient_b.size(), gradient_a.size());
  for (std::size_t k = 0; k < gradient_a.size(); ++k) {
    EXPECT_NEAR(gradient_b[k], gradient_a[k], 1e-10 * (1.0 + std::abs(gradient_a[k]))) << k;
  }
  const Eigen::MatrixXd normal_a = Normal(jacobian_a), normal_b = Normal(jacobian_b);
  ASSERT_EQ(normal_b.rows(), normal_a.rows());
  EXPECT_LT((normal_b - normal_a).norm(), 1e-10 * normal_a.norm());
  EXPECT_EQ(jacobian_b.num_rows, static_cast<int>(points.size()) + 1);  // + the rest of rho

  // Compressed, the block is K + 1 = 12 rows with the same cost, gradient and J^T J, with the
  // loss and without, also where Ceres holds the extrinsics constant.
  for (const ceres::LossFunction* block_loss : {static_cast<const ceres::LossFunction*>(&loss),
                                                static_cast<const ceres::LossFunction*>(nullptr)}) {
    for (const bool constant_extrinsics : {false, true}) {
      SCOPED_TRACE(std::string(block_loss != nullptr ? "Huber" : "no loss") +
                   (constant_extrinsics ? ", extrinsics constant" : ""));
      ceres::Problem reference(options), compressed(options);
      for (const auto& cost : costs) {
        reference.AddResidualBlock(cost.get(), const_cast<ceres::LossFunction*>(block_loss),
                                   extrinsics, plane);
      }
      RobustPointsCost small(members, block_loss, true);
      ASSERT_TRUE(small.compressed());
      EXPECT_EQ(small.num_residuals(), kP + 4 + 1);
      compressed.AddResidualBlock(&small, nullptr, extrinsics, plane);
      if (constant_extrinsics) {
        reference.SetParameterBlockConstant(extrinsics);
        compressed.SetParameterBlockConstant(extrinsics);
      }
      double cost_r = 0, cost_c = 0, cost_c_only = 0;
      std::vector<double> gradient_r, gradient_c;
      ceres::CRSMatrix jacobian_r, jacobian_c;
      reference.Evaluate(ceres::Problem::EvaluateOptions(), &cost_r, nullptr, &gradient_r,
                         &jacobian_r);
      compressed.Evaluate(ceres::Problem::EvaluateOptions(), &cost_c, nullptr, &gradient_c,
                          &jacobian_c);
      compressed.Evaluate(ceres::Problem::EvaluateOptions(), &cost_c_only, nullptr, nullptr,
                          nullptr);  // the residuals alone: zeros but the last
      EXPECT_NEAR(cost_c, cost_r, 1e-12 * cost_r);
      EXPECT_NEAR(cost_c_only, cost_r, 1e-12 * cost_r);
      ASSERT_EQ(gradient_c.size(), gradient_r.size());
      for (std::size_t k = 0; k < gradient_r.size(); ++k) {
        EXPECT_NEAR(gradient_c[k], gradient_r[k], 1e-10 * (1.0 + std::abs(gradient_r[k]))) << k;
      }
      const Eigen::MatrixXd normal_r = Normal(jacobian_r), normal_c = Normal(jacobian_c);
      ASSERT_EQ(normal_c.rows(), normal_r.rows());
      EXPECT_LT((normal_c - normal_r).norm(), 1e-10 * normal_r.norm());
      EXPECT_EQ(jacobian_c.num_rows, kP + 4 + 1);
    }
  }
  // A block no taller than its parameters is left as it is.
  const std::vector<const ceres::CostFunction*> few(members.begin(), members.begin() + kP + 4);
  EXPECT_FALSE(RobustPointsCost(few, &loss, true).compressed());
  EXPECT_EQ(RobustPointsCost(few, &loss, true).num_residuals(), kP + 4 + 1);

  // Without a loss, the block is the points' rows as they are.
  RobustPointsCost plain(members, nullptr);
  EXPECT_EQ(plain.num_residuals(), static_cast<int>(points.size()));
  std::vector<double> r(points.size());
  const double* params[2] = {extrinsics, plane};
  ASSERT_TRUE(plain.Evaluate(params, r.data(), nullptr));
  for (std::size_t i = 0; i < points.size(); ++i) {
    double expected = 0.0;
    costs[i]->Evaluate(params, &expected, nullptr);
    EXPECT_EQ(r[i], expected) << i;
  }
}

// A prepared block (ParallelPointsEvaluation) hands Ceres what it computed at the values its
// parameter blocks held, and computes anew at any other values: the same bits either way.
TEST(RobustPointsCost, PreparedResultIsUsedOnlyAtTheValuesItWasComputedAt) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<const ceres::CostFunction*> members;
  for (int i = 0; i < 30; ++i) {
    SolverPoint p;
    p.point_in_lidar_m = Eigen::Vector3d(20 * u(rng), 20 * u(rng), -30 + 5 * u(rng));
    p.local_from_body_translation_m = Eigen::Vector3d(50 * u(rng), 50 * u(rng), 40 + u(rng));
    p.velocity_local_mps = Eigen::Vector3d(6 * u(rng), 6 * u(rng), 0.0);
    costs.push_back(std::make_unique<PointToPlaneCost>(p));
    members.push_back(costs.back().get());
  }
  ceres::HuberLoss loss(0.05);
  double extrinsics[kP] = {0.02, -0.01, 0.03, 0.1, -0.05, 0.2, 0.003};
  double plane[4] = {0.0, 0.0, 1.0, 10.0};
  RobustPointsCost fresh(members, &loss), prepared(members, &loss);
  prepared.SetParameterBlocks({extrinsics, plane});
  auto evaluate = [&](const RobustPointsCost& block, std::vector<double>* r,
                      std::vector<double>* j_e, std::vector<double>* j_p) {
    const int rows = block.num_residuals();
    r->assign(rows, 0.0);
    j_e->assign(rows * kP, 0.0);
    j_p->assign(rows * 4, 0.0);
    double* jacobians[2] = {j_e->data(), j_p->data()};
    const double* params[2] = {extrinsics, plane};
    ASSERT_TRUE(block.Evaluate(params, r->data(), jacobians));
  };
  std::vector<double> r_a, e_a, p_a, r_b, e_b, p_b;
  prepared.Prepare(true);
  evaluate(fresh, &r_a, &e_a, &p_a);
  evaluate(prepared, &r_b, &e_b, &p_b);
  EXPECT_EQ(r_a, r_b);
  EXPECT_EQ(e_a, e_b);
  EXPECT_EQ(p_a, p_b);
  // The parameters moved after Prepare: not the stale result.
  const std::vector<double> stale = r_b;
  plane[3] += 0.01;
  evaluate(fresh, &r_a, &e_a, &p_a);
  evaluate(prepared, &r_b, &e_b, &p_b);
  EXPECT_EQ(r_a, r_b);
  EXPECT_EQ(p_a, p_b);
  EXPECT_NE(r_b, stale);
  // Prepared without the Jacobians, asked for them: computed.
  prepared.Prepare(false);
  evaluate(prepared, &r_b, &e_b, &p_b);
  EXPECT_EQ(e_a, e_b);

  // Compressed, the same: the prepared rows are those computed on the spot.
  RobustPointsCost fresh_small(members, &loss, true), prepared_small(members, &loss, true);
  ASSERT_TRUE(prepared_small.compressed());
  prepared_small.SetParameterBlocks({extrinsics, plane});
  prepared_small.Prepare(true);
  ASSERT_LT(prepared_small.num_residuals(), fresh.num_residuals());
  evaluate(fresh_small, &r_a, &e_a, &p_a);
  evaluate(prepared_small, &r_b, &e_b, &p_b);
  EXPECT_EQ(r_a, r_b);
  EXPECT_EQ(e_a, e_b);
  EXPECT_EQ(p_a, p_b);
}

// The points' residual blocks are cut from OrderByKeys' order (plane, knot interval): it must
// be the order a stable sort by that pair gives, ties (the same block) in the points' order.
TEST(OrderByKeys, IsTheStableSortByMajorThenMinorKey) {
  std::mt19937 rng(7);
  for (const auto& [n, major_count, minor_count] : {std::array<int, 3>{0, 1, 1},
                                                    {1, 1, 1},
                                                    {5000, 1, 1},
                                                    {5000, 37, 1},
                                                    {5000, 1, 53},
                                                    {20000, 300, 90},
                                                    {3, 1000, 1000}}) {
    std::uniform_int_distribution<int> major_key(0, major_count - 1), minor_key(0, minor_count - 1);
    std::vector<int> major(static_cast<std::size_t>(n)), minor(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      major[static_cast<std::size_t>(i)] = major_key(rng);
      minor[static_cast<std::size_t>(i)] = minor_key(rng);
    }
    std::vector<std::size_t> expected(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < expected.size(); ++i) expected[i] = i;
    std::stable_sort(expected.begin(), expected.end(), [&](std::size_t a, std::size_t b) {
      return std::make_pair(major[a], minor[a]) < std::make_pair(major[b], minor[b]);
    });
    EXPECT_EQ(OrderByKeys(major, major_count, minor, minor_count), expected)
        << n << " points, " << major_count << " x " << minor_count << " keys";
  }
}

}  // namespace
}  // namespace boresight::detail
