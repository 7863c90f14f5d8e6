#include "core/calibration/extrinsics_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <set>

#include "core/util/error.h"
#include "tests/core/calibration/solver_inputs.h"
#include "tests/core/calibration/synthetic_flight.h"

namespace boresight {
namespace {

// The quartiles of |residual| are the sorted values' (interpolated between neighbours),
// whatever the count, with ties and signs; the rms is over the signed values.
TEST(ResidualStatisticsTest, QuartilesAreThoseOfTheSortedMagnitudes) {
  std::mt19937 rng(17);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (const std::size_t n : {1u, 2u, 3u, 4u, 5u, 8u, 10u, 1001u, 4096u}) {
    std::vector<double> r(n);
    for (double& v : r) v = noise(rng);
    if (n > 4) r[1] = -r[0];  // a tie in magnitude
    std::vector<double> sorted(n);
    double sum2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      sorted[i] = std::abs(r[i]);
      sum2 += r[i] * r[i];
    }
    std::sort(sorted.begin(), sorted.end());
    auto q = [&](double f) {
      const double pos = f * (n - 1);
      const std::size_t k = static_cast<std::size_t>(pos);
      const double frac = pos - k;
      return k + 1 < n ? sorted[k] * (1 - frac) + sorted[k + 1] * frac : sorted[k];
    };
    const ResidualStatistics s = ResidualStatistics::Of(r);
    SCOPED_TRACE(n);
    EXPECT_EQ(s.count, n);
    EXPECT_DOUBLE_EQ(s.rms_m, std::sqrt(sum2 / n));
    EXPECT_EQ(s.q0_m, sorted.front());
    EXPECT_EQ(s.q1_m, q(0.25));
    EXPECT_EQ(s.median_m, q(0.5));
    EXPECT_EQ(s.q3_m, q(0.75));
    EXPECT_EQ(s.q4_m, sorted.back());
  }
  EXPECT_EQ(ResidualStatistics::Of({}).count, 0u);
}

using testing::InputFor;
using testing::Perturbed;
using testing::RichSpec;
using testing::SolverInputs;

TEST(ExtrinsicsSolver, RecoversTruthWithHonestSigmaOnSeveralSeeds) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto spec = RichSpec(seed);
    auto [points, planes] = InputFor(spec, 40);
    ASSERT_GT(points.size(), 5000u);
    SolverOptions options;
    const SolverResult result =
        SolveExtrinsics(points, planes, Perturbed(spec.truth, 2.0, 0.15), options);
    ASSERT_TRUE(result.usable) << result.BriefReport();
    const auto sigma = result.Sigma();
    for (int i = 0; i < 6; ++i) {
      const double error = std::abs(result.estimate[i] - spec.truth[i]);
      if (result.observability.parameters[i].determined) {
        EXPECT_LT(error, i < 3 ? 0.005 : 0.01) << Extrinsics::ParameterName(i) << " seed " << seed;
      } else {
        EXPECT_GE(i, 3) << "angles must be determined by this flight";
      }
      EXPECT_LE(error, 3.0 * sigma[i]) << Extrinsics::ParameterName(i) << " seed " << seed << "\n"
                                       << result.BriefReport();
      EXPECT_GT(sigma[i], 0.0);
    }
    if (seed == 1) std::cout << result.BriefReport() << result.observability.Summary();
    EXPECT_LT(result.sigma0_m, 0.012);
    EXPECT_GT(result.sigma0_m, 0.008);
    EXPECT_FALSE(result.iterations.empty());
    EXPECT_LT(result.residuals_after.rms_m, result.residuals_before.rms_m);
  }
}

// 3 % of the points moved 0.2-1 m along their ray (another surface behind the plane, as in a
// wrong association or at an edge): the repeated solve drops them.
TEST(ExtrinsicsSolver, RejectsWronglyAssociatedPoints) {
  const auto spec = RichSpec(1);
  auto [points, planes] = InputFor(spec, 40);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  // Moved points far from their plane (with the true extrinsics) must go; those that a grazing
  // ray left near it may stay.
  const Rigid3d truth = spec.truth.ToBodyFromLidar();
  std::size_t corrupted = 0, far = 0;
  for (SolverPoint& p : points) {
    if (u(rng) < 0.03) {
      p.point_in_lidar_m *= 1.0 + (0.2 + 0.8 * u(rng)) / p.point_in_lidar_m.norm();
      ++corrupted;
      const auto& s = spec.surfaces[p.group];
      const Eigen::Vector4d plane(s.Normal().x(), s.Normal().y(), s.Normal().z(), s.Offset());
      if (std::abs(PointToPlaneDistance(p, truth, plane, 0.0)) > 0.15) ++far;
    }
  }
  ASSERT_GT(far, 100u);
  SolverOptions options;
  const Extrinsics start = Perturbed(spec.truth, 2.0, 0.15);
  const SolverResult clean = SolveExtrinsics(points, planes, start, options);
  ASSERT_TRUE(clean.usable) << clean.BriefReport();
  // Almost every corrupted point is far from its (wrong) plane: all of them go, few others.
  EXPECT_GE(clean.outliers_rejected, far);
  EXPECT_LE(clean.outliers_rejected, corrupted + points.size() / 100);
  EXPECT_EQ(clean.point_count, points.size() - clean.outliers_rejected);
  EXPECT_GT(clean.outlier_limit_m, 0.0);
  options.outlier_rejection_sigma = 0.0;
  const SolverResult kept = SolveExtrinsics(points, planes, start, options);
  EXPECT_EQ(kept.outliers_rejected, 0u);
  const auto sigma = clean.Sigma();
  double error_clean = 0, error_kept = 0;
  for (int i = 0; i < 6; ++i) {
    const double scale = i < 3 ? 0.005 : 0.01;  // deg, m
    const double e = std::abs(clean.estimate[i] - spec.truth[i]);
    if (clean.observability.parameters[i].determined) {
      EXPECT_LT(e, scale) << Extrinsics::ParameterName(i);
    }
    EXPECT_LE(e, 3.0 * sigma[i]) << Extrinsics::ParameterName(i) << "\n" << clean.BriefReport();
    if (!clean.observability.parameters[i].determined) continue;
    error_clean = std::max(error_clean, e / scale);
    error_kept = std::max(error_kept, std::abs(kept.estimate[i] - spec.truth[i]) / scale);
  }
  EXPECT_LT(clean.sigma0_m, 0.5 * kept.sigma0_m);  // the residual scale is the clean one
  EXPECT_LT(clean.sigma0_m, 0.012);
  std::cout << "worst error / tolerance: with rejection " << error_clean << ", without "
            << error_kept << "; sigma0 " << clean.sigma0_m << " vs " << kept.sigma0_m << " m\n";
  // Iterations of both solves are reported, numbered on.
  ASSERT_GT(clean.iterations.size(), 1u);
  for (std::size_t k = 1; k < clean.iterations.size(); ++k)
    EXPECT_GT(clean.iterations[k].iteration, clean.iterations[k - 1].iteration);
}

// The INS attitude error's share that stays in the angles, by hand: 1 / lines when it is
// independent per line; the variance of a Gauss-Markov mean, (2 r)(1 - r (1 - e^(-1/r))) with
// r = tau / T, when it wanders slowly.
// The lines of `points` and InsAttitudeErrorShare over their time span.
std::size_t LineCount(const std::vector<SolverPoint>& points) {
  std::set<int> lines;
  for (const SolverPoint& p : points) lines.insert(p.line_id);
  return lines.size();
}
double ShareOf(const std::vector<SolverPoint>& points, double tau_s) {
  double first = 1e300, last = -1e300;
  for (const SolverPoint& p : points) {
    first = std::min(first, p.time_s);
    last = std::max(last, p.time_s);
  }
  return InsAttitudeErrorShare(LineCount(points), last - first, tau_s);
}

TEST(ExtrinsicsSolver, InsAttitudeErrorShareByHand) {
  EXPECT_DOUBLE_EQ(InsAttitudeErrorShare(7, 250.0, 0.0), 1.0 / 7);
  EXPECT_NEAR(InsAttitudeErrorShare(7, 250.0, 60.0), 0.366586, 1e-6);  // 4 min, tau 1 min
  EXPECT_NEAR(InsAttitudeErrorShare(2, 10.0, 60.0), 0.946684, 1e-6);   // short: barely averages
  EXPECT_DOUBLE_EQ(InsAttitudeErrorShare(7, 1e6, 60.0), 1.0 / 7);      // long: per line rules
  EXPECT_DOUBLE_EQ(InsAttitudeErrorShare(0, 0.0, 60.0), 1.0);
}

// With the trajectory correction on and no attitude correction, the angles' variance grows by
// ins_sigma^2 times the slow error's share (the solve itself is unchanged).
TEST(ExtrinsicsSolver, SlowInsAttitudeErrorWidensTheAngles) {
  const auto spec = RichSpec(2);
  auto [points, planes] = InputFor(spec, 40);
  SolverOptions options;
  options.trajectory_correction = true;
  options.attitude_correction = false;
  options.trajectory_sigma_m = 1e-6;  // the knots held: only the attitude term differs
  options.ins_sigma_roll_pitch_deg = options.ins_sigma_heading_deg = 0.0;
  const Extrinsics start = Perturbed(spec.truth, 0.5, 0.05);
  const SolverResult base = SolveExtrinsics(points, planes, start, options);
  options.ins_sigma_roll_pitch_deg = 0.004;
  options.ins_sigma_heading_deg = 0.008;
  const SolverResult with = SolveExtrinsics(points, planes, start, options);
  ASSERT_TRUE(base.usable && with.usable) << with.BriefReport();
  const double share = ShareOf(points, options.trajectory_correlation_time_s);
  EXPECT_GT(share, 1.0 / static_cast<double>(LineCount(points)));
  const double ins[3] = {0.004, 0.004, 0.008};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(with.covariance(k, k), base.covariance(k, k) + ins[k] * ins[k] * share,
                1e-9 * with.covariance(k, k))
        << k;
  }
  for (int k = 3; k < 6; ++k) EXPECT_DOUBLE_EQ(with.covariance(k, k), base.covariance(k, k)) << k;
}

// The attitude correction (roll and pitch, body frame): those angles' variance grows, but by
// no more than the share of the Gauss-Markov wander that the flight's mean keeps
// (InsAttitudeErrorShare, which takes the wander as inseparable from the boresight). The
// reported variance is the largest of three estimates (formal, cluster-robust, jackknife), so
// the growth of the formal one shows only in part. The yaw, whose heading is not corrected,
// takes the share itself. A slow attitude wander put into the poses is then within 3 sigma.
TEST(ExtrinsicsSolver, AttitudeCorrectionCarriesTheInsAttitudeWander) {
  const auto spec = RichSpec(2);
  auto [points, planes] = InputFor(spec, 40);
  SolverOptions options;
  options.trajectory_correction = true;
  options.trajectory_sigma_m = 1e-6;  // the position knots held: only the attitude differs
  options.attitude_correction = false;
  options.ins_sigma_roll_pitch_deg = options.ins_sigma_heading_deg = 0.0;
  const Extrinsics start = Perturbed(spec.truth, 0.5, 0.05);
  const SolverResult base = SolveExtrinsics(points, planes, start, options);
  options.attitude_correction = true;
  options.ins_sigma_roll_pitch_deg = 0.004;
  options.ins_sigma_heading_deg = 0.008;
  const SolverResult with = SolveExtrinsics(points, planes, start, options);
  ASSERT_TRUE(base.usable && with.usable) << with.BriefReport();
  ASSERT_EQ(with.trajectory.knot_attitude_deg.size(), with.trajectory.knot_times_s.size());
  const double share = ShareOf(points, options.trajectory_correlation_time_s);
  EXPECT_NEAR(with.covariance(2, 2) - base.covariance(2, 2), 0.008 * 0.008 * share,
              0.2 * 0.008 * 0.008 * share);
  for (const Eigen::Vector3d& a : with.trajectory.knot_attitude_deg) EXPECT_EQ(a.z(), 0.0);
  for (int k = 0; k < 2; ++k) {
    const double growth = with.covariance(k, k) - base.covariance(k, k);
    EXPECT_GT(growth, 0.0) << k;
    EXPECT_LT(growth, 1.5 * 0.004 * 0.004 * share) << k;
  }

  // A slow attitude wander (seeded Gauss-Markov, the prior's sigmas and correlation time) in
  // the poses: the estimate stays within 3 sigma of the truth.
  std::mt19937 rng(31);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<std::size_t> order(points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return points[a].time_s < points[b].time_s; });
  const double sigma_rad[3] = {DegToRad(0.004), DegToRad(0.004), DegToRad(0.008)};
  Eigen::Vector3d wander(sigma_rad[0] * unit(rng), sigma_rad[1] * unit(rng),
                         sigma_rad[2] * unit(rng));
  double t_prev = points[order.front()].time_s;
  for (std::size_t i : order) {
    const double phi = std::exp(-(points[i].time_s - t_prev) / 60.0);
    t_prev = points[i].time_s;
    for (int a = 0; a < 3; ++a)
      wander[a] = phi * wander[a] + std::sqrt(1.0 - phi * phi) * sigma_rad[a] * unit(rng);
    // The INS reports R_true R_err^T (an error of its roll, pitch and heading, body frame):
    // the points are posed with that error.
    const Eigen::Matrix3d error =
        (Eigen::AngleAxisd(wander.norm(), wander.normalized())).toRotationMatrix();
    points[i].local_from_body_rotation = points[i].local_from_body_rotation * error.transpose();
  }
  const SolverResult wandered = SolveExtrinsics(points, planes, start, options);
  ASSERT_TRUE(wandered.usable) << wandered.BriefReport();
  for (int k = 0; k < 6; ++k) {
    EXPECT_LT(std::abs(wandered.estimate[k] - spec.truth[k]), 3.0 * wandered.Sigma()[k]) << k;
  }
}

// The same input gives the same bits, with every correction on (the knots' memory is
// allocated anew each time: Ceres orders parameter blocks by address).
TEST(ExtrinsicsSolver, TwoSolvesWithTheCorrectionsGiveTheSameBits) {
  const auto spec = RichSpec(2);
  auto [points, planes] = InputFor(spec, 40);
  SolverOptions options;
  options.trajectory_correction = options.attitude_correction = true;
  const Extrinsics start = Perturbed(spec.truth, 0.5, 0.05);
  const SolverResult a = SolveExtrinsics(points, planes, start, options);
  const SolverResult b = SolveExtrinsics(points, planes, start, options);
  ASSERT_TRUE(a.usable) << a.BriefReport();
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(a.estimate[i], b.estimate[i]) << i;
    EXPECT_EQ(a.Sigma()[i], b.Sigma()[i]) << i;
  }
  EXPECT_EQ(a.time_offset_s, b.time_offset_s);
}

// The points' residuals are evaluated on several threads (ParallelPointsEvaluation) and the
// covariance's jackknife likewise: the same bits on 1, 2 and 3 threads, every correction on.
TEST(ExtrinsicsSolver, SameBitsOnAnyThreadCount) {
  const auto spec = RichSpec(3);
  auto [points, planes] = InputFor(spec, 40);
  SolverOptions options;
  options.trajectory_correction = options.attitude_correction = true;
  options.attitude_correction_heading = true;
  options.jackknife_min_blocks = 2;
  const Extrinsics start = Perturbed(spec.truth, 0.5, 0.05);
  options.num_threads = 1;
  const SolverResult one = SolveExtrinsics(points, planes, start, options);
  ASSERT_TRUE(one.usable) << one.BriefReport();
  for (const int threads : {2, 3}) {
    options.num_threads = threads;
    const SolverResult other = SolveExtrinsics(points, planes, start, options);
    for (int i = 0; i < 6; ++i)
      EXPECT_EQ(other.estimate[i], one.estimate[i]) << threads << " " << i;
    EXPECT_EQ(other.time_offset_s, one.time_offset_s) << threads;
    EXPECT_EQ(other.covariance, one.covariance) << threads;
    EXPECT_EQ(other.final_cost, one.final_cost) << threads;
    EXPECT_EQ(other.iterations.size(), one.iterations.size()) << threads;
    ASSERT_EQ(other.planes.size(), one.planes.size());
    for (std::size_t g = 0; g < one.planes.size(); ++g) EXPECT_EQ(other.planes[g], one.planes[g]);
  }
}

// An axis whose INS sigma is 0 is exact: held at 0, while the others are still corrected.
TEST(ExtrinsicsSolver, AttitudeCorrectionHoldsAnExactAxis) {
  const auto spec = RichSpec(2);
  auto [points, planes] = InputFor(spec, 40);
  SolverOptions options;
  options.trajectory_correction = options.attitude_correction = true;
  options.attitude_correction_heading = true;
  options.ins_sigma_heading_deg = 0.0;
  const SolverResult result =
      SolveExtrinsics(points, planes, Perturbed(spec.truth, 0.5, 0.05), options);
  ASSERT_TRUE(result.usable) << result.BriefReport();
  ASSERT_FALSE(result.trajectory.knot_attitude_deg.empty());
  double largest_level = 0.0;
  for (const Eigen::Vector3d& a : result.trajectory.knot_attitude_deg) {
    EXPECT_EQ(a.z(), 0.0);
    largest_level = std::max({largest_level, std::abs(a.x()), std::abs(a.y())});
  }
  EXPECT_GT(largest_level, 0.0);
}

TEST(ExtrinsicsSolver, CleanDataLosesAlmostNoPoints) {
  const auto spec = RichSpec(2);
  auto [points, planes] = InputFor(spec, 40);
  const SolverResult result =
      SolveExtrinsics(points, planes, Perturbed(spec.truth, 1.0, 0.05), SolverOptions{});
  ASSERT_TRUE(result.usable) << result.BriefReport();
  EXPECT_LT(result.outliers_rejected, points.size() / 200);  // Gaussian noise: < 0.5 %
}

TEST(ExtrinsicsSolver, FixedParameterStaysAtItsValue) {
  const auto spec = RichSpec(4);
  auto [points, planes] = InputFor(spec, 60);
  SolverOptions options;
  options.fixed[5] = true;  // z
  Extrinsics initial = Perturbed(spec.truth, 1.0, 0.1);
  initial.z_m = spec.truth.z_m;
  const SolverResult result = SolveExtrinsics(points, planes, initial, options);
  ASSERT_TRUE(result.usable);
  EXPECT_DOUBLE_EQ(result.estimate.z_m, spec.truth.z_m);
  EXPECT_EQ(result.Sigma()[5], 0.0);
  EXPECT_NEAR(result.estimate.roll_deg, spec.truth.roll_deg, 0.01);
}

TEST(ExtrinsicsSolver, UndeterminedLeverArmIsReported) {
  // Ground only: a horizontal plane says nothing about the horizontal lever arm.
  auto spec = RichSpec(5);
  spec.surfaces.resize(1);
  auto [points, planes] = InputFor(spec, 40);
  SolverOptions options;
  const SolverResult result = SolveExtrinsics(points, planes, spec.truth, options);
  EXPECT_FALSE(result.observability.parameters[3].determined);
  EXPECT_FALSE(result.observability.parameters[4].determined);
  EXPECT_NE(result.observability.parameters[3].advice.find("lever arm x"), std::string::npos);
  EXPECT_NE(result.observability.Summary().find("not determined"), std::string::npos);
}

// trajectory_inflation by hand: the formal sigma with the knots marginalised over the formal
// sigma with them held. Yaw's information 16 times smaller once marginalised gives 4, and the
// note for it; a parameter below kTrajectoryLimitedInflation gets none; without the exact
// matrix every inflation is 1.
TEST(ExtrinsicsSolverObservability, TrajectoryInflationByHand) {
  ParameterMatrix exact = ParameterMatrix::Identity() * 1e8;
  exact(3, 4) = exact(4, 3) = 0.5e8;  // x and y correlated: inverse diagonal 4/3 * 1e-8
  ParameterMatrix marginal = exact;
  marginal(2, 2) = exact(2, 2) / 16.0;  // yaw alone loses information
  marginal(4, 4) = exact(4, 4) * 0.75;  // y less: inverse diagonal x 1.5e-8, y 2e-8
  const ParameterMatrix covariance = ParameterMatrix::Identity() * 1e-8;
  const std::array<bool, kSolverParameterCount> fixed{};
  const SolverOptions options;
  const ObservabilityReport with =
      AnalyzeObservability(marginal, covariance, fixed, options, &exact);
  EXPECT_NEAR(with.parameters[2].trajectory_inflation, 4.0, 1e-9);
  EXPECT_NEAR(with.parameters[3].trajectory_inflation, std::sqrt(1.5 / (4.0 / 3.0)), 1e-9);
  EXPECT_NEAR(with.parameters[4].trajectory_inflation, std::sqrt(2.0 / (4.0 / 3.0)), 1e-9);
  EXPECT_NEAR(with.parameters[0].trajectory_inflation, 1.0, 1e-12);
  EXPECT_NE(with.parameters[2].trajectory_note.find("yaw: its formal 1 sigma is 4 times"),
            std::string::npos)
      << with.parameters[2].trajectory_note;
  for (int i = 0; i < kSolverParameterCount; ++i) {
    if (i != 2) {
      EXPECT_TRUE(with.parameters[i].trajectory_note.empty()) << i;
    }
  }
  EXPECT_NE(with.Summary().find("trajectory.position_error_sigma_m"), std::string::npos);
  const ObservabilityReport without = AnalyzeObservability(marginal, covariance, fixed, options);
  for (int i = 0; i < kSolverParameterCount; ++i) {
    EXPECT_EQ(without.parameters[i].trajectory_inflation, 1.0) << i;
    EXPECT_TRUE(without.parameters[i].trajectory_note.empty()) << i;
  }
  EXPECT_EQ(without.Summary().find("trajectory.position_error_sigma_m"), std::string::npos);
}

// From the solver: with the trajectory correction's knots held by a tight prior the INS
// trajectory costs nothing (inflation 1); with a loose one (5 cm) the formal sigmas grow (a
// constant shift per line is a lever-arm signature), at least one to the note's threshold
// (21 times here); without the correction every inflation is exactly 1.
TEST(ExtrinsicsSolver, TrajectoryInflationFollowsTheCorrectionsFreedom) {
  const auto spec = RichSpec(2);
  auto [points, planes] = InputFor(spec, 40);
  SolverOptions options;
  const Extrinsics start = Perturbed(spec.truth, 0.5, 0.05);
  const SolverResult off = SolveExtrinsics(points, planes, start, options);
  options.trajectory_correction = true;
  options.attitude_correction = false;
  options.trajectory_sigma_m = 1e-6;
  const SolverResult held = SolveExtrinsics(points, planes, start, options);
  options.trajectory_sigma_m = 0.05;
  const SolverResult loose = SolveExtrinsics(points, planes, start, options);
  ASSERT_TRUE(off.usable && held.usable && loose.usable) << loose.BriefReport();
  double largest = 0.0;
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(off.observability.parameters[i].trajectory_inflation, 1.0) << i;
    EXPECT_NEAR(held.observability.parameters[i].trajectory_inflation, 1.0, 1e-3) << i;
    const double inflation = loose.observability.parameters[i].trajectory_inflation;
    EXPECT_GE(inflation, 1.0 - 1e-9) << i;
    largest = std::max(largest, inflation);
  }
  EXPECT_GT(largest, 2.0) << loose.BriefReport();
}

TEST(ExtrinsicsSolver, PriorPullsUndeterminedComponent) {
  auto spec = RichSpec(6);
  spec.surfaces.resize(1);
  auto [points, planes] = InputFor(spec, 40);
  SolverOptions options;
  options.lever_arm_prior[0] = {true, 0.33, 0.005};
  const SolverResult result = SolveExtrinsics(points, planes, spec.truth, options);
  EXPECT_NEAR(result.estimate.x_m, 0.33, 0.01);
  EXPECT_LT(result.Sigma()[0 + 3], 0.02);
}

TEST(ExtrinsicsSolver, CallbackCanStopTheSolve) {
  const auto spec = RichSpec(7);
  auto [points, planes] = InputFor(spec, 60);
  int calls = 0;
  const SolverResult result =
      SolveExtrinsics(points, planes, Perturbed(spec.truth, 3.0, 0.2), SolverOptions(),
                      [&](const SolverIteration&) { return ++calls < 2; });
  EXPECT_TRUE(result.cancelled);
  EXPECT_FALSE(result.usable);
  EXPECT_EQ(calls, 2);
}

// The stop on the calibration parameters' own steps: the same estimate as Ceres' criteria
// alone, in no more iterations; a huge tolerance stops after two successful steps.
TEST(ExtrinsicsSolver, StopsWhenTheCalibrationParametersStopMoving) {
  const auto spec = RichSpec(5);
  auto [points, planes] = InputFor(spec, 60);
  const Extrinsics initial = Perturbed(spec.truth, 1.0, 0.05);
  SolverOptions options;
  options.outlier_rejection_sigma = 0.0;  // one solve, so that its iterations are comparable
  const SolverResult with_stop = SolveExtrinsics(points, planes, initial, options);
  SolverOptions off = options;
  off.extrinsics_step_tolerance_deg = 0.0;
  off.extrinsics_step_tolerance_m = 0.0;
  off.extrinsics_step_tolerance_s = 0.0;
  const SolverResult without = SolveExtrinsics(points, planes, initial, off);
  ASSERT_TRUE(with_stop.usable) << with_stop.BriefReport();
  ASSERT_TRUE(without.usable) << without.BriefReport();
  EXPECT_TRUE(with_stop.converged);
  EXPECT_LE(with_stop.iterations.size(), without.iterations.size());
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(with_stop.estimate[i], without.estimate[i], 0.01 * without.Sigma()[i]) << i;
    EXPECT_NEAR(with_stop.Sigma()[i], without.Sigma()[i], 0.01 * without.Sigma()[i]) << i;
  }
  SolverOptions huge = options;
  huge.extrinsics_step_tolerance_deg = 10.0;
  huge.extrinsics_step_tolerance_m = 1.0;
  huge.extrinsics_step_tolerance_s = 1.0;
  const SolverResult early = SolveExtrinsics(points, planes, initial, huge);
  EXPECT_TRUE(early.converged);
  ASSERT_GE(early.iterations.size(), 3u);
  int successful = 0;
  for (std::size_t k = 1; k < early.iterations.size(); ++k)
    successful += early.iterations[k].step_successful ? 1 : 0;
  EXPECT_EQ(successful, 2);
  EXPECT_NE(early.message.find("the calibration parameters stopped moving"), std::string::npos)
      << early.message;
  off.extrinsics_step_tolerance_m = -1.0;
  EXPECT_THROW(SolveExtrinsics(points, planes, initial, off), Error);
}

TEST(ExtrinsicsSolver, BadInputThrows) {
  std::vector<SolverPoint> points(3);
  points[1].group = 5;
  std::vector<Eigen::Vector4d> planes = {Eigen::Vector4d(0, 0, 1, 0)};
  EXPECT_THROW(SolveExtrinsics(points, planes, Extrinsics(), SolverOptions()), Error);
  SolverOptions bad;
  bad.loss_scale_m = -1;
  EXPECT_THROW(bad.Check(), Error);
  EXPECT_THROW(RobustLossFromString("square"), Error);
  EXPECT_EQ(RobustLossFromString("Cauchy"), RobustLoss::kCauchy);
  EXPECT_STREQ(ToString(RobustLoss::kHuber), "huber");
}

}  // namespace
}  // namespace boresight

namespace boresight {
namespace {

// The points posed as a LiDAR clock `offset_s` late would pose them: each point's pose is the
// one `offset_s` before its true time (straight, level lines at constant speed, so the pose
// moves by -velocity * offset), and each point carries the body's velocity.
void PoseWithClockOffset(const testing::SyntheticFlightSpec& spec, double offset_s,
                         std::vector<SolverPoint>* points) {
  for (SolverPoint& p : *points) {
    const testing::LineSpec& line = spec.lines.at(static_cast<std::size_t>(p.line_id));
    const Eigen::Vector3d velocity =
        line.speed_mps * Eigen::Vector3d(std::sin(DegToRad(line.heading_deg)),
                                         std::cos(DegToRad(line.heading_deg)), 0);
    p.velocity_local_mps = velocity;
    p.local_from_body_translation_m -= velocity * offset_s;
  }
}

// Lines at two speeds: the time offset moves points by speed * offset, lever arm x by the
// same on every line, so the two separate.
TEST(ExtrinsicsSolverTimeOffset, RecoversALatencyFromLinesAtTwoSpeeds) {
  auto spec = RichSpec(1);
  spec.lines[2].speed_mps = 12.0;
  spec.lines[3].speed_mps = 12.0;
  auto [points, planes] = InputFor(spec, 40);
  const double latency_s = 0.006;
  PoseWithClockOffset(spec, latency_s, &points);
  SolverOptions options;
  const SolverResult result =
      SolveExtrinsics(points, planes, Perturbed(spec.truth, 1.0, 0.05), options);
  ASSERT_TRUE(result.usable) << result.BriefReport();
  ASSERT_TRUE(result.time_offset_estimated);
  const double sigma = result.Sigma()[kTimeOffsetIndex];
  EXPECT_NEAR(result.time_offset_s, latency_s, 3.0 * sigma) << result.BriefReport();
  EXPECT_NEAR(result.time_offset_s, latency_s, 0.0005) << result.BriefReport();
  EXPECT_TRUE(result.observability.parameters[kTimeOffsetIndex].determined);
  EXPECT_NEAR(result.estimate.x_m, spec.truth.x_m, 0.01) << result.BriefReport();
}

// Every line at one speed, nose first: the time offset and lever arm x move the points alike,
// so the pair is reported not determined instead of a confident number.
TEST(ExtrinsicsSolverTimeOffset, OneSpeedCannotSeparateItFromLeverArmX) {
  const auto spec = RichSpec(1);
  auto [points, planes] = InputFor(spec, 40);
  PoseWithClockOffset(spec, 0.006, &points);
  SolverOptions options;
  const SolverResult result =
      SolveExtrinsics(points, planes, Perturbed(spec.truth, 1.0, 0.05), options);
  ASSERT_TRUE(result.usable) << result.BriefReport();
  const ParameterVerdict& time = result.observability.parameters[kTimeOffsetIndex];
  const ParameterVerdict& x = result.observability.parameters[3];
  EXPECT_FALSE(time.determined) << result.BriefReport();
  EXPECT_FALSE(x.determined) << result.BriefReport();
  EXPECT_NE(time.advice.find("time offset"), std::string::npos);
  EXPECT_GT(std::abs(result.correlation(kTimeOffsetIndex, 3)), 0.9);
}

// Fixed, or without any motion in the points, the time offset stays where it started.
TEST(ExtrinsicsSolverTimeOffset, HeldWhenFixedOrWithoutMotion) {
  const auto spec = RichSpec(1);
  auto [points, planes] = InputFor(spec, 40);
  SolverOptions options;
  const SolverResult still = SolveExtrinsics(points, planes, spec.truth, options, nullptr, 0.002);
  EXPECT_FALSE(still.time_offset_estimated);
  EXPECT_EQ(still.time_offset_s, 0.002);
  PoseWithClockOffset(spec, 0.0, &points);
  options.fix_time_offset = true;
  const SolverResult fixed = SolveExtrinsics(points, planes, spec.truth, options, nullptr, 0.001);
  EXPECT_FALSE(fixed.time_offset_estimated);
  EXPECT_EQ(fixed.time_offset_s, 0.001);
}

// The written-out Jacobians against Ceres' automatic differentiation of the same residual:
// every term in play (time offset with velocity and angular rate, trajectory correction,
// points of their own weights).
TEST(ExtrinsicsSolver, AnalyticDerivativesGiveTheAutomaticSolve) {
  auto spec = RichSpec(2);
  spec.lines[2].speed_mps = 12.0;
  auto [points, planes] = InputFor(spec, 60);
  PoseWithClockOffset(spec, 0.004, &points);
  std::mt19937 rng(11);
  std::normal_distribution<double> rate(0.0, 0.2);
  for (SolverPoint& p : points) p.angular_rate_body_radps = {rate(rng), rate(rng), rate(rng)};
  // Points of their own weights (SolverPoint::weight), 0.25-1, in both derivatives.
  std::uniform_real_distribution<double> weight(0.25, 1.0);
  for (SolverPoint& p : points) p.weight = weight(rng);
  for (const int attitude : {0, 1, 2}) {
    SCOPED_TRACE(attitude == 0   ? "position correction only"
                 : attitude == 1 ? "with the attitude correction"
                                 : "with the attitude correction and the heading");
    SolverOptions options;
    options.trajectory_correction = true;
    options.attitude_correction = attitude > 0;
    options.attitude_correction_heading = attitude == 2;
    options.trajectory_knot_spacing_s = 30.0;
    const Extrinsics initial = Perturbed(spec.truth, 0.8, 0.04);
    const SolverResult analytic = SolveExtrinsics(points, planes, initial, options);
    options.analytic_derivatives = false;
    const SolverResult automatic = SolveExtrinsics(points, planes, initial, options);
    ASSERT_TRUE(analytic.usable) << analytic.BriefReport();
    ASSERT_TRUE(automatic.usable) << automatic.BriefReport();
    EXPECT_GT(analytic.trajectory.knot_offsets_m.size(), 2u);
    EXPECT_EQ(analytic.trajectory.knot_attitude_deg.size(),
              attitude > 0 ? analytic.trajectory.knot_offsets_m.size() : 0u);
    for (const Eigen::Vector3d& a : analytic.trajectory.knot_attitude_deg)
      EXPECT_EQ(a.z() != 0.0, attitude == 2);
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(analytic.estimate[i], automatic.estimate[i], 1e-9) << i;
      EXPECT_NEAR(analytic.Sigma()[i], automatic.Sigma()[i], 1e-9 * automatic.Sigma()[i] + 1e-12)
          << i;
    }
    EXPECT_NEAR(analytic.time_offset_s, automatic.time_offset_s, 1e-12);
    EXPECT_NEAR(analytic.final_cost, automatic.final_cost, 1e-9 * automatic.final_cost);
    EXPECT_EQ(analytic.point_count, automatic.point_count);
  }
}

// Points sharing a residual block (solver.points_per_residual_block), its rows as they are or
// compressed (solver.compress_residual_blocks), take the steps a block per point takes,
// outliers and the trajectory correction included: the same solve to rounding.
TEST(ExtrinsicsSolver, PointsInSharedBlocksGiveTheSolveOfABlockPerPoint) {
  const auto spec = RichSpec(1);
  auto [points, planes] = InputFor(spec, 40);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (SolverPoint& p : points) {
    if (u(rng) < 0.03) p.point_in_lidar_m *= 1.0 + 0.3 * u(rng) / p.point_in_lidar_m.norm();
  }
  for (const bool correction : {false, true}) {
    SCOPED_TRACE(correction ? "with the trajectory correction" : "without");
    SolverOptions options;
    options.trajectory_correction = correction;
    options.trajectory_knot_spacing_s = 30.0;
    const Extrinsics start = Perturbed(spec.truth, 1.0, 0.05);
    options.points_per_residual_block = 1;
    const SolverResult per_point = SolveExtrinsics(points, planes, start, options);
    ASSERT_TRUE(per_point.usable) << per_point.BriefReport();
    for (const auto& [block_points, compress] :
         {std::pair{64, false}, std::pair{64, true}, std::pair{256, true}}) {
      SCOPED_TRACE(std::to_string(block_points) + (compress ? " compressed" : " as they are"));
      options.points_per_residual_block = block_points;
      options.compress_residual_blocks = compress;
      const SolverResult shared = SolveExtrinsics(points, planes, start, options);
      ASSERT_TRUE(shared.usable) << shared.BriefReport();
      EXPECT_EQ(shared.iterations.size(), per_point.iterations.size());
      EXPECT_EQ(shared.outliers_rejected, per_point.outliers_rejected);
      for (int i = 0; i < 6; ++i) {
        EXPECT_NEAR(shared.estimate[i], per_point.estimate[i], 1e-9) << i;
        EXPECT_NEAR(shared.Sigma()[i], per_point.Sigma()[i], 1e-9 * per_point.Sigma()[i]) << i;
      }
      EXPECT_NEAR(shared.time_offset_s, per_point.time_offset_s, 1e-12);
      EXPECT_NEAR(shared.final_cost, per_point.final_cost, 1e-9 * per_point.final_cost);
    }
  }
  SolverOptions bad;
  bad.points_per_residual_block = 0;
  EXPECT_THROW(bad.Check(), Error);
}

TEST(ExtrinsicsSolverTimeOffset, BadOptionsAreRefusedWithTheirKey) {
  SolverOptions options;
  options.time_offset_prior.enabled = true;
  options.time_offset_prior.sigma_m = 0.0;
  EXPECT_THROW(options.Check(), Error);
  options = SolverOptions();
  options.trajectory_correlation_time_s = 0.0;
  try {
    options.Check();
    ADD_FAILURE() << "a correlation time of 0 was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory_correlation_time_s"), std::string::npos);
  }
  options = SolverOptions();
  options.time_offset_range_s = -1.0;
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace boresight
