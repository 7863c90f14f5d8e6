#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/segmentation/flight_lines.h"
#include "core/segmentation/line_cloud.h"
#include "core/util/error.h"

namespace boresight {
namespace {

// 100 Hz records: `legs` of (duration, heading start, heading end, height start, height end).
struct Leg {
  double duration_s, heading0_deg, heading1_deg, height0_m, height1_m;
};
std::vector<NavRecord> MakeRecords(const std::vector<Leg>& legs, double speed_mps = 5.0) {
  std::vector<NavRecord> records;
  double t = 1000.0;
  for (const Leg& leg : legs) {
    const int n = static_cast<int>(leg.duration_s * 100);
    for (int k = 0; k < n; ++k) {
      const double f = static_cast<double>(k) / n;
      NavRecord r;
      r.time_gps_sow = t;
      r.heading_rad =
          WrapAngleRad(DegToRad(leg.heading0_deg + f * (leg.heading1_deg - leg.heading0_deg)));
      r.position.height_m = leg.height0_m + f * (leg.height1_m - leg.height0_m);
      r.velocity_ned_mps = Eigen::Vector3d(speed_mps * std::cos(r.heading_rad),
                                           speed_mps * std::sin(r.heading_rad), 0);
      records.push_back(r);
      t += 0.01;
    }
  }
  return records;
}

TEST(Segmentation, FindsOppositeLinesAcrossTheHeadingWrapAndDropsTurnsAndClimbs) {
  // North-ish line, U-turn, a line heading 180 (wrapping +-180 with small wiggles), a climb.
  const auto records = MakeRecords({{20, 10, 10, 50, 50},
                                    {10, 10, 190, 50, 50},
                                    {20, 179, 181, 50, 50},
                                    {10, 181, 181, 50, 70},
                                    {15, 181, 181, 70, 70}});
  const SegmentationResult result = SegmentFlightLines(records, SegmentationOptions());
  ASSERT_EQ(result.lines.size(), 3u) << result.BriefReport();
  EXPECT_NEAR(result.lines[0].heading_deg, 10.0, 0.01);
  EXPECT_NEAR(std::abs(result.lines[1].heading_deg), 180.0, 0.6);
  EXPECT_NEAR(result.lines[1].height_m, 50.0, 1e-9);
  EXPECT_NEAR(result.lines[2].height_m, 70.0, 1e-9);
  EXPECT_GT(result.lines[0].DurationS(), 18.0);
  EXPECT_LT(result.lines[0].end_time_gps_sow, 1020.0);
  for (std::size_t i = 0; i < result.lines.size(); ++i)
    EXPECT_EQ(result.lines[i].id, static_cast<int>(i));
}

TEST(Segmentation, ShortAndSlowStretchesAreNoLines) {
  SegmentationOptions options;
  options.min_duration_s = 10.0;
  EXPECT_TRUE(SegmentFlightLines(MakeRecords({{8, 0, 0, 50, 50}}), options).lines.empty());
  EXPECT_TRUE(SegmentFlightLines(MakeRecords({{30, 0, 0, 50, 50}}, 0.2), options).lines.empty());
}

TEST(Segmentation, BadInputThrows) {
  auto records = MakeRecords({{5, 0, 0, 50, 50}});
  std::swap(records[3], records[4]);
  EXPECT_THROW(SegmentFlightLines(records, SegmentationOptions()), Error);
  SegmentationOptions bad;
  bad.min_duration_s = 0;
  EXPECT_THROW(bad.Check(), Error);
}

TEST(Segmentation, PointRangesByTime) {
  std::vector<double> times = {1, 2, 3, 4, 5, 6};
  FlightLine line;
  line.begin_time_gps_sow = 2.5;
  line.end_time_gps_sow = 5.0;
  const IndexRange r = PointRangeOfLine(
      times.size(), [&](std::size_t i) { return times[i]; }, line);
  EXPECT_EQ(r.begin, 2u);
  EXPECT_EQ(r.end, 5u);
}

TEST(LineCloud, VoxelThinningKeepsRawPointsAndGeoreferencesExactly) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20, 20);
  LidarPoints raw;
  for (int i = 0; i < 20000; ++i) {
    LidarPoint p;
    p.time_gps_sow = 10.0 + i * 1e-4;
    p.point_in_lidar_m = Eigen::Vector3f(u(rng), u(rng), -30.0f);
    raw.push_back(p);
  }
  FlightLine line;
  line.begin_time_gps_sow = 10.0;
  line.end_time_gps_sow = 12.0;
  const PoseAtTime pose = [](double t) {
    Rigid3d p;
    p.rotation = RotationZ(0.3);
    p.translation = Eigen::Vector3d(5.0 * t, 1.0, 60.0);
    return p;
  };
  Extrinsics e;
  e.roll_deg = 1.0;
  e.x_m = 0.2;
  LineCloudOptions options;
  options.voxel_size_m = 2.0;
  const LineCloud cloud =
      BuildLineCloud(line, raw.data(), raw.data() + raw.size(), pose, e.ToBodyFromLidar(), options);
  EXPECT_EQ(cloud.raw_point_count, raw.size());
  EXPECT_LT(cloud.points.size(), raw.size() / 3);
  EXPECT_GT(cloud.points.size(), 100u);
  std::vector<Eigen::Vector3d> x;
  GeoreferenceLine(cloud, e.ToBodyFromLidar(), &x);
  ASSERT_EQ(x.size(), cloud.points.size());
  for (std::size_t i = 0; i < x.size(); i += 37) {
    const PosedPoint& p = cloud.points[i];
    const double t = line.begin_time_gps_sow + p.time_since_line_start_s;
    const Eigen::Vector3d expected =
        pose(t).pose * (e.ToBodyFromLidar() * p.point_in_lidar_m.cast<double>());
    EXPECT_LT((x[i] - expected).norm(), 1e-3);  // time stored as float offset
    EXPECT_LT((x[i] - GeoreferencePoint(p, e.ToBodyFromLidar())).norm(), 1e-12);
  }
  std::vector<Eigen::Vector3f> display;
  GeoreferenceLineForDisplay(cloud, e.ToBodyFromLidar(), x[0], 2, &display);
  EXPECT_EQ(display.size(), (cloud.points.size() + 1) / 2);
  EXPECT_LT(display[0].norm(), 1e-6);
}

}  // namespace
}  // namespace boresight
