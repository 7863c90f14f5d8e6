// The reported 1 sigma's jackknife estimates (solver_covariance.h) against errors shared by
// many points, on synthetic flights.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "core/calibration/extrinsics_solver.h"
#include "core/calibration/solver_covariance.h"
#include "tests/core/calibration/solver_inputs.h"
#include "tests/core/calibration/synthetic_flight.h"

namespace boresight {
namespace {

using testing::InputFor;
using testing::Perturbed;
using testing::RichSpec;
using testing::SolverInputs;

double RootMeanSquare(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

// An error common to the points of one plane in one line (an INS error while the plane was in
// view, a plane's drawing slightly off): neither the formal covariance nor the 2-s cluster
// sandwich sees it, the delete-one-(plane, line) jackknife does.
TEST(ExtrinsicsSolver, JackknifeSigmaCoversErrorsSharedByAPlaneInALine) {
  const auto spec = RichSpec(3);
  const SolverInputs clean = InputFor(spec, 60);
  std::vector<double> z_jackknife, z_without;
  for (unsigned draw = 1; draw <= 8; ++draw) {
    std::mt19937 rng(100 + draw);
    std::normal_distribution<double> offset(0.0, 0.01);  // m, per axis
    std::map<std::pair<int, int>, Eigen::Vector3d> shift;
    std::vector<SolverPoint> points = clean.points;
    for (SolverPoint& p : points) {
      auto it = shift.find({p.group, p.line_id});
      if (it == shift.end())
        it = shift
                 .emplace(std::make_pair(p.group, p.line_id),
                          Eigen::Vector3d(offset(rng), offset(rng), offset(rng)))
                 .first;
      p.local_from_body_translation_m += it->second;
    }
    SolverOptions options;
    options.ins_sigma_roll_pitch_deg = 0.0;  // only the data's own spread
    options.ins_sigma_heading_deg = 0.0;
    const Extrinsics start = Perturbed(spec.truth, 0.5, 0.05);
    const SolverResult with = SolveExtrinsics(points, clean.planes, start, options);
    options.jackknife = false;
    const SolverResult without = SolveExtrinsics(points, clean.planes, start, options);
    ASSERT_TRUE(with.usable && without.usable) << with.BriefReport();
    const auto sigma_with = with.Sigma(), sigma_without = without.Sigma();
    if (draw == 1) {
      // With fewer (plane, line) blocks than jackknife_min_blocks it is not used.
      options.jackknife = true;
      options.jackknife_min_blocks = 1000;
      const auto sigma_few = SolveExtrinsics(points, clean.planes, start, options).Sigma();
      for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(sigma_few[i], sigma_without[i]) << i;
    }
    for (int i = 0; i < 6; ++i) {
      if (!with.observability.parameters[i].determined) continue;
      // Both solves end at the same estimate; only the reported sigma differs.
      EXPECT_NEAR(with.estimate[i], without.estimate[i], 1e-9);
      const double error = with.estimate[i] - spec.truth[i];
      z_jackknife.push_back(error / sigma_with[i]);
      z_without.push_back(error / sigma_without[i]);
    }
  }
  ASSERT_GE(z_jackknife.size(), 30u);
  std::cout << "rms error/sigma over " << z_jackknife.size()
            << " parameter estimates: " << RootMeanSquare(z_jackknife) << " with the jackknife, "
            << RootMeanSquare(z_without) << " without\n";
  EXPECT_LT(RootMeanSquare(z_jackknife), 1.5);  // honest: errors of about one sigma
  EXPECT_GT(RootMeanSquare(z_jackknife), 0.4);  // and not absurdly cautious
  EXPECT_GT(RootMeanSquare(z_without), 1.5 * RootMeanSquare(z_jackknife));
}

// An error common to every point of one line (an INS position error while the line was flown):
// the delete-one-line jackknife (solver.jackknife_lines) leaves the whole line out. Its 1 sigma
// is never below the others', it is honest here, and it is not used below jackknife_min_lines.
// (Here the (plane, line) jackknife alone is nearly as honest; on `realistic`, whose INS
// wander acts on the turns' points, it was not: see the README's Status.)
TEST(ExtrinsicsSolver, LineJackknifeSigmaCoversErrorsSharedByEveryPlaneOfALine) {
  const auto spec = RichSpec(3);
  const SolverInputs clean = InputFor(spec, 60);
  std::set<int> lines;
  for (const SolverPoint& p : clean.points) lines.insert(p.line_id);
  ASSERT_EQ(lines.size(), 4u);  // below the default jackknife_min_lines: lowered here
  std::vector<double> z_lines, z_blocks;
  int larger = 0;  // sigmas the line jackknife made larger
  for (unsigned draw = 1; draw <= 12; ++draw) {
    std::mt19937 rng(200 + draw);
    std::normal_distribution<double> offset(0.0, 0.01);  // m, per axis
    std::map<int, Eigen::Vector3d> shift;
    for (int line : lines) shift[line] = Eigen::Vector3d(offset(rng), offset(rng), offset(rng));
    std::vector<SolverPoint> points = clean.points;
    for (SolverPoint& p : points) p.local_from_body_translation_m += shift[p.line_id];
    SolverOptions options;
    options.ins_sigma_roll_pitch_deg = 0.0;  // only the data's own spread
    options.ins_sigma_heading_deg = 0.0;
    options.jackknife_min_lines = 4;
    const Extrinsics start = Perturbed(spec.truth, 0.5, 0.05);
    ASSERT_TRUE(options.jackknife && options.jackknife_lines);  // the defaults
    const SolverResult with = SolveExtrinsics(points, clean.planes, start, options);
    options.jackknife_lines = false;
    const SolverResult blocks = SolveExtrinsics(points, clean.planes, start, options);
    ASSERT_TRUE(with.usable && blocks.usable) << with.BriefReport();
    const auto sigma_with = with.Sigma(), sigma_blocks = blocks.Sigma();
    if (draw == 1) {
      options.jackknife_lines = true;
      options.jackknife_min_lines = 5;  // more than the flight's lines: not used
      const auto sigma_few = SolveExtrinsics(points, clean.planes, start, options).Sigma();
      for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(sigma_few[i], sigma_blocks[i]) << i;
    }
    for (int i = 0; i < 6; ++i) {
      EXPECT_GE(sigma_with[i], sigma_blocks[i]) << i;  // the largest of the estimates
      if (sigma_with[i] > sigma_blocks[i]) ++larger;
      if (!with.observability.parameters[i].determined) continue;
      EXPECT_NEAR(with.estimate[i], blocks.estimate[i], 1e-9);  // only the sigma differs
      const double error = with.estimate[i] - spec.truth[i];
      z_lines.push_back(error / sigma_with[i]);
      z_blocks.push_back(error / sigma_blocks[i]);
    }
  }
  ASSERT_GE(z_lines.size(), 30u);
  std::cout << "rms error/sigma over " << z_lines.size()
            << " parameter estimates: " << RootMeanSquare(z_lines) << " with the line jackknife, "
            << RootMeanSquare(z_blocks) << " with the (plane, line) one alone; " << larger
            << " sigmas larger\n";
  EXPECT_LT(RootMeanSquare(z_lines), 1.5);  // honest: errors of about one sigma
  EXPECT_GT(RootMeanSquare(z_lines), 0.4);  // and not absurdly cautious
  EXPECT_GE(larger, 12);                    // and it is the largest estimate for some parameters
}

}  // namespace
}  // namespace boresight

namespace boresight::detail {
namespace {

// The left-out sets' steps from one inverse and a low-rank update give the covariance of a
// solve per set, to rounding: 7 parameters and 100 knots (3 each), 8 planes seen in 8 lines,
// each line touching 4 of the knots, so that a block's rank (6 + its 19 parameters) and a
// line's (6 per plane + the same 19) are below a third of the 307 and the low-rank path is
// taken for both.
TEST(CovarianceAccumulator, LowRankJackknifeGivesTheSolvePerBlock) {
  constexpr int kKnots = 100, kGroups = 8, kLines = 8, kPointsPerBlock = 60;
  const int n = 7 + 3 * kKnots;
  std::mt19937 rng(17);
  std::normal_distribution<double> unit(0.0, 1.0);
  CovarianceSettings direct;
  direct.threads = 1;
  direct.low_rank_jackknife = false;
  CovarianceSettings low_rank = direct;
  low_rank.low_rank_jackknife = true;
  CovarianceAccumulator a(n, kGroups, direct), b(n, kGroups, low_rank);
  SparseRow row;
  for (int g = 0; g < kGroups; ++g) {
    for (int line = 0; line < kLines; ++line) {
      for (int p = 0; p < kPointsPerBlock; ++p) {
        row.Clear();
        for (int i = 0; i < 7; ++i) row.Push(i, unit(rng));
        const int knot = 5 * line + p % 4;  // the line's span: knots 5 line .. 5 line + 3
        for (int c = 0; c < 3; ++c) row.Push(7 + 3 * knot + c, unit(rng));
        const Eigen::Vector3d jp(unit(rng), unit(rng), 1.0);
        const double r = 0.01 * unit(rng);
        const double time_s = 10.0 * line + 0.1 * p;
        a.AddPoint(row, jp, r, 1.0, g, line, time_s);
        b.AddPoint(row, jp, r, 1.0, g, line, time_s);
      }
    }
  }
  for (int k = 7; k < n; ++k) {  // the knots' prior
    a.AddInformation(k, k, 4.0);
    b.AddInformation(k, k, 4.0);
  }
  const std::vector<bool> fixed(static_cast<std::size_t>(n), false);
  const double dof = kGroups * kLines * kPointsPerBlock - n - 3.0 * kGroups;
  const CovarianceAccumulator::Result ra = a.Finish(fixed, dof), rb = b.Finish(fixed, dof);
  const double scale = ra.covariance.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);
  EXPECT_LT((ra.covariance - rb.covariance).cwiseAbs().maxCoeff(), 1e-9 * scale);
  const double jackknife_scale = ra.jackknife_variance.cwiseAbs().maxCoeff();
  ASSERT_GT(jackknife_scale, 0.0);
  EXPECT_LT((ra.jackknife_variance - rb.jackknife_variance).cwiseAbs().maxCoeff(),
            1e-9 * jackknife_scale);
  EXPECT_FALSE(ra.jackknife_variance == rb.jackknife_variance);  // the low-rank path did run
  const double line_scale = ra.line_jackknife_variance.cwiseAbs().maxCoeff();
  ASSERT_GT(line_scale, 0.0);
  EXPECT_LT((ra.line_jackknife_variance - rb.line_jackknife_variance).cwiseAbs().maxCoeff(),
            1e-9 * line_scale);
  EXPECT_FALSE(ra.line_jackknife_variance == rb.line_jackknife_variance);
}

// AddPoints gives the bits of AddPoint one point after the other on any thread count and in
// any batch size, with the points of a block spread over the batches and the blocks
// interleaved (each block's sums are its own, in its points' order; Finish adds the blocks in
// their order).
TEST(CovarianceAccumulator, AddPointsGivesTheBitsOfAddPointOnAnyThreadCount) {
  constexpr int kKnots = 30, kGroups = 5, kLines = 6, kPoints = 3000;
  const int n = 7 + 3 * kKnots;
  std::mt19937 rng(23);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> group_of(0, kGroups - 1), line_of(0, kLines - 1);
  std::vector<CovarianceAccumulator::PointTerms> points(kPoints);
  for (int i = 0; i < kPoints; ++i) {
    CovarianceAccumulator::PointTerms& t = points[static_cast<std::size_t>(i)];
    // Runs of a few points from the same block, the blocks revisited.
    if (i % 7 == 0 || i == 0) {
      t.group = group_of(rng);
      t.line = line_of(rng);
    } else {
      t.group = points[static_cast<std::size_t>(i - 1)].group;
      t.line = points[static_cast<std::size_t>(i - 1)].line;
    }
    for (int k = 0; k < 7; ++k) t.global.Push(k, unit(rng));
    const int knot = 4 * t.line + i % 3;
    for (int c = 0; c < 6; ++c) t.global.Push(7 + 3 * knot + c, unit(rng));
    t.plane = Eigen::Vector3d(unit(rng), unit(rng), 1.0);
    t.r = 0.01 * unit(rng);
    t.w = 0.5 + 0.5 * std::abs(unit(rng));
    t.time_s = 10.0 * t.line + 0.01 * i;
    t.point_weight = 1.0 + 0.1 * std::abs(unit(rng));
  }
  CovarianceSettings settings;
  settings.threads = 1;
  settings.jackknife_min_blocks = 5;
  settings.jackknife_min_lines = 3;
  const std::vector<bool> fixed(static_cast<std::size_t>(n), false);
  const double dof = kPoints - n - 3.0 * kGroups;
  auto finish = [&](CovarianceAccumulator& a) {
    for (int k = 7; k < n; ++k) a.AddInformation(k, k, 4.0);  // the knots' prior
    return a.Finish(fixed, dof);
  };
  CovarianceAccumulator one_by_one(n, kGroups, settings);
  for (const auto& t : points) {
    one_by_one.AddPoint(t.global, t.plane, t.r, t.w, t.group, t.line, t.time_s, t.point_weight);
  }
  const CovarianceAccumulator::Result expected = finish(one_by_one);
  ASSERT_TRUE(expected.covariance.allFinite());
  ASSERT_GT(expected.jackknife_variance.cwiseAbs().maxCoeff(), 0.0);
  ASSERT_GT(expected.line_jackknife_variance.cwiseAbs().maxCoeff(), 0.0);
  for (const int threads : {1, 2, 3}) {
    for (const std::size_t batch : {std::size_t{1}, std::size_t{37}, std::size_t{kPoints}}) {
      SCOPED_TRACE(std::to_string(threads) + " threads, batches of " + std::to_string(batch));
      CovarianceAccumulator a(n, kGroups, settings);
      for (std::size_t begin = 0; begin < points.size(); begin += batch) {
        const std::size_t end = std::min(points.size(), begin + batch);
        const std::vector<CovarianceAccumulator::PointTerms> part(points.begin() + begin,
                                                                  points.begin() + end);
        a.AddPoints(part, part.size(), threads);
      }
      const CovarianceAccumulator::Result got = finish(a);
      EXPECT_EQ(got.sigma0_m, expected.sigma0_m);
      EXPECT_TRUE(got.covariance == expected.covariance);
      EXPECT_TRUE(got.sandwich_variance == expected.sandwich_variance);
      EXPECT_TRUE(got.jackknife_variance == expected.jackknife_variance);
      EXPECT_TRUE(got.line_jackknife_variance == expected.line_jackknife_variance);
    }
  }
}

}  // namespace
}  // namespace boresight::detail

namespace boresight::detail {
namespace {

// A normal matrix like a solve's: 7 leading parameters (the extrinsics and the time offset)
// and 60 knots with a chain prior, from random rows; `lead_without_information` leaves one
// leading parameter out of every row (a parameter the flight does not see).
Eigen::MatrixXd RandomNormal(int lead_without_information, unsigned seed) {
  constexpr int kLead = 7, kKnots = 60;
  const int n = kLead + 3 * kKnots;
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, n);
  for (int row = 0; row < 4000; ++row) {
    Eigen::VectorXd j = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < kLead; ++i) j(i) = i == lead_without_information ? 0.0 : unit(rng);
    const int knot = row % kKnots;
    for (int c = 0; c < 3; ++c) j(kLead + 3 * knot + c) = 0.01 * unit(rng);
    h += j * j.transpose();
  }
  for (int k = kLead; k < n; ++k) h(k, k) += 4.0;  // the knots' prior
  return h;
}

TEST(FreeInverse, KnotsEliminatedFirstGiveTheEigenPseudoInverse) {
  const Eigen::MatrixXd h = RandomNormal(-1, 5);
  std::vector<bool> fixed(static_cast<std::size_t>(h.rows()), false);
  fixed[2] = true;  // a fixed leading parameter: its rows and columns zero in both
  std::vector<bool> singular_eigen, singular_knots;
  const Eigen::MatrixXd expected =
      ScaledFreeEigen(h, fixed).PseudoInverse(static_cast<int>(h.rows()), &singular_eigen);
  for (const int threads : {1, 2}) {
    const Eigen::MatrixXd inverse = FreeInverse(h, fixed, 7, threads, &singular_knots);
    EXPECT_EQ(singular_knots, singular_eigen);
    const double scale = expected.cwiseAbs().maxCoeff();
    EXPECT_LT((inverse - expected).cwiseAbs().maxCoeff(), 1e-9 * scale);
    EXPECT_EQ(inverse.row(2).cwiseAbs().maxCoeff(), 0.0);
    // The inverse's product with the free block is the identity there.
    std::vector<int> free;
    for (int k = 0; k < h.rows(); ++k) {
      if (!fixed[k]) free.push_back(k);
    }
    Eigen::MatrixXd hf(free.size(), free.size()), xf(free.size(), free.size());
    for (std::size_t a = 0; a < free.size(); ++a)
      for (std::size_t b = 0; b < free.size(); ++b) {
        hf(a, b) = h(free[a], free[b]);
        xf(a, b) = inverse(free[a], free[b]);
      }
    EXPECT_LT((hf * xf - Eigen::MatrixXd::Identity(hf.rows(), hf.cols())).cwiseAbs().maxCoeff(),
              1e-8);
  }
  // The same bits on one thread and on two.
  std::vector<bool> unused;
  EXPECT_TRUE(FreeInverse(h, fixed, 7, 1, &unused) == FreeInverse(h, fixed, 7, 2, &unused));
}

TEST(FreeInverse, MarksALeadingParameterWithoutInformationAsTheEigenPathDoes) {
  const Eigen::MatrixXd h = RandomNormal(4, 9);
  const std::vector<bool> fixed(static_cast<std::size_t>(h.rows()), false);
  std::vector<bool> singular_eigen, singular_knots;
  (void)ScaledFreeEigen(h, fixed).PseudoInverse(static_cast<int>(h.rows()), &singular_eigen);
  const Eigen::MatrixXd inverse = FreeInverse(h, fixed, 7, 2, &singular_knots);
  ASSERT_TRUE(singular_eigen[4]);
  EXPECT_EQ(singular_knots, singular_eigen);
  EXPECT_EQ(inverse(4, 4), 0.0);
}

TEST(FreeInverse, FallsBackToTheEigenPathWhenTheKnotsAreNotDefinite) {
  Eigen::MatrixXd h = RandomNormal(-1, 11);
  h.row(20).setZero();  // a knot without information and without its prior
  h.col(20).setZero();
  const std::vector<bool> fixed(static_cast<std::size_t>(h.rows()), false);
  std::vector<bool> singular_eigen, singular_knots;
  const Eigen::MatrixXd expected =
      ScaledFreeEigen(h, fixed).PseudoInverse(static_cast<int>(h.rows()), &singular_eigen);
  const Eigen::MatrixXd inverse = FreeInverse(h, fixed, 7, 2, &singular_knots);
  EXPECT_TRUE(singular_knots[20]);
  EXPECT_EQ(singular_knots, singular_eigen);
  EXPECT_TRUE(inverse == expected);
}

}  // namespace
}  // namespace boresight::detail
