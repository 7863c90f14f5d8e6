// The streaming calibration (CalibrateFlightFile) against the in-memory one (LoadFlight +
// RunCalibration) on a small simulated flight: the same clouds, point counts and extrinsics;
// cancellation while reading; errors for bad files.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <vector>

#include "core/flight/flight.h"
#include "core/pipeline/pipeline.h"
#include "core/sim/simulator.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;

// The demo flight cut to its first two lines (A1 and A2), simulated once for all tests.
const std::string& DemoManifest() {
  static const std::string manifest = [] {
    SimulationOptions options = ScenarioOptions("demo");
    options.seed = 1;
    options.max_duration_s = 26.0;
    return SimulateFlight(options, "streaming-demo").manifest_path;
  }();
  return manifest;
}

PipelineOptions QuickOptions() {
  PipelineOptions options;
  options.max_outer_iterations = 2;
  options.line_cloud.voxel_size_m = 0.4;  // fewer kept points: a faster test
  options.planes.max_planes = 12;
  options.sampling.max_points_per_plane = 200;
  return options;
}

TEST(Streaming, SameCloudsAsTheInMemoryPath) {
  const Flight flight = LoadFlight(DemoManifest(), LoadFlightOptions());
  const PipelineOptions options = QuickOptions();
  const SegmentationResult segmentation = SegmentFlight(flight, options.segmentation);
  ASSERT_GE(segmentation.lines.size(), 2u) << segmentation.BriefReport();
  const std::vector<LineCloud> expected =
      BuildLineClouds(flight, segmentation.lines, options.line_cloud);

  const Flight header = LoadFlightWithoutPoints(DemoManifest(), LoadFlightOptions());
  EXPECT_TRUE(header.points.empty());
  Trajectory::Cursor cursor(header.trajectory);
  LineCloudBuilder builder(
      SegmentFlightLines(header.trajectory.records(), options.segmentation).lines,
      [&cursor](double t) { return cursor.LocalPoseAt(t); },
      header.manifest.initial_body_from_lidar.ToBodyFromLidar(), options.line_cloud);
  std::size_t peak_bytes = 0;
  const FlightLoadStats stats = StreamFlightPoints(
      header.manifest, header.trajectory, LoadFlightOptions(), [&](const LidarPoints& points) {
        builder.Add(points.data(), points.data() + points.size());
        peak_bytes = std::max(peak_bytes, builder.BytesUsed());
      });
  EXPECT_EQ(stats.points_read, flight.stats.points_read);
  EXPECT_EQ(stats.points_kept, flight.points.size());
  EXPECT_EQ(stats.points_before_trajectory, flight.stats.points_before_trajectory);
  EXPECT_EQ(stats.points_after_trajectory, flight.stats.points_after_trajectory);
  const std::vector<LineCloud> streamed = builder.Finish();
  ASSERT_EQ(streamed.size(), expected.size());
  std::size_t kept = 0;
  for (std::size_t l = 0; l < expected.size(); ++l) {
    EXPECT_EQ(streamed[l].line.id, expected[l].line.id);
    EXPECT_EQ(streamed[l].raw_point_count, expected[l].raw_point_count);
    EXPECT_EQ(streamed[l].line.point_count, segmentation.lines[l].point_count);
    ASSERT_EQ(streamed[l].points.size(), expected[l].points.size());
    for (std::size_t i = 0; i < expected[l].points.size(); ++i) {
      const PosedPoint& a = streamed[l].points[i];
      const PosedPoint& b = expected[l].points[i];
      ASSERT_EQ(a.point_in_lidar_m, b.point_in_lidar_m) << "line " << l << " point " << i;
      ASSERT_EQ(a.local_from_body_rotation, b.local_from_body_rotation);
      ASSERT_EQ(a.local_from_body_translation_m, b.local_from_body_translation_m);
      ASSERT_EQ(a.time_since_line_start_s, b.time_since_line_start_s);
    }
    kept += expected[l].points.size();
  }
  // Memory while streaming: the kept points, their times (8 bytes each), their voxel index
  // (17-34) and the unfilled part of the last chunk; never the raw points.
  const double bytes_per_kept_point = static_cast<double>(peak_bytes) / kept;
  std::cout << flight.points.size() << " raw points, " << kept << " kept, builder peak "
            << peak_bytes / 1048576.0 << " MiB (" << bytes_per_kept_point << " bytes per kept, "
            << static_cast<double>(peak_bytes) / flight.points.size() << " per raw point)\n";
  EXPECT_LT(bytes_per_kept_point, sizeof(PosedPoint) + 64.0);
}

TEST(Streaming, SameCalibrationAsTheInMemoryPath) {
  const PipelineOptions options = QuickOptions();
  const CalibrationResult in_memory =
      RunCalibration(LoadFlight(DemoManifest(), LoadFlightOptions()), options);
  const CalibrationResult streamed =
      CalibrateFlightFile(DemoManifest(), options, LoadFlightOptions());
  // Two lines only: the verdict may be "not determined", but it is the same verdict.
  EXPECT_EQ(streamed.usable, in_memory.usable);
  EXPECT_EQ(streamed.message, in_memory.message);
  ASSERT_FALSE(in_memory.history.empty()) << in_memory.message;
  std::cout << streamed.BriefReport();
  // Bit for bit: the estimate, the time offset, every covariance entry, the residuals.
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(streamed.estimate[i], in_memory.estimate[i]) << Extrinsics::ParameterName(i);
  }
  EXPECT_EQ(streamed.lidar_time_offset_s, in_memory.lidar_time_offset_s);
  for (int r = 0; r < in_memory.solve.covariance.rows(); ++r) {
    for (int c = 0; c < in_memory.solve.covariance.cols(); ++c) {
      const double a = streamed.solve.covariance(r, c), b = in_memory.solve.covariance(r, c);
      if (!(std::isnan(a) && std::isnan(b))) {
        EXPECT_EQ(a, b) << "covariance " << r << "," << c;
      }
    }
  }
  EXPECT_EQ(streamed.solve.residuals_after.rms_m, in_memory.solve.residuals_after.rms_m);
  EXPECT_EQ(streamed.history.size(), in_memory.history.size());
  EXPECT_EQ(streamed.solve.point_count, in_memory.solve.point_count);
  ASSERT_EQ(streamed.lines.size(), in_memory.lines.size());
  for (std::size_t l = 0; l < in_memory.lines.size(); ++l) {
    EXPECT_EQ(streamed.lines[l].id, in_memory.lines[l].id);
    EXPECT_EQ(streamed.lines[l].point_count, in_memory.lines[l].point_count);
  }
  ASSERT_EQ(streamed.inputs.size(), in_memory.inputs.size());
  for (std::size_t i = 0; i < in_memory.inputs.size(); ++i)
    EXPECT_EQ(streamed.inputs[i].sha256, in_memory.inputs[i].sha256);
  // Both checked the LiDAR clock against the recording's $GPRMC fixes, with the same result.
  EXPECT_NE(in_memory.lidar_clock_check.find("$GPRMC fixes"), std::string::npos)
      << in_memory.lidar_clock_check;
  EXPECT_EQ(streamed.lidar_clock_check, in_memory.lidar_clock_check);
  // Stage times with their peak memory.
  std::vector<std::string> stages;
  for (const StageTiming& t : streamed.timings) {
    stages.push_back(t.stage);
    EXPECT_GT(t.peak_rss_bytes, 0u) << t.stage;
  }
  std::vector<std::string> expected_stages = {
      "read trajectory", "segment lines", "build line clouds", "detect planes",
      "associate",       "solve",         "information floor", "report"};
  // The repeatability check runs on a usable result only.
  if (streamed.usable) expected_stages.insert(expected_stages.end() - 1, "split test");
  EXPECT_EQ(stages, expected_stages);
  // The information floor counts every point on the planes, the same in both paths.
  ASSERT_TRUE(streamed.information_floor.computed);
  EXPECT_GT(streamed.information_floor.points, streamed.solve.point_count);
  EXPECT_EQ(streamed.information_floor.points, in_memory.information_floor.points);
  // The simulated INS has white noise only and its manifest says so
  // (trajectory.position_error_sigma_m: 0): no trajectory correction, though on by default.
  EXPECT_TRUE(PipelineOptions().solver.trajectory_correction);
  EXPECT_FALSE(streamed.options.solver.trajectory_correction);
  EXPECT_FALSE(in_memory.options.solver.trajectory_correction);
  for (const StageTiming& t : in_memory.timings) EXPECT_GT(t.peak_rss_bytes, 0u) << t.stage;
}

// Cancels at the first progress report of the LiDAR read and remembers when.
class CancelWhileReading : public CalibrationObserver {
 public:
  void Update(const std::string& stage, double fraction) override {
    if (stage.rfind("reading lidar", 0) == 0 && fraction > 0 && !cancel_) {
      requested_at_ = std::chrono::steady_clock::now();
      cancel_ = true;
    }
  }
  bool IsCancelRequested() const override { return cancel_; }
  std::chrono::steady_clock::time_point requested_at_;

 private:
  std::atomic<bool> cancel_{false};
};

// One thread everywhere (posing, plane detection, the information floor) gives the bits of
// one per core: the estimate, every sigma, the floor.
TEST(Streaming, OneThreadGivesTheSameBits) {
  PipelineOptions options = QuickOptions();
  const CalibrationResult all_cores = CalibrateFlightFile(DemoManifest(), options, {});
  options.planes.threads = 1;
  options.line_cloud.threads = 1;
  const CalibrationResult one = CalibrateFlightFile(DemoManifest(), options, {});
  ASSERT_FALSE(one.history.empty()) << one.message;
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(one.estimate[i], all_cores.estimate[i]) << Extrinsics::ParameterName(i);
    EXPECT_EQ(one.solve.Sigma()[i], all_cores.solve.Sigma()[i]) << Extrinsics::ParameterName(i);
  }
  EXPECT_EQ(one.lidar_time_offset_s, all_cores.lidar_time_offset_s);
  ASSERT_TRUE(one.information_floor.computed);
  EXPECT_GT(one.information_floor.points, 0u);
  EXPECT_EQ(one.information_floor.points, all_cores.information_floor.points);
  for (int i = 0; i < kSolverParameterCount; ++i) {
    const double a = one.information_floor.sigma[i], b = all_cores.information_floor.sigma[i];
    if (!(std::isnan(a) && std::isnan(b))) {
      EXPECT_EQ(a, b) << i;
    }
  }
}

// The stages' peaks leave the process's own peak alone (a whole-process measurement, such as
// /usr/bin/time's, must see the run's peak): a peak set before the run, well above what the
// run needs, is still there after it, and no stage reports more than the process's peak.
TEST(Streaming, StagePeaksLeaveTheProcesssPeakAlone) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's allocator keeps freed memory and its shadow resident";
#endif
  const std::string manifest = DemoManifest();  // simulated before the peak is set
  const std::uint64_t resident = ResidentBytes();
  ASSERT_GT(resident, 0u);
  {
    // Above anything this test's small run holds, touched page by page, then given back.
    std::vector<char> ballast(resident + (std::size_t{512} << 20));
    for (std::size_t i = 0; i < ballast.size(); i += 4096) ballast[i] = 1;
  }
  const std::uint64_t peak_before = PeakRssBytes();
  ASSERT_GT(peak_before, resident + (std::size_t{500} << 20));
  ASSERT_LT(ResidentBytes(), peak_before - (std::size_t{400} << 20));
  const CalibrationResult result = CalibrateFlightFile(manifest, QuickOptions(), {});
  EXPECT_GE(PeakRssBytes(), peak_before);
  for (const StageTiming& t : result.timings) {
    EXPECT_GT(t.peak_rss_bytes, 0u) << t.stage;
    EXPECT_LE(t.peak_rss_bytes, PeakRssBytes()) << t.stage;
    EXPECT_LT(t.peak_rss_bytes, peak_before) << t.stage << ": the run never needed the ballast";
  }
}

TEST(Streaming, CancelStopsWithinASecond) {
  CancelWhileReading observer;
  EXPECT_THROW(
      CalibrateFlightFile(DemoManifest(), QuickOptions(), LoadFlightOptions(), {}, &observer),
      Cancelled);
  ASSERT_TRUE(observer.IsCancelRequested());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - observer.requested_at_)
          .count();
  EXPECT_LT(seconds, 1.0);
}

// A copy of the demo flight whose pcap is replaced by `bytes`.
std::string FlightWithPcap(const std::string& name, const std::string& bytes) {
  const fs::path source = fs::path(DemoManifest()).parent_path();
  const fs::path dir = fs::path("streaming-bad") / name;
  fs::create_directories(dir);
  for (const char* f : {"flight.yaml", "trajectory.out"}) {
    fs::copy_file(source / f, dir / f, fs::copy_options::overwrite_existing);
  }
  std::ofstream(dir / "lidar.pcap", std::ios::binary) << bytes;
  return (dir / "flight.yaml").string();
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Streaming, BadFilesGiveTheInMemoryPathsErrors) {
  const std::string pcap =
      ReadWholeFile((fs::path(DemoManifest()).parent_path() / "lidar.pcap").string());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"garbage", std::string(4096, 'x')},
      {"truncated", pcap.substr(0, pcap.size() / 2 + 7)},
      {"empty", pcap.substr(0, 24)}};
  for (const auto& [name, bytes] : cases) {
    const std::string manifest = FlightWithPcap(name, bytes);
    const std::string streamed =
        ErrorOf([&] { CalibrateFlightFile(manifest, QuickOptions(), LoadFlightOptions()); });
    const std::string in_memory = ErrorOf([&] { LoadFlight(manifest, LoadFlightOptions()); });
    EXPECT_FALSE(streamed.empty()) << name;
    EXPECT_EQ(streamed, in_memory) << name;
    EXPECT_NE(streamed.find("lidar.pcap"), std::string::npos) << streamed;
  }
  // A missing trajectory.
  const std::string manifest = FlightWithPcap("no-trajectory", pcap.substr(0, 24));
  fs::remove(fs::path(manifest).parent_path() / "trajectory.out");
  const std::string error =
      ErrorOf([&] { CalibrateFlightFile(manifest, QuickOptions(), LoadFlightOptions()); });
  EXPECT_NE(error.find("trajectory.out"), std::string::npos) << error;
  // The point budget belongs to the in-memory load.
  LoadFlightOptions budget;
  budget.max_points = 1000;
  EXPECT_THROW(CalibrateFlightFile(DemoManifest(), QuickOptions(), budget), Error);
}

}  // namespace
}  // namespace boresight
