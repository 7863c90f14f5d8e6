// LoadFlight end to end on a real Velodyne capture (MRPT's VLP-16 sample with $GPRMC
// position packets) read through OpenLidarReader, with a synthetic SBET placed over the
// middle of its time span.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/flight/flight.h"
#include "core/nav/sbet.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kPcap =
    std::string(BORESIGHT_REAL_DATA_DIR) + "/mrpt-velodyne/sample_velodyne_vlp16_gps.pcap";

TEST(FlightRealPcapTest, LoadsAManifestWithARealCapture) {
  LidarReaderOptions reader_options;
  reader_options.model = "VLP-16";
  std::vector<double> times;
  {
    std::unique_ptr<LidarReader> reader = OpenLidarReader(kPcap, reader_options);
    LidarPoints batch;
    while (reader->ReadBatch(&batch)) {
      for (const LidarPoint& p : batch) times.push_back(p.time_gps_sow);
    }
  }
  ASSERT_GT(times.size(), 10000u);
  std::sort(times.begin(), times.end());
  const double offset = 0.5;
  const double duration = times.back() - times.front();
  const double start = times.front() + offset + 0.3 * duration;
  const double end = times.front() + offset + 0.7 * duration;

  const fs::path folder = fs::absolute("real_pcap_case");
  fs::create_directories(folder);
  std::vector<NavRecord> records;
  for (double t = start; t <= end + 1e-9; t += 0.005) {
    NavRecord r;
    r.time_gps_sow = t;
    r.position = Geodetic{DegToRad(36.829), DegToRad(-2.4076), 60.0};  // Almeria, as in its NMEA
    records.push_back(r);
  }
  const double trajectory_end = records.back().time_gps_sow;
  WriteSbet((folder / "sbet.out").string(), records);
  FlightManifest manifest;
  manifest.name = "mrpt vlp16";
  manifest.lidar.path = kPcap;
  manifest.trajectory.path = (folder / "sbet.out").string();
  manifest.lidar_time_offset_s = offset;
  const std::string manifest_path = (folder / "flight.yaml").string();
  SaveFlightManifest(manifest, manifest_path);

  CancelFlag progress;
  const Flight flight = LoadFlight(manifest_path, LoadFlightOptions(), &progress);
  std::uint64_t before = 0, after = 0, inside = 0;
  for (double t : times) {
    const double shifted = t + offset;
    if (shifted < start) {
      ++before;
    } else if (shifted > trajectory_end) {
      ++after;
    } else {
      ++inside;
    }
  }
  EXPECT_EQ(flight.stats.points_read, times.size());
  EXPECT_EQ(flight.stats.points_before_trajectory, before);
  EXPECT_EQ(flight.stats.points_after_trajectory, after);
  EXPECT_EQ(flight.points.size(), inside);
  EXPECT_GT(inside, times.size() / 4);
  EXPECT_TRUE(std::is_sorted(
      flight.points.begin(), flight.points.end(),
      [](const LidarPoint& a, const LidarPoint& b) { return a.time_gps_sow < b.time_gps_sow; }));
  EXPECT_EQ(flight.manifest.lidar.path, fs::path(kPcap).lexically_normal().string());
  EXPECT_THAT(flight.stats.BriefReport(), HasSubstr("outside the trajectory"));
  std::printf("%s\n", flight.stats.BriefReport().c_str());

  CancelFlag cancelled;
  cancelled.Cancel();
  EXPECT_THROW(LoadFlight(manifest_path, LoadFlightOptions(), &cancelled), Cancelled);
}

}  // namespace
}  // namespace boresight
