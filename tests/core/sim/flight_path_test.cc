#include "core/sim/flight_path.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/geometry/geodesy.h"
#include "core/geometry/pose.h"
#include "core/sim/simulator.h"
#include "core/util/error.h"

namespace boresight {
namespace {

// Angular velocity in the body frame from two nearby attitudes (central difference).
Eigen::Vector3d BodyRateByDifference(const FlightPath& path, double t, double dt) {
  const Eigen::Matrix3d r0 = path.Evaluate(t - dt).local_from_body;
  const Eigen::Matrix3d r1 = path.Evaluate(t + dt).local_from_body;
  const Eigen::AngleAxisd aa(r0.transpose() * r1);
  return aa.axis() * aa.angle() / (2.0 * dt);
}

class FlightPathScenarioTest : public ::testing::TestWithParam<std::string> {};

TEST_P(FlightPathScenarioTest, MotionIsContinuousAndSelfConsistent) {
  const SimulationOptions options = ScenarioOptions(GetParam());
  const FlightPath path = BuildFlightPath(options);
  const std::vector<FlightLineSpec> path_lines = BuildFlightLines(options);
  const double v = options.path.speed_mps;
  const double dt = 1e-3;
  double max_velocity_error = 0, max_accel_error = 0, max_rate_error = 0, max_heading_error = 0;
  for (double t = dt; t < path.duration_s() - dt; t += 0.0503) {
    const TruePose p = path.Evaluate(t);
    const TruePose before = path.Evaluate(t - dt), after = path.Evaluate(t + dt);
    // Position is continuous (no jump bigger than the distance flown).
    ASSERT_LT((after.position_local_m - p.position_local_m).norm(), 1.1 * v * dt) << "t " << t;
    // Horizontal speed is constant.
    EXPECT_NEAR(p.velocity_local_mps.head<2>().norm(), v, 1e-9);
    // Velocity and acceleration are the derivatives (away from the kinks of the turn joins).
    const Eigen::Vector3d fd_velocity =
        (after.position_local_m - before.position_local_m) / (2 * dt);
    max_velocity_error = std::max(max_velocity_error, (fd_velocity - p.velocity_local_mps).norm());
    if (before.line_index == after.line_index &&
        (after.acceleration_local_mps2 - before.acceleration_local_mps2).norm() < 1e-3 * 50) {
      const Eigen::Vector3d fd_accel =
          (after.velocity_local_mps - before.velocity_local_mps) / (2 * dt);
      max_accel_error = std::max(max_accel_error, (fd_accel - p.acceleration_local_mps2).norm());
    }
    // Heading follows the direction of travel, turned by the line's heading offset.
    const double course = std::atan2(p.velocity_local_mps.x(), p.velocity_local_mps.y());
    max_heading_error =
        std::max(max_heading_error,
                 std::abs(WrapAngleRad(course + p.heading_offset_rad - p.heading_local_rad)));
    if (p.line_index >= 0) {
      EXPECT_NEAR(p.heading_offset_rad, DegToRad(path_lines[p.line_index].heading_offset_deg),
                  1e-12);
    }
    // Body angular rate matches the attitude's derivative (also while roll and pitch blend
    // between lines; skipped only at the rate jumps where arcs meet straights).
    if ((after.angular_rate_body_radps - before.angular_rate_body_radps).norm() < 1e-3) {
      max_rate_error = std::max(
          max_rate_error, (BodyRateByDifference(path, t, dt) - p.angular_rate_body_radps).norm());
    }
  }
  EXPECT_LT(max_velocity_error, 0.02);
  EXPECT_LT(max_accel_error, 0.05);
  EXPECT_LT(max_heading_error, 1e-9);
  EXPECT_LT(max_rate_error, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, FlightPathScenarioTest,
                         ::testing::Values("thesis", "thesis-two-heights", "recommended", "demo"));

TEST(FlightPathTest, LinesAreFlownAtTheirHeightHeadingAndAttitude) {
  const SimulationOptions options = ScenarioOptions("thesis-two-heights");
  const FlightPath path = BuildFlightPath(options);
  const auto lines = BuildFlightLines(options);
  ASSERT_EQ(path.line_intervals().size(), 2u);
  const double expected_heading[2] = {std::atan2(-5.0, 3.0), std::atan2(5.0, -3.0)};
  for (int i = 0; i < 2; ++i) {
    const LineInterval& interval = path.line_intervals()[i];
    EXPECT_NEAR(interval.end_s - interval.start_s,
                options.line_length_m * options.scale / options.path.speed_mps, 1e-9);
    const TruePose mid = path.Evaluate(0.5 * (interval.start_s + interval.end_s));
    EXPECT_EQ(mid.line_index, i);
    EXPECT_NEAR(mid.position_local_m.z(), lines[i].height_m, 1e-12);
    EXPECT_NEAR(WrapAngleRad(mid.heading_local_rad - expected_heading[i]), 0.0, 1e-12);
    // local_from_body = R_enu_ned * Rz(heading) Ry(pitch) Rx(roll) with pitch 10, roll 0.
    const Eigen::Matrix3d nav_from_body = EnuFromNedRotation().transpose() * mid.local_from_body;
    const Eigen::Vector3d rph = RollPitchYawFromRotation(nav_from_body);
    EXPECT_NEAR(rph[0], 0.0, 1e-12);
    EXPECT_NEAR(rph[1], DegToRad(10.0), 1e-12);
    EXPECT_NEAR(mid.angular_rate_body_radps.norm(), 0.0, 1e-15);
  }
  EXPECT_NEAR(lines[1].height_m - lines[0].height_m, 10.0, 1e-12);
  // Before and after the flight the UAV continues along the first and last lines.
  const TruePose early = path.Evaluate(-1.0);
  EXPECT_NEAR((early.position_local_m - path.Evaluate(0).position_local_m).norm(),
              options.path.speed_mps, 1e-9);
}

TEST(FlightPathTest, RecommendedPatternHasTheSurveyLines) {
  const SimulationOptions options = ScenarioOptions("recommended");
  const auto lines = BuildFlightLines(options);
  ASSERT_EQ(lines.size(), 7u);
  auto heading = [](const FlightLineSpec& l) {
    const Eigen::Vector2d d = l.end_en_m - l.start_en_m;
    return std::atan2(d.x(), d.y());
  };
  // Order: A1 A2 (h1), C1 C2 (perpendicular), B1 B2 (h2), D1 (offset, heading of A1).
  // Opposite pairs at two heights at least 20 m apart.
  EXPECT_NEAR(std::abs(WrapAngleRad(heading(lines[0]) - heading(lines[1]))), kPi, 1e-12);
  EXPECT_NEAR(std::abs(WrapAngleRad(heading(lines[4]) - heading(lines[5]))), kPi, 1e-12);
  EXPECT_GE(lines[4].height_m - lines[0].height_m, 20.0);
  EXPECT_NEAR(WrapAngleRad(heading(lines[4]) - heading(lines[0])), 0.0, 1e-12);
  // A perpendicular crossing pair.
  EXPECT_NEAR(std::abs(WrapAngleRad(heading(lines[2]) - heading(lines[0]))), kPi / 2, 1e-12);
  EXPECT_NEAR(std::abs(WrapAngleRad(heading(lines[3]) - heading(lines[2]))), kPi, 1e-12);
  // A same-heading line with a large lateral offset.
  EXPECT_NEAR(WrapAngleRad(heading(lines[6]) - heading(lines[0])), 0.0, 1e-12);
  const Eigen::Vector2d u = (lines[0].end_en_m - lines[0].start_en_m).normalized();
  const Eigen::Vector2d offset = lines[6].start_en_m - lines[0].start_en_m;
  EXPECT_GT(std::abs(u.x() * offset.y() - u.y() * offset.x()), 40.0);
  const FlightPath path = BuildFlightPath(options);
  EXPECT_GT(path.duration_s(), 120.0);  // a few minutes
  EXPECT_LT(path.duration_s(), 600.0);
  const FlightPath demo = BuildFlightPath(ScenarioOptions("demo"));
  EXPECT_GT(demo.duration_s(), 30.0);
  EXPECT_LT(demo.duration_s(), 90.0);
}

// Roll and pitch (deg) of the UAV in the middle of each line.
std::vector<Eigen::Vector2d> MidLineRollPitchDeg(const FlightPath& path) {
  std::vector<Eigen::Vector2d> result;
  for (const LineInterval& interval : path.line_intervals()) {
    const TruePose mid = path.Evaluate(0.5 * (interval.start_s + interval.end_s));
    EXPECT_NEAR(mid.angular_rate_body_radps.norm(), 0.0, 1e-12);
    const Eigen::Vector3d rph =
        RollPitchYawFromRotation(EnuFromNedRotation().transpose() * mid.local_from_body);
    result.push_back(Eigen::Vector2d(RadToDeg(rph[0]), RadToDeg(rph[1])));
  }
  return result;
}

TEST(FlightPathTest, LinesHoldTheirOwnAttitude) {
  FlightPathOptions options;
  options.roll_deg = 1.0;
  options.pitch_deg = -3.0;
  FlightLineSpec a, b;
  a.end_en_m = Eigen::Vector2d(50, 0);
  b.start_en_m = Eigen::Vector2d(50, 30);
  b.end_en_m = Eigen::Vector2d(0, 30);
  b.pitch_offset_deg = -6.0;
  b.roll_offset_deg = 2.5;
  const auto rp = MidLineRollPitchDeg(FlightPath({a, b}, options));
  ASSERT_EQ(rp.size(), 2u);
  EXPECT_NEAR(rp[0].x(), 1.0, 1e-9);
  EXPECT_NEAR(rp[0].y(), -3.0, 1e-9);
  EXPECT_NEAR(rp[1].x(), 3.5, 1e-9);
  EXPECT_NEAR(rp[1].y(), -9.0, 1e-9);
  // Beyond 45 deg in total is rejected.
  b.pitch_offset_deg = -43.0;
  EXPECT_THROW(FlightPath({a, b}, options), Error);
  b.pitch_offset_deg = std::nan("");
  EXPECT_THROW(FlightPath({a, b}, options), Error);
}

TEST(FlightPathTest, SurveyScenariosVaryTheAttitudeBetweenLines) {
  // recommended: A1 A2 C1 C2 B1 B2 D1; the opposite pairs differ in pitch by >= 5 deg and the
  // perpendicular pair rolls in a crosswind.
  const auto rec = MidLineRollPitchDeg(BuildFlightPath(ScenarioOptions("recommended")));
  ASSERT_EQ(rec.size(), 7u);
  EXPECT_NEAR(rec[0].y(), -3.0, 1e-9);
  EXPECT_NEAR(rec[1].y(), -3.0, 1e-9);
  EXPECT_NEAR(rec[4].y(), -9.0, 1e-9);
  EXPECT_NEAR(rec[5].y(), -9.0, 1e-9);
  EXPECT_NEAR(rec[2].x(), 3.0, 1e-9);
  EXPECT_NEAR(rec[3].x(), -3.0, 1e-9);
  // D1 is flown tail first: the nose points against the travel and leans into it (pitch up).
  EXPECT_NEAR(rec[6].y(), 6.0, 1e-9);
  EXPECT_NEAR(rec[6].x(), 0.0, 1e-9);
  // demo: A1 A2 C1 D1.
  const auto demo = MidLineRollPitchDeg(BuildFlightPath(ScenarioOptions("demo")));
  ASSERT_EQ(demo.size(), 4u);
  EXPECT_NEAR(demo[0].y(), -3.0, 1e-9);
  EXPECT_NEAR(demo[2].x(), 3.0, 1e-9);
  EXPECT_NEAR(demo[3].y(), 9.0, 1e-9);  // tail first too
  EXPECT_GE(std::abs(demo[3].y() - demo[0].y()), 5.0);
  // The thesis pattern keeps one attitude.
  for (const auto& v : MidLineRollPitchDeg(BuildFlightPath(ScenarioOptions("thesis")))) {
    EXPECT_NEAR(v.y(), 10.0, 1e-9);
  }
}

TEST(FlightPathTest, TailFirstLineTurnsTheNoseAndKeepsTheTrack) {
  const SimulationOptions options = ScenarioOptions("recommended");
  ASSERT_EQ(options.lateral_heading_offset_deg, 180.0);
  const FlightPath path = BuildFlightPath(options);
  const LineInterval d1 = path.line_intervals().back();
  const TruePose mid = path.Evaluate(0.5 * (d1.start_s + d1.end_s));
  const Eigen::Vector3d forward_in_local = mid.local_from_body * Eigen::Vector3d::UnitX();
  const Eigen::Vector2d travel = mid.velocity_local_mps.head<2>().normalized();
  // The body's forward axis points against the travel, tilted up by the 6 deg lean.
  EXPECT_NEAR(forward_in_local.head<2>().normalized().dot(travel), -1.0, 1e-9);
  EXPECT_NEAR(RadToDeg(std::asin(forward_in_local.z())), 6.0, 1e-9);
  // The same track as without the turned nose.
  SimulationOptions nose_ahead = options;
  nose_ahead.lateral_heading_offset_deg = 0.0;
  const TruePose ahead = BuildFlightPath(nose_ahead).Evaluate(0.5 * (d1.start_s + d1.end_s));
  EXPECT_LT((ahead.position_local_m - mid.position_local_m).norm(), 1e-9);
  EXPECT_NEAR(RadToDeg(std::asin((ahead.local_from_body * Eigen::Vector3d::UnitX()).z())), -6.0,
              1e-9);
  // A sideways (90 deg) nose leans by rolling: travel is to the body's left, roll -6 deg.
  nose_ahead.lateral_heading_offset_deg = 90.0;
  const auto rp = MidLineRollPitchDeg(BuildFlightPath(nose_ahead));
  EXPECT_NEAR(rp.back().x(), -6.0, 1e-9);
  EXPECT_NEAR(rp.back().y(), 0.0, 1e-9);
  nose_ahead.lateral_heading_offset_deg = 200.0;
  EXPECT_THROW(nose_ahead.Check(), Error);
}

TEST(FlightPathTest, UpperReturnCanBeFlownTailFirst) {
  SimulationOptions options = ScenarioOptions("recommended");
  ASSERT_EQ(options.upper_return_heading_offset_deg, 0.0);  // nose ahead by default
  const auto ahead = MidLineRollPitchDeg(BuildFlightPath(options));
  options.upper_return_heading_offset_deg = 180.0;
  const FlightPath path = BuildFlightPath(options);
  const auto turned = MidLineRollPitchDeg(path);
  ASSERT_EQ(turned.size(), 7u);
  // B2 (the sixth line) leans into its travel with the nose behind: pitch +9 instead of -9.
  EXPECT_NEAR(ahead[5].y(), -9.0, 1e-9);
  EXPECT_NEAR(turned[5].y(), 9.0, 1e-9);
  const LineInterval b2 = path.line_intervals()[5];
  const TruePose mid = path.Evaluate(0.5 * (b2.start_s + b2.end_s));
  const Eigen::Vector3d forward = mid.local_from_body * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(forward.head<2>().normalized().dot(mid.velocity_local_mps.head<2>().normalized()),
              -1.0, 1e-9);
  // The other lines keep their attitude.
  for (std::size_t i = 0; i < turned.size(); ++i) {
    if (i != 5) {
      EXPECT_LT((turned[i] - ahead[i]).norm(), 1e-9) << i;
    }
  }
  options.upper_return_heading_offset_deg = -181.0;
  EXPECT_THROW(options.Check(), Error);
}

TEST(FlightPathTest, BadInputIsRejected) {
  FlightPathOptions options;
  // A 30 m climb within one half-circle turn is too steep.
  FlightLineSpec a, b;
  a.end_en_m = Eigen::Vector2d(50, 0);
  b.start_en_m = Eigen::Vector2d(50, 30);
  b.end_en_m = Eigen::Vector2d(0, 30);
  b.height_m = a.height_m + 30.0;
  EXPECT_THROW(FlightPath({a, b}, options), Error);
  b.height_m = a.height_m + 5.0;
  EXPECT_NO_THROW(FlightPath({a, b}, options));
  EXPECT_THROW(FlightPath({}, options), Error);
  FlightLineSpec tiny;
  tiny.end_en_m = Eigen::Vector2d(0.5, 0);
  EXPECT_THROW(FlightPath({tiny}, options), Error);
  options.speed_mps = 0;
  FlightLineSpec line;
  line.end_en_m = Eigen::Vector2d(10, 0);
  EXPECT_THROW(FlightPath({line}, options), Error);
}

}  // namespace
}  // namespace boresight
