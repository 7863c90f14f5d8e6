// The solver's weighting of points that share an INS record (RecordNoise).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "core/calibration/extrinsics_solver.h"
#include "core/calibration/solver_problem.h"
#include "tests/core/calibration/solver_inputs.h"
#include "tests/core/calibration/synthetic_flight.h"

namespace boresight {
namespace {

// Points on a level ground (normal up) and a wall (normal east), the body level at the
// origin, the LiDAR's frame the body's.
SolverPoint PointAt(const Eigen::Vector3d& in_body, int group, int line, double time_s) {
  SolverPoint p;
  p.point_in_lidar_m = in_body;
  p.group = group;
  p.line_id = line;
  p.time_s = time_s;
  return p;
}

TEST(RecordNoiseWeights, CountPointsOfOnePlaneLineAndRecordAsOneObservation) {
  RecordNoise noise;
  noise.record_spacing_s = 0.005;
  noise.range_sigma_m = 0.015;
  noise.horizontal_m = 0.02;
  noise.vertical_m = 0.03;
  noise.roll_pitch_deg = 0.0;
  noise.heading_deg = 0.0;
  const std::vector<Eigen::Vector4d> planes = {Eigen::Vector4d(0, 0, 1, -40),
                                               Eigen::Vector4d(1, 0, 0, 30)};
  std::vector<SolverPoint> points;
  // Three ground points of line 1 in the record at 100.000 s (one of them 2 ms later: still
  // nearest that record), ...
  points.push_back(PointAt({1, 0, -40}, 0, 1, 100.000));
  points.push_back(PointAt({2, 0, -40}, 0, 1, 100.001));
  points.push_back(PointAt({3, 0, -40}, 0, 1, 100.002));
  // ... one in the next record, one of another line in the same record, and two wall points.
  points.push_back(PointAt({4, 0, -40}, 0, 1, 100.004));
  points.push_back(PointAt({5, 0, -40}, 0, 2, 100.001));
  points.push_back(PointAt({30, 1, 0}, 1, 1, 100.000));
  points.push_back(PointAt({30, 2, 0}, 1, 1, 100.001));
  const Extrinsics identity;  // all angles and the lever arm 0
  const std::vector<double> w = detail::RecordNoiseWeights(points, planes, identity, noise);
  ASSERT_EQ(w.size(), points.size());
  const double r2 = 0.015 * 0.015;
  const double ground = 0.03 * 0.03, wall = 0.02 * 0.02;  // the record's error along the normal
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(w[i], (r2 + ground) / (r2 + 3 * ground), 1e-12) << i;
  EXPECT_EQ(w[3], 1.0);
  EXPECT_EQ(w[4], 1.0);
  for (int i = 5; i < 7; ++i) EXPECT_NEAR(w[i], (r2 + wall) / (r2 + 2 * wall), 1e-12) << i;
  // Three points count as one observation of their mean: 3 w = 1 / (r^2 / 3 + s^2) * (r^2 + s^2).
  EXPECT_NEAR(3 * w[0], (r2 + ground) / (r2 / 3 + ground), 1e-12);

  // The rotation's part: a heading error turns the wall points (30 m east) along the wall.
  RecordNoise turning = noise;
  turning.horizontal_m = turning.vertical_m = 0.0;
  turning.heading_deg = 0.01;
  const std::vector<double> t = detail::RecordNoiseWeights(points, planes, identity, turning);
  const double h = 0.01 * kPi / 180.0;
  // x = (30, y, 0), n = east: (x x n) = (0, 0, -y): only the wall points' y gives the heading a
  // lever, so the two wall points (y 1 and 2) differ.
  EXPECT_NEAR(t[5], (r2 + h * h * 1) / (r2 + 2 * h * h * 1), 1e-12);
  EXPECT_NEAR(t[6], (r2 + h * h * 4) / (r2 + 2 * h * h * 4), 1e-12);
  // The ground points (x along x, n up): x x n = (0, -x, 0) about north, which has no sigma.
  EXPECT_EQ(t[0], 1.0);

  // Off: every weight 1.
  RecordNoise off = noise;
  off.record_spacing_s = 0.0;
  for (double v : detail::RecordNoiseWeights(points, planes, identity, off)) EXPECT_EQ(v, 1.0);
}

// When no two points of a plane and line share a record, the weighting changes no bit; with
// an INS error per record (3 cm, shared by the record's points), the weighted solve stays
// within 3 sigma of the truth.
TEST(RecordNoiseWeights, GiveTheSameSolveWhenNoPointsShareARecordAndStayHonestWhenTheyDo) {
  const auto spec = testing::RichSpec(2);
  auto [points, planes] = testing::InputFor(spec, 10);
  // A time of its own for every point (a firing's lasers share one): 1 us apart.
  for (std::size_t i = 0; i < points.size(); ++i) points[i].time_s += 1e-6 * static_cast<double>(i);
  SolverOptions options;
  const Extrinsics start = testing::Perturbed(spec.truth, 0.5, 0.05);
  const SolverResult off = SolveExtrinsics(points, planes, start, options);
  ASSERT_TRUE(off.usable) << off.BriefReport();
  options.record_noise_weighting = true;
  options.record_noise.record_spacing_s = 1e-7;  // no two points within one record's time
  const SolverResult alone = SolveExtrinsics(points, planes, start, options);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(alone.estimate[i], off.estimate[i]) << i;
    EXPECT_EQ(alone.covariance(i, i), off.covariance(i, i)) << i;
  }
  // Records 20 ms apart, each with its own position error.
  constexpr double kSpacingS = 0.02;
  std::mt19937 rng(5);
  std::normal_distribution<double> error(0.0, 0.03);
  std::map<std::pair<int, long long>, Eigen::Vector3d> record_error;
  for (SolverPoint& p : points) {
    const auto key = std::make_pair(p.line_id, std::llround(p.time_s / kSpacingS));
    auto it = record_error.find(key);
    if (it == record_error.end())
      it = record_error.emplace(key, Eigen::Vector3d(error(rng), error(rng), error(rng))).first;
    p.local_from_body_translation_m += it->second;
  }
  options.record_noise.record_spacing_s = kSpacingS;
  options.record_noise.horizontal_m = options.record_noise.vertical_m = 0.03;
  options.record_noise.roll_pitch_deg = options.record_noise.heading_deg = 0.0;
  options.record_noise.range_sigma_m = spec.range_noise_m;
  const SolverResult shared = SolveExtrinsics(points, planes, start, options);
  ASSERT_TRUE(shared.usable) << shared.BriefReport();
  const auto sigma = shared.Sigma();
  for (int i = 0; i < 6; ++i) {
    EXPECT_LE(std::abs(shared.estimate[i] - spec.truth[i]), 3.0 * sigma[i])
        << Extrinsics::ParameterName(i) << "\n"
        << shared.BriefReport();
  }
}

}  // namespace
}  // namespace boresight
