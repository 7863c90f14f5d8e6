#include "core/flight/flight.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/nav/sbet.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

// Emits points at a fixed rate over [start, end) in batches, on the LiDAR's own clock.
class FakeLidarReader : public LidarReader {
 public:
  FakeLidarReader(double start_s, double end_s, double rate_hz, std::size_t batch = 1000,
                  bool shuffle_batches = false)
      : start_(start_s), rate_(rate_hz), batch_(batch), shuffle_(shuffle_batches) {
    total_ = static_cast<std::uint64_t>(std::llround((end_s - start_s) * rate_hz));
  }
  bool ReadBatch(LidarPoints* batch) override {
    batch->clear();
    const std::uint64_t blocks = (total_ + batch_ - 1) / batch_;
    if (block_ >= blocks) return false;
    // Shuffled: blocks come pairwise swapped (1, 0, 3, 2, ...), so times go back between
    // batches.
    std::uint64_t k = block_;
    if (shuffle_ && (k ^ 1u) < blocks) k ^= 1u;
    const std::uint64_t first = k * batch_, last = std::min<std::uint64_t>(first + batch_, total_);
    for (std::uint64_t i = first; i < last; ++i) {
      LidarPoint p;
      p.time_gps_sow = TimeOf(i);
      p.point_in_lidar_m = Eigen::Vector3f(1.0f, 2.0f, static_cast<float>(i % 16));
      p.laser_id = static_cast<std::uint8_t>(i % 16);
      batch->push_back(p);
    }
    ++block_;
    emitted_ += last - first;
    stats_.points = emitted_;
    return true;
  }
  double FractionRead() const override {
    return static_cast<double>(emitted_) / static_cast<double>(total_);
  }
  const LidarReadStats& stats() const override { return stats_; }
  double TimeOf(std::uint64_t i) const { return start_ + static_cast<double>(i) / rate_; }
  std::uint64_t total() const { return total_; }

 private:
  double start_, rate_;
  std::size_t batch_;
  bool shuffle_;
  std::uint64_t total_ = 0, block_ = 0, emitted_ = 0;
  LidarReadStats stats_;
};

// Cancels after a given number of progress updates.
class CancelAfter : public ProgressSink {
 public:
  explicit CancelAfter(int updates) : left_(updates) {}
  void Update(const std::string& stage, double fraction) override {
    --left_;
    stages.push_back(stage);
    fractions.push_back(fraction);
  }
  bool IsCancelRequested() const override { return left_ <= 0; }
  std::vector<std::string> stages;
  std::vector<double> fractions;

 private:
  int left_;
};

// A straight 10 s flight at 100 Hz on t = 1000 .. 1010 s, written as a real SBET file and
// referenced from a manifest with a LiDAR clock 2.5 s behind the trajectory's.
class FlightTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::absolute("flight_case");
    fs::create_directories(folder_);
    std::vector<NavRecord> records;
    for (int i = 0; i <= 1000; ++i) {
      NavRecord r;
      r.time_gps_sow = 1000.0 + 0.01 * i;
      r.position = Geodetic{DegToRad(41.0), DegToRad(-8.0) + 1e-6 * i, 100.0};
      r.heading_rad = DegToRad(90.0);
      records.push_back(r);
    }
    WriteSbet((folder_ / "trajectory.out").string(), records);
    std::ofstream(folder_ / "lidar.pcap") << "not read by the fake reader";
    std::ofstream(folder_ / "flight.yaml")
        << "boresight_flight: 1\nname: fake\n"
           "lidar: {path: lidar.pcap, format: velodyne-pcap, model: VLP-16}\n"
           "trajectory: {path: trajectory.out, format: sbet}\n"
           "time: {leap_seconds: 18, lidar_time_offset_s: 2.5}\n";
    manifest_ = LoadFlightManifest((folder_ / "flight.yaml").string());
  }

  Flight Load(FakeLidarReader& reader, const LoadFlightOptions& options = {},
              ProgressSink* progress = nullptr) {
    return LoadFlightFromReader(manifest_, LoadTrajectory(manifest_.trajectory), reader, options,
                                progress);
  }

  fs::path folder_;
  FlightManifest manifest_;
};

TEST_F(FlightTest, AppliesTheTimeOffset) {
  FakeLidarReader reader(997.5, 1007.5, 1000.0);  // = 1000 .. 1010 s on the trajectory's clock
  const Flight flight = Load(reader);
  ASSERT_EQ(flight.points.size(), reader.total());
  for (std::size_t i = 0; i < flight.points.size(); i += 777) {
    EXPECT_DOUBLE_EQ(flight.points[i].time_gps_sow, reader.TimeOf(i) + 2.5);
  }
  EXPECT_EQ(flight.stats.points_before_trajectory + flight.stats.points_after_trajectory, 0u);
  EXPECT_EQ(flight.trajectory.size(), 1001u);
  EXPECT_TRUE(flight.trajectory.Contains(flight.points.back().time_gps_sow));
  EXPECT_EQ(flight.manifest.name, "fake");
  EXPECT_THAT(flight.stats.BriefReport(), HasSubstr("kept 10000 of 10000"));
}

TEST_F(FlightTest, DropsAndCountsPointsOutsideTheTrajectory) {
  // 996.5 .. 1009.5 on the LiDAR clock = 999 .. 1012 s: 1 s before, 2 s after the span.
  FakeLidarReader reader(996.5, 1009.5, 1000.0);
  const Flight flight = Load(reader);
  const FlightLoadStats& s = flight.stats;
  EXPECT_EQ(s.points_read, 13000u);
  EXPECT_EQ(s.points_before_trajectory, 1000u);
  EXPECT_EQ(s.points_after_trajectory, 1999u);  // the point at exactly 1010 s is kept
  EXPECT_EQ(s.points_kept, 10001u);
  EXPECT_EQ(flight.points.size(), 10001u);
  EXPECT_DOUBLE_EQ(flight.points.front().time_gps_sow, 1000.0);
  for (const LidarPoint& p : flight.points) ASSERT_TRUE(flight.trajectory.Contains(p.time_gps_sow));
  EXPECT_THAT(s.BriefReport(), HasSubstr("2999 outside the trajectory (1000 before, 1999 after)"));
}

TEST_F(FlightTest, DropsAndCountsPointsInTrajectoryGaps) {
  // The trajectory's records, without those strictly between 1004 and 1006 s.
  std::vector<NavRecord> records;
  const Trajectory full = LoadTrajectory(manifest_.trajectory);
  for (const NavRecord& r : full.records()) {
    if (r.time_gps_sow <= 1004.0 + 1e-9 || r.time_gps_sow >= 1006.0 - 1e-9) records.push_back(r);
  }
  FakeLidarReader reader(997.5, 1007.5, 1000.0);  // 1000 .. 1010 s after the offset
  const Flight flight = LoadFlightFromReader(
      manifest_, Trajectory(records, manifest_.trajectory.path), reader, LoadFlightOptions());
  EXPECT_EQ(flight.stats.points_in_trajectory_gaps, 1999u);  // (1004, 1006) exclusive
  EXPECT_EQ(flight.points.size(), 10000u - 1999u);
  for (const LidarPoint& p : flight.points) {
    ASSERT_FALSE(p.time_gps_sow > 1004.0 + 1e-9 && p.time_gps_sow < 1006.0 - 1e-9);
  }
  EXPECT_THAT(flight.stats.BriefReport(), HasSubstr("1999 in its gaps"));
}

TEST_F(FlightTest, DecimationKeepsEveryNthPoint) {
  FakeLidarReader reader(997.5, 1007.5, 1000.0);
  LoadFlightOptions options;
  options.decimation = 3;
  const Flight flight = Load(reader, options);
  EXPECT_EQ(flight.points.size(), 3334u);  // ceil(10000 / 3)
  EXPECT_DOUBLE_EQ(flight.points[1].time_gps_sow, reader.TimeOf(3) + 2.5);
  EXPECT_EQ(flight.stats.points_decimated, 10000u - 3334u);
  EXPECT_EQ(flight.stats.final_decimation, 3u);
}

TEST_F(FlightTest, PointBudgetThinsUniformlyOverTheWholeFlight) {
  FakeLidarReader reader(997.5, 1007.5, 10000.0);  // 100 000 points
  LoadFlightOptions options;
  options.max_points = 7000;
  const Flight flight = Load(reader, options);
  const FlightLoadStats& s = flight.stats;
  EXPECT_TRUE(s.budget_applied);
  EXPECT_EQ(s.final_decimation, 16u);  // 100000 / 16 = 6250 <= 7000 < 12500
  EXPECT_EQ(flight.points.size(), 6250u);
  EXPECT_EQ(s.points_kept + s.points_decimated, 100000u);
  for (std::size_t j = 0; j < flight.points.size(); ++j) {
    ASSERT_DOUBLE_EQ(flight.points[j].time_gps_sow, reader.TimeOf(16 * j) + 2.5) << j;
  }
  EXPECT_GT(flight.points.back().time_gps_sow, 1009.99);
}

TEST_F(FlightTest, SortsOutOfOrderBatches) {
  FakeLidarReader reader(997.5, 1007.5, 1000.0, 500, /*shuffle_batches=*/true);
  const Flight flight = Load(reader);
  EXPECT_TRUE(flight.stats.had_to_sort);
  EXPECT_EQ(flight.points.size(), 10000u);
  EXPECT_TRUE(std::is_sorted(
      flight.points.begin(), flight.points.end(),
      [](const LidarPoint& a, const LidarPoint& b) { return a.time_gps_sow < b.time_gps_sow; }));
}

TEST_F(FlightTest, ReportsProgressAndCancels) {
  {
    FakeLidarReader reader(997.5, 1007.5, 1000.0);
    CancelAfter never(1 << 30);
    Load(reader, {}, &never);
    ASSERT_FALSE(never.fractions.empty());
    EXPECT_TRUE(std::is_sorted(never.fractions.begin(), never.fractions.end()));
    EXPECT_DOUBLE_EQ(never.fractions.back(), 1.0);
    EXPECT_EQ(never.stages.back(), "reading lidar.pcap");
  }
  FakeLidarReader reader(997.5, 1007.5, 1000.0);
  CancelAfter soon(3);
  EXPECT_THROW(Load(reader, {}, &soon), Cancelled);
}

TEST_F(FlightTest, NoPointInsideTheSpanIsAClearError) {
  FakeLidarReader reader(2000.0, 2001.0, 1000.0);
  try {
    Load(reader);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("lidar.pcap"), HasSubstr("[1000.000000, 1010.000000]"),
                                HasSubstr("[2002.500000, 2003.499000]"),
                                HasSubstr("time.lidar_time_offset_s"), HasSubstr("flight.yaml")));
  }
}

// The loader reserves from an early estimate of the point count and trims the excess: a
// large flight (2 million points, 48 MB) keeps at most 1/8 spare capacity. (Its speed is
// measured in benchmarks/flight_load_benchmark.cc.)
TEST_F(FlightTest, LoadKeepsThePointArrayTight) {
  FakeLidarReader reader(997.5, 1007.5, 2e5, 20000);
  const Flight flight = Load(reader);
  ASSERT_EQ(flight.points.size(), 2000000u);
  EXPECT_LE(flight.points.capacity(), flight.points.size() + flight.points.size() / 8 + 4096);
}

TEST_F(FlightTest, LoadsANovatelAsciiTrajectory) {
  {
    std::ofstream text(folder_ / "trajectory.txt");
    text << "GPSTime Latitude Longitude H-Ell Roll Pitch Heading\n";
    for (int i = 0; i <= 100; ++i) {
      text << 1000.0 + 0.1 * i << " 41.0 " << -8.0 + 1e-5 * i << " 100.0 0.5 1.5 90.0\n";
    }
  }
  std::ofstream(folder_ / "ascii.yaml")
      << "boresight_flight: 1\nlidar: {path: lidar.pcap, format: velodyne-pcap}\n"
         "trajectory: {path: trajectory.txt, format: novatel-ascii}\n";
  const FlightManifest manifest = LoadFlightManifest((folder_ / "ascii.yaml").string());
  const Trajectory trajectory = LoadTrajectory(manifest.trajectory);
  EXPECT_EQ(trajectory.size(), 101u);
  EXPECT_DOUBLE_EQ(trajectory.end_time(), 1010.0);
  EXPECT_NEAR(RadToDeg(trajectory.heading_rad(50)), 90.0, 1e-12);
  EXPECT_TRUE(trajectory.gaps().empty());
}

TEST_F(FlightTest, OptionsAreChecked) {
  LoadFlightOptions options;
  options.decimation = 0;
  EXPECT_THROW(options.Check(), Error);
  options = LoadFlightOptions();
  options.max_range_m = 0.1;
  EXPECT_THROW(options.Check(), Error);
  EXPECT_NO_THROW(LoadFlightOptions().Check());
  const LidarReaderOptions reader_options = LidarReaderOptionsFor(manifest_, LoadFlightOptions());
  EXPECT_EQ(reader_options.model, "VLP-16");
  EXPECT_EQ(reader_options.leap_seconds, 18);
}

}  // namespace
}  // namespace boresight
