#include "core/calibration/information_floor.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "core/util/error.h"

namespace boresight {
namespace {

// A hand-checkable flight: one wall x = 10 (local frame), seen by two lines, the LiDAR
// mounted with identity extrinsics. Line A flies with local_from_body = identity at the origin;
// line B turned by 180 deg about up, at (20, 0, 0). Each record holds the same 4 points, at
// (10, +-1, +-1) in the LiDAR frame of A (their mirror for B), so the plane's tilt decouples
// from the lever arm and the plane's offset.
constexpr double kWallX = 10.0;

std::vector<SolverPoint> RecordPoints(bool line_b, double speed_mps, double time_s = 0.0) {
  std::vector<SolverPoint> points;
  for (double y : {-1.0, 1.0}) {
    for (double z : {-1.0, 1.0}) {
      SolverPoint p;
      p.point_in_lidar_m = Eigen::Vector3d(kWallX, y, z);
      if (line_b) {
        p.local_from_body_rotation = Eigen::Vector3d(-1, -1, 1).asDiagonal();
        p.local_from_body_translation_m = Eigen::Vector3d(2 * kWallX, 0, 0);
        p.velocity_local_mps = Eigen::Vector3d(-speed_mps, 0, 0);
      } else {
        p.velocity_local_mps = Eigen::Vector3d(speed_mps, 0, 0);
      }
      p.group = 0;
      p.line_id = line_b ? 1 : 0;
      p.time_s = time_s;
      points.push_back(p);
    }
  }
  return points;
}

std::array<bool, kSolverParameterCount> OnlyFree(std::initializer_list<int> free) {
  std::array<bool, kSolverParameterCount> fixed;
  fixed.fill(true);
  for (int i : free) fixed[static_cast<std::size_t>(i)] = false;
  return fixed;
}

FloorNoise RangeOnly(double range_sigma_m) {
  FloorNoise noise;
  noise.range_sigma_m = range_sigma_m;
  noise.ins_sigma_horizontal_m = noise.ins_sigma_vertical_m = 0;
  noise.ins_sigma_roll_pitch_deg = noise.ins_sigma_heading_deg = 0;
  return noise;
}

InformationFloor WallFloor(const std::array<bool, kSolverParameterCount>& fixed,
                           const FloorNoise& noise) {
  return InformationFloor({Eigen::Vector4d(1, 0, 0, kWallX)}, {Eigen::Vector3d(kWallX, 0, 0)},
                          Extrinsics{}, 0.0, fixed, noise);
}

// Each point's distance to the wall varies by sigma_range |n . beam| = sigma 10 / sqrt(102).
double PointSigma(double range_sigma_m) { return range_sigma_m * kWallX / std::sqrt(102.0); }

TEST(InformationFloor, LeverArmFromTwoOppositeLinesMatchesTheHandResult) {
  const int records = 50;  // per line
  InformationFloor floor = WallFloor(OnlyFree({3}), RangeOnly(0.015));
  for (int k = 0; k < records; ++k) {
    floor.AddRecord(RecordPoints(false, 6));
    floor.AddRecord(RecordPoints(true, 6));
  }
  EXPECT_EQ(floor.point_count(), 400u);
  EXPECT_EQ(floor.record_count(), 100u);
  // d r / d x = +1 in line A, -1 in line B; d r / d offset = -1 in both: the information of
  // (x, offset) is diag(N, N) / sigma^2 with N = 400 points, so sigma_x = sigma / sqrt(400).
  const ParameterVector sigma = floor.Sigma();
  EXPECT_NEAR(sigma(3), PointSigma(0.015) / std::sqrt(400.0), 1e-9);
  EXPECT_TRUE(std::isnan(sigma(0)));  // fixed
  EXPECT_TRUE(std::isnan(sigma(kTimeOffsetIndex)));
}

TEST(InformationFloor, InsPositionNoiseIsSharedByTheRecordsPoints) {
  const int records = 30;
  const double ins_sigma = 0.02;
  FloorNoise noise = RangeOnly(0.015);
  noise.ins_sigma_horizontal_m = ins_sigma;  // east is along the wall's normal
  InformationFloor floor = WallFloor(OnlyFree({3}), noise);
  for (int k = 0; k < records; ++k) {
    floor.AddRecord(RecordPoints(false, 6));
    floor.AddRecord(RecordPoints(true, 6));
  }
  // A record's 4 points act as their mean, of variance sigma^2 / 4 + sigma_ins^2; 60 records.
  const double s = PointSigma(0.015);
  const double expected = std::sqrt((s * s / 4 + ins_sigma * ins_sigma) / (2 * records));
  EXPECT_NEAR(floor.Sigma()(3), expected, 1e-9);
  // The same points, each from its own record: 240 independent points.
  InformationFloor separate = WallFloor(OnlyFree({3}), noise);
  for (int k = 0; k < records; ++k) {
    for (bool b : {false, true}) {
      for (const SolverPoint& p : RecordPoints(b, 6)) separate.AddRecord({p});
    }
  }
  EXPECT_NEAR(separate.Sigma()(3), std::sqrt((s * s + ins_sigma * ins_sigma) / (8 * records)),
              1e-9);
}

TEST(InformationFloor, TimeOffsetAndLeverArmSeparateOnlyAtTwoSpeeds) {
  // At one speed, line A's rows (x, dt, offset) are (1, 6, -1) and line B's (-1, -6, -1):
  // x and dt are the same direction; the floor calls both undetermined.
  InformationFloor one_speed = WallFloor(OnlyFree({3, kTimeOffsetIndex}), RangeOnly(0.015));
  for (int k = 0; k < 20; ++k) {
    one_speed.AddRecord(RecordPoints(false, 6));
    one_speed.AddRecord(RecordPoints(true, 6));
  }
  EXPECT_TRUE(std::isinf(one_speed.Sigma()(3)));
  EXPECT_TRUE(std::isinf(one_speed.Sigma()(kTimeOffsetIndex)));
  // Line A also at 3 m/s (rows (1, 3, -1)): the three rows span (x, dt, offset). The inverse
  // of the hand-built 3x3 information.
  InformationFloor two_speeds = WallFloor(OnlyFree({3, kTimeOffsetIndex}), RangeOnly(0.015));
  for (int k = 0; k < 20; ++k) {
    two_speeds.AddRecord(RecordPoints(false, 6));
    two_speeds.AddRecord(RecordPoints(false, 3));
    two_speeds.AddRecord(RecordPoints(true, 6));
  }
  const Eigen::Vector3d a6(1, 6, -1), a3(1, 3, -1), b6(-1, -6, -1);
  const double w = 80 / std::pow(PointSigma(0.015), 2);  // 80 points of each kind
  const Eigen::Matrix3d h = w * (a6 * a6.transpose() + a3 * a3.transpose() + b6 * b6.transpose());
  const Eigen::Matrix3d covariance = h.inverse();
  const ParameterVector sigma = two_speeds.Sigma();
  EXPECT_NEAR(sigma(3), std::sqrt(covariance(0, 0)), 1e-9);
  EXPECT_NEAR(sigma(kTimeOffsetIndex), std::sqrt(covariance(1, 1)), 1e-12);
}

TEST(InformationFloor, OneLineCannotDetermineTheLeverArm) {
  // The plane's offset absorbs any lever arm along its normal.
  InformationFloor floor = WallFloor(OnlyFree({3}), RangeOnly(0.015));
  for (int k = 0; k < 10; ++k) floor.AddRecord(RecordPoints(false, 6));
  EXPECT_TRUE(std::isinf(floor.Sigma()(3)));
}

// A slow INS position error (Gauss-Markov, sigma_s, tau) along the wall's normal: line A's
// records at t = 0, line B's at t = 20 s. With the planes free, the points give
// 2 x + e_A - e_B (e the error at each line), so var x = s^2 / (2 N) + sigma_s^2 (1 - rho) / 2
// with N points per line and rho = exp(-20 / tau) the errors' correlation.
TEST(InformationFloor, SlowPositionErrorBetweenTwoLinesMatchesTheHandResult) {
  const int records = 40;
  const double gap_s = 20.0, sigma_s = 0.03;
  auto floor_with = [&](double tau_s) {
    FloorNoise noise = RangeOnly(0.015);
    noise.slow_position_sigma_m = sigma_s;
    noise.slow_correlation_time_s = tau_s;
    return InformationFloor({Eigen::Vector4d(1, 0, 0, kWallX)}, {Eigen::Vector3d(kWallX, 0, 0)},
                            Extrinsics{}, 0.0, OnlyFree({3}), noise, 0.0, gap_s);
  };
  const double s = PointSigma(0.015);
  const double n = 4.0 * records;
  for (double tau_s : {10.0, 60.0, 600.0}) {
    // Each line filled into its own floor and merged, as the pipeline does per cloud.
    InformationFloor floor = floor_with(tau_s), line_b = floor_with(tau_s);
    for (int k = 0; k < records; ++k) {
      floor.AddRecord(RecordPoints(false, 6, 0.0));
      line_b.AddRecord(RecordPoints(true, 6, gap_s));
    }
    floor.Merge(line_b);
    EXPECT_EQ(floor.slow_knot_count(), 11);  // 2 s apart
    const double rho = std::exp(-gap_s / tau_s);
    const double expected = std::sqrt(s * s / (2 * n) + sigma_s * sigma_s * (1 - rho) / 2);
    EXPECT_NEAR(floor.Sigma()(3), expected, 1e-6 * expected) << "tau " << tau_s;
  }
  // An error that does not change over the flight shifts both lines alike: the wall's
  // offset takes it, and the floor is that without a slow error.
  InformationFloor constant = floor_with(1e9), none = WallFloor(OnlyFree({3}), RangeOnly(0.015));
  for (int k = 0; k < records; ++k) {
    for (InformationFloor* f : {&constant, &none}) {
      f->AddRecord(RecordPoints(false, 6, 0.0));
      f->AddRecord(RecordPoints(true, 6, gap_s));
    }
  }
  EXPECT_NEAR(constant.Sigma()(3), none.Sigma()(3), 1e-4 * none.Sigma()(3));
}

// A heading error that stays over the flight turns every point about the body's z as a
// boresight yaw does (no lever arm, level body): no flight separates them, and the yaw's
// floor is the one without it plus the error, in quadrature. Lines A and C see the wall from
// 5 m apart, which determines the yaw.
TEST(InformationFloor, SlowHeadingErrorAddsToTheYawInQuadrature) {
  auto line_c = [](double time_s) {
    std::vector<SolverPoint> points = RecordPoints(false, 6, time_s);
    for (SolverPoint& p : points) {
      p.local_from_body_translation_m = Eigen::Vector3d(0, 5, 0);
      p.line_id = 2;
    }
    return points;
  };
  const double heading_sigma_deg = 0.01;
  FloorNoise slow = RangeOnly(0.015);
  slow.slow_heading_sigma_deg = heading_sigma_deg;
  slow.slow_correlation_time_s = 1e5;
  InformationFloor with({Eigen::Vector4d(1, 0, 0, kWallX)}, {Eigen::Vector3d(kWallX, 0, 0)},
                        Extrinsics{}, 0.0, OnlyFree({2}), slow, 0.0, 10.0);
  InformationFloor without = WallFloor(OnlyFree({2}), RangeOnly(0.015));
  for (int k = 0; k < 30; ++k) {
    for (InformationFloor* f : {&with, &without}) {
      f->AddRecord(RecordPoints(false, 6, 0.0));
      f->AddRecord(line_c(10.0));
    }
  }
  const double s0 = without.Sigma()(2);
  ASSERT_TRUE(std::isfinite(s0));
  EXPECT_GT(s0, 0.0);
  const double expected = std::sqrt(s0 * s0 + heading_sigma_deg * heading_sigma_deg);
  EXPECT_NEAR(with.Sigma()(2), expected, 1e-3 * expected);
}

TEST(InformationFloor, BadInputIsRefused) {
  FloorNoise noise;
  noise.range_sigma_m = 0;
  EXPECT_THROW(WallFloor(OnlyFree({3}), noise), Error);
  noise = FloorNoise{};
  noise.ins_sigma_vertical_m = std::nan("");
  EXPECT_THROW(WallFloor(OnlyFree({3}), noise), Error);
  InformationFloor floor = WallFloor(OnlyFree({3}), FloorNoise{});
  std::vector<SolverPoint> points = RecordPoints(false, 6);
  points[0].group = 3;
  EXPECT_THROW(floor.AddRecord(points), Error);
  noise = FloorNoise{};
  noise.slow_position_sigma_m = 0.03;
  noise.slow_correlation_time_s = 0;
  EXPECT_THROW(WallFloor(OnlyFree({3}), noise), Error);
  noise.slow_correlation_time_s = 60;
  noise.slow_roll_pitch_sigma_deg = -1;
  EXPECT_THROW(WallFloor(OnlyFree({3}), noise), Error);
}

}  // namespace
}  // namespace boresight
