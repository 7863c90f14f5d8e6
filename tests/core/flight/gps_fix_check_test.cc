#include "core/flight/gps_fix_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/geometry/pose.h"

namespace boresight {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

// A survey pattern at 6 m/s: 100 s lines east and back west 30 m apart, 200 Hz records on
// t = 5000 .. 5600 s (GPS seconds of week).
Trajectory SurveyTrajectory() {
  std::vector<NavRecord> records;
  const double lat0 = DegToRad(41.0), lon0 = DegToRad(-8.0);
  const double metres_per_rad_lon = 6378137.0 * std::cos(lat0);
  for (int i = 0; i <= 600 * 200; ++i) {
    const double t = i / 200.0;
    const int line = static_cast<int>(t / 100.0);
    const double along = std::fmod(t, 100.0) * 6.0;
    const double east = line % 2 == 0 ? along : 600.0 - along;
    NavRecord r;
    r.time_gps_sow = 5000.0 + t;
    r.position = Geodetic{lat0 + line * 30.0 / 6378137.0, lon0 + east / metres_per_rad_lon, 80.0};
    r.heading_rad = DegToRad(line % 2 == 0 ? 90.0 : 270.0);
    records.push_back(r);
  }
  return Trajectory(std::move(records), "survey.out");
}

// One fix per second from the trajectory's true positions, stamped `lag_s` too early on the
// LiDAR's clock (fix time = trajectory time - lag_s), with metre-level noise (seed 7).
std::vector<LidarGpsFix> FixesOf(const Trajectory& trajectory, double lag_s, double speed_mps,
                                 double noise_m = 1.5) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, noise_m);
  std::vector<LidarGpsFix> fixes;
  const LocalTangentFrame& frame = trajectory.frame();
  for (double t = trajectory.start_time() + 1; t < trajectory.end_time() - 1; t += 1.0) {
    Eigen::Vector3d p = trajectory.LocalFromBodyAt(t).translation;
    p.x() += noise(rng);
    p.y() += noise(rng);
    const Geodetic g = frame.GeodeticFromLocal(p);
    fixes.push_back({t - lag_s, RadToDeg(g.latitude_rad), RadToDeg(g.longitude_rad), speed_mps});
  }
  return fixes;
}

TEST(GpsFixCheckTest, FixesOnTimeAgreeAndRaiseNoProblem) {
  const Trajectory trajectory = SurveyTrajectory();
  const GpsFixComparison c =
      CompareGpsFixesWithTrajectory(FixesOf(trajectory, 0.0, 6.0), trajectory, 0.0);
  ASSERT_TRUE(c.compared);
  EXPECT_GE(c.fixes_used, 250u);
  EXPECT_LT(std::abs(c.best_shift_s), 0.3);  // 1.5 m noise at 6 m/s
  EXPECT_LT(c.median_distance_m, 3.0);
  EXPECT_THAT(GrossTimeOffsetProblem(c, 18), IsEmpty());
  EXPECT_THAT(c.BriefReport(), HasSubstr("compared"));
}

TEST(GpsFixCheckTest, LeapSecondMistakeIsNamedWithTheRightValue) {
  const Trajectory trajectory = SurveyTrajectory();
  // time.leap_seconds 0 where GPS - UTC is 18 s: every LiDAR time 18 s early.
  const GpsFixComparison c =
      CompareGpsFixesWithTrajectory(FixesOf(trajectory, 18.0, 6.0), trajectory, 0.0);
  ASSERT_TRUE(c.compared);
  EXPECT_NEAR(c.best_shift_s, 18.0, 0.3);
  EXPECT_GT(c.median_distance_at_zero_m, 50.0);  // 18 s at 6 m/s
  EXPECT_THAT(
      GrossTimeOffsetProblem(c, 0),
      AllOf(HasSubstr("shifted by +1"), HasSubstr("leap seconds"), HasSubstr("fixes say 18")));
}

TEST(GpsFixCheckTest, WrongHourIsNamedEvenWithoutOverlap) {
  const Trajectory trajectory = SurveyTrajectory();
  for (double lag : {3600.0, -7200.0, 3618.0}) {
    const GpsFixComparison c =
        CompareGpsFixesWithTrajectory(FixesOf(trajectory, lag, 6.0), trajectory, 0.0);
    ASSERT_TRUE(c.compared) << lag;
    EXPECT_NEAR(c.best_shift_s, lag, 0.3) << lag;
    EXPECT_FALSE(std::isfinite(c.median_distance_at_zero_m)) << lag;
    const std::string problem = GrossTimeOffsetProblem(c, 18);
    EXPECT_THAT(problem, HasSubstr("wrong hour or time zone")) << lag;
    if (lag == 3618.0) {
      EXPECT_THAT(problem, HasSubstr("+18 s of leap seconds"));
    }
  }
}

TEST(GpsFixCheckTest, ClockOffsetThatIsNoWholeSecondNamesTheSynchronisation) {
  const Trajectory trajectory = SurveyTrajectory();
  // The applied offset counts: a 2.5 s lag with 2.5 s applied is no problem.
  const std::vector<LidarGpsFix> fixes = FixesOf(trajectory, 2.5, 6.0);
  const GpsFixComparison c = CompareGpsFixesWithTrajectory(fixes, trajectory, 0.0);
  EXPECT_NEAR(c.best_shift_s, 2.5, 0.3);
  EXPECT_THAT(GrossTimeOffsetProblem(c, 18), HasSubstr("not synchronised to GPS time"));
  EXPECT_THAT(GrossTimeOffsetProblem(CompareGpsFixesWithTrajectory(fixes, trajectory, 2.5), 18),
              IsEmpty());
}

TEST(GpsFixCheckTest, OffsetsTheSolverHandlesAreNotGross) {
  const Trajectory trajectory = SurveyTrajectory();
  const GpsFixComparison c =
      CompareGpsFixesWithTrajectory(FixesOf(trajectory, 0.04, 6.0, 0.5), trajectory, 0.0);
  EXPECT_THAT(GrossTimeOffsetProblem(c, 18), IsEmpty());
}

TEST(GpsFixCheckTest, HoveringOrForeignFixesAreNotJudged) {
  const Trajectory trajectory = SurveyTrajectory();
  // A hovering drone's fixes (speed below 1 m/s) are left out: nothing to compare.
  EXPECT_FALSE(
      CompareGpsFixesWithTrajectory(FixesOf(trajectory, 18.0, 0.2), trajectory, 0.0).compared);
  // Fixes of another place: no shift fits, so no cause is claimed.
  std::vector<LidarGpsFix> elsewhere = FixesOf(trajectory, 0.0, 6.0);
  for (LidarGpsFix& f : elsewhere) f.latitude_deg += 0.01;  // 1.1 km north
  const GpsFixComparison c = CompareGpsFixesWithTrajectory(elsewhere, trajectory, 0.0);
  EXPECT_GT(c.median_distance_m, 500.0);
  EXPECT_THAT(GrossTimeOffsetProblem(c, 18), IsEmpty());
  EXPECT_FALSE(CompareGpsFixesWithTrajectory({}, trajectory, 0.0).compared);
}

}  // namespace
}  // namespace boresight
