// Pose text trajectories: the TUM layout written and read back to the same poses, the real
// PJLab NovAtel 3x4 poses with clock-time names, and bad input.
#include "core/nav/pose_text.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "core/util/error.h"

namespace boresight {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const LocalTangentFrame& Frame() {
  static const LocalTangentFrame frame(Geodetic{DegToRad(41.1785), DegToRad(-8.6068), 150.0});
  return frame;
}

std::string ErrorOf(const std::string& text, const PoseTextOptions& options = {}) {
  std::ofstream("bad_poses.txt") << text;
  try {
    ReadPoseText("bad_poses.txt", options, Frame());
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(PoseTextTest, WrittenPosesReadBackToTheSameTrajectory) {
  // A banking, climbing turn in the frame's ENU coordinates, 100 Hz.
  std::vector<NavRecord> records;
  for (int i = 0; i < 500; ++i) {
    const double t = 1000.0 + 0.01 * i;
    const double a = 0.3 * (t - 1000.0);
    NavRecord r;
    r.time_gps_sow = t;
    r.position = Frame().GeodeticFromLocal(
        Eigen::Vector3d(80 * std::sin(a), 80 * std::cos(a), 40 + t - 1000));
    r.roll_rad = DegToRad(12.0);
    r.pitch_rad = DegToRad(-4.0 + i * 0.01);
    r.heading_rad = WrapAngleRad(a + kPi / 2);
    records.push_back(r);
  }
  const Trajectory original(records, "original", Frame());
  for (TimeSystem system : {TimeSystem::kGpsSow, TimeSystem::kUnix}) {
    WritePoseText("poses.txt", original, system, 2400, 18);
    PoseTextOptions options;
    options.time_system = system;
    const Trajectory back(ReadPoseText("poses.txt", options, Frame()), "poses.txt", Frame());
    ASSERT_EQ(back.size(), original.size());
    for (std::size_t i = 0; i < original.size(); ++i) {
      // Unix seconds are printed to 1 ns but float64 holds them to 0.24 us.
      ASSERT_NEAR(back.time(i), original.time(i), system == TimeSystem::kUnix ? 2.5e-7 : 1e-9);
      ASSERT_LT((back.position_in_local_m(i) - original.position_in_local_m(i)).norm(), 1e-8);
      ASSERT_LT(RotationAngleBetween(back.local_from_body(i).rotation,
                                     original.local_from_body(i).rotation),
                1e-12);
      ASSERT_NEAR(back.heading_rad(i), original.heading_rad(i), 1e-12);
    }
  }
}

TEST(PoseTextTest, ReadsTheRealPjlabNovatelPoses) {
  PoseTextOptions options;
  options.three_by_four = true;
  options.utc_offset_h = 8.0;  // the names are Shanghai clock time
  const std::vector<NavRecord> records = ReadPoseText(
      std::string(BORESIGHT_REAL_DATA_DIR) + "/pjlab-lidar2imu/NovAtel-pose-lidar-time.txt",
      options, Frame());
  ASSERT_EQ(records.size(), 1081u);
  // 2021-10-26 (a Tuesday) 08:21:29.468 UTC + 18 s.
  EXPECT_NEAR(records.front().time_gps_sow, 2 * 86400.0 + 8 * 3600 + 21 * 60 + 29.468 + 18, 1e-6);
  EXPECT_NEAR(records.back().time_gps_sow - records.front().time_gps_sow, 108.061, 1e-6);
  // The last pose: R's first column (-0.019, 0.99977, 0.0089) is the body x axis in the first
  // pose's frame, taken as ENU: it turned from east (the first pose, the identity) to north.
  const Trajectory trajectory(records, "pjlab", Frame());
  const Rigid3d& last = trajectory.local_from_body(trajectory.size() - 1);
  EXPECT_NEAR(last.rotation(0, 0), -0.019414899, 1e-6);
  EXPECT_NEAR(last.rotation(1, 0), 0.999772089, 1e-6);
  EXPECT_NEAR(last.translation.x(), -2.373168269, 1e-6);
  EXPECT_NEAR(last.translation.y(), 12.157491775, 1e-6);
  EXPECT_NEAR(RadToDeg(records.front().heading_rad), 90.0, 0.01);
  EXPECT_NEAR(RadToDeg(records.back().heading_rad), -1.1125, 0.001);  // atan2(-0.019415, 0.999772)
}

TEST(PoseTextTest, BadInputIsAClearError) {
  EXPECT_THAT(
      ErrorOf("1000.0 1 2 3 0 0 0 1\n1000.1 1 2 3 0 0 0\n", {false, TimeSystem::kGpsSow}),
      AllOf(HasSubstr("bad_poses.txt"), HasSubstr("line 2"), HasSubstr("7 values, expected 8")));
  EXPECT_THAT(ErrorOf("1000.0 1 2 3 0 0 0 1\n1000.0 1 2 3 0 0 0 1\n", {false, TimeSystem::kGpsSow}),
              AllOf(HasSubstr("line 2"), HasSubstr("strictly increase")));
  EXPECT_THAT(ErrorOf("1000.0 1 2 3 0 0 0.5 1\n", {false, TimeSystem::kGpsSow}),
              AllOf(HasSubstr("line 1"), HasSubstr("quaternion")));
  EXPECT_THAT(ErrorOf("1000.0 1 2 3 0 0 0 1\n"), HasSubstr("set trajectory.time_system: gps-sow"));
  EXPECT_THAT(ErrorOf("# nothing\n\n"), HasSubstr("no poses"));
  EXPECT_THAT(ErrorOf("2021-10-26-16-21-29-468 1 0 0 0 0 1 0 0 0 0 2 0\n", {true}),
              AllOf(HasSubstr("line 1"), HasSubstr("not a rotation")));
  EXPECT_THAT(ErrorOf("yesterday 1 0 0 0 0 1 0 0 0 0 1 0\n", {true}),
              HasSubstr("neither a time in seconds nor a clock time"));
}

}  // namespace
}  // namespace boresight
