// The LAS round trip on a simulated flight: `export` of the pcap flight with its initial
// extrinsics gives the LAS strips processing software would deliver (WriteLasFlight, lines and
// turns); that LAS flight, inverse-georeferenced, gives back the pcap flight's points (same
// count and times, sensor-frame coordinates within the LAS scale, the same laser ids). The exported
// files read back by our reader and, for PCD / PLY, by a decoder of their headers written here; an
// interrupted export leaves only complete files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/flight/flight.h"
#include "core/flight/las_reader.h"
#include "core/geometry/crs.h"
#include "core/pipeline/pipeline.h"
#include "core/pipeline/point_export.h"
#include "core/sim/simulator.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The demo flight cut to its first two lines, simulated once.
const std::string& DemoManifest() {
  static const std::string manifest = [] {
    SimulationOptions options = ScenarioOptions("demo");
    options.seed = 1;
    options.max_duration_s = 26.0;
    return SimulateFlight(options, "las-export-demo").manifest_path;
  }();
  return manifest;
}

// Its LAS strips and their manifest, written once.
const std::string& LasManifest() {
  static const std::string manifest = [] {
    const std::string path = fs::absolute("las-export-demo/flight_las.yaml").string();
    WriteLasFlight(DemoManifest(), "las-export-demo/las", path);
    return path;
  }();
  return manifest;
}

void SortByTime(LidarPoints* points) {
  std::sort(points->begin(), points->end(), [](const LidarPoint& a, const LidarPoint& b) {
    return a.time_gps_sow < b.time_gps_sow ||
           (a.time_gps_sow == b.time_gps_sow && a.laser_id < b.laser_id);
  });
}

TEST(LasRoundTrip, InverseGeoreferencingGivesBackThePcapPoints) {
  const Flight pcap = LoadFlight(DemoManifest(), LoadFlightOptions());
  LoadFlightOptions wide;  // the pcap load's range filter already applied
  wide.min_range_m = 0.0;
  wide.max_range_m = 1e4;
  const Flight las = LoadFlight(LasManifest(), wide);
  EXPECT_EQ(las.manifest.lidar.format, "las");
  EXPECT_EQ(las.manifest.lidar.model, pcap.manifest.lidar.model);
  EXPECT_GE(las.manifest.lidar.paths.size(), 4u);  // 2 lines, 3 turns (before, between, after)
  // The strips hold the lines and the turns between them: every point of the pcap flight.
  LidarPoints expected = pcap.points;
  LidarPoints got = las.points;
  SortByTime(&expected);
  SortByTime(&got);
  ASSERT_GT(expected.size(), 100000u);
  ASSERT_EQ(got.size(), expected.size());
  double max_error_m = 0.0;
  std::size_t laser_mismatches = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].time_gps_sow, expected[i].time_gps_sow) << i;
    max_error_m = std::max<double>(
        max_error_m,
        (got[i].point_in_lidar_m - expected[i].point_in_lidar_m).cwiseAbs().maxCoeff());
    if (got[i].laser_id != expected[i].laser_id) ++laser_mismatches;
  }
  EXPECT_LT(max_error_m, 1e-3);  // the LAS scale: 1 mm
  EXPECT_EQ(laser_mismatches, 0u);
  std::printf("%zu points; max sensor-frame difference %.3f mm\n%s\n", got.size(),
              max_error_m * 1e3, las.stats.lidar.BriefReport().c_str());
}

// Every exported file read back: point source id = line, times inside the line, the
// coordinates those of the georeferencing chain (ECEF of the LAS point = local -> ECEF of
// the georeferenced pcap point), in the CRS stated.
TEST(LasExport, FilesPerLineInTheStatedCrs) {
  const Flight pcap = LoadFlight(DemoManifest(), LoadFlightOptions());
  ExportOptions options;
  options.out_dir = "las-export-demo/ecef";
  options.epsg = 4978;
  const ExportResult result = ExportFlight(DemoManifest(), pcap.manifest.initial_body_from_lidar,
                                           pcap.manifest.lidar_time_offset_s, options);
  ASSERT_GE(result.files.size(), 2u);
  EXPECT_EQ(result.crs.epsg(), 4978);
  const Rigid3d body_from_lidar = pcap.manifest.initial_body_from_lidar.ToBodyFromLidar();
  std::uint64_t total = 0;
  for (const ExportedFile& f : result.files) {
    LasHeader header;
    const std::vector<LasPoint> points = ReadLasPoints(f.path, &header);
    EXPECT_EQ(header.crs_epsg, 4978);
    EXPECT_EQ(header.point_count, f.points);
    total += points.size();
    // Spot checks: the pcap point with the same time, georeferenced here.
    for (std::size_t i = 0; i < points.size(); i += points.size() / 50 + 1) {
      EXPECT_EQ(points[i].point_source_id, f.line_id);
      const auto it =
          std::lower_bound(pcap.points.begin(), pcap.points.end(), points[i].gps_time,
                           [](const LidarPoint& p, double t) { return p.time_gps_sow < t; });
      ASSERT_NE(it, pcap.points.end());
      ASSERT_EQ(it->time_gps_sow, points[i].gps_time);
      const Eigen::Vector3d local = pcap.trajectory.LocalFromBodyAt(it->time_gps_sow) *
                                    (body_from_lidar * it->point_in_lidar_m.cast<double>());
      const Eigen::Vector3d ecef = pcap.trajectory.frame().EcefFromLocal(local);
      EXPECT_LT((ecef - points[i].position).cwiseAbs().maxCoeff(), 0.5e-3 + 1e-9);
    }
  }
  EXPECT_EQ(total, result.points_written);
  EXPECT_EQ(result.points_written + result.points_outside_lines + result.points_late,
            result.load.points_kept);
  EXPECT_EQ(result.points_late, 0u);
}

template <typename T>
T At(const std::string& bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

// PCD and PLY hold the same points as the LAS files (double coordinates: within the LAS
// file's 0.5 mm rounding), with the point counts their headers announce.
TEST(LasExport, PcdAndPlyHoldTheSamePoints) {
  const FlightManifest m = LoadFlightManifest(DemoManifest());
  ExportOptions options;
  options.out_dir = "las-export-demo/utm";
  const ExportResult las = ExportFlight(DemoManifest(), m.initial_body_from_lidar, 0.0, options);
  for (const std::string format : {"pcd", "ply"}) {
    options.format = format;
    options.out_dir = "las-export-demo/" + format;
    const ExportResult other =
        ExportFlight(DemoManifest(), m.initial_body_from_lidar, 0.0, options);
    ASSERT_EQ(other.files.size(), las.files.size());
    for (std::size_t k = 0; k < las.files.size(); ++k) {
      const std::string bytes = ReadWholeFile(other.files[k].path);
      const std::string count = std::to_string(other.files[k].points);
      const std::string marker = format == "pcd" ? "DATA binary\n" : "end_header\n";
      const std::size_t data = bytes.find(marker) + marker.size();
      const std::string header = bytes.substr(0, data);
      EXPECT_THAT(header, HasSubstr(format == "pcd" ? "POINTS " : "element vertex "));
      EXPECT_THAT(header, HasSubstr("UTM zone"));
      EXPECT_EQ(std::stoull(header.substr(header.find(format == "pcd" ? "POINTS " : "vertex ") +
                                          (format == "pcd" ? 7 : 7))),
                other.files[k].points);
      ASSERT_EQ(bytes.size(), data + 40 * other.files[k].points) << count;
      const std::vector<LasPoint> reference = ReadLasPoints(las.files[k].path);
      ASSERT_EQ(reference.size(), other.files[k].points);
      for (std::size_t i = 0; i < reference.size(); i += 997) {
        const std::size_t r = data + 40 * i;
        for (int a = 0; a < 3; ++a) {
          EXPECT_NEAR(At<double>(bytes, r + 8 * a), reference[i].position[a], 0.5e-3 + 1e-9);
        }
        EXPECT_EQ(At<double>(bytes, r + 26), reference[i].gps_time);
        EXPECT_EQ(At<std::uint16_t>(bytes, r + 38), las.files[k].line_id);
      }
    }
  }
}

// Cancelled part-way: the lines completed before are whole files, the others absent, and no
// temporary file is left.
TEST(LasExport, InterruptedExportLeavesOnlyCompleteFiles) {
  class CancelLate : public ProgressSink {
   public:
    void Update(const std::string&, double fraction) override {
      if (fraction > 0.8) cancel_ = true;
    }
    bool IsCancelRequested() const override { return cancel_; }

   private:
    bool cancel_ = false;
  } progress;
  const FlightManifest m = LoadFlightManifest(DemoManifest());
  ExportOptions options;
  options.out_dir = "las-export-demo/interrupted";
  fs::remove_all(options.out_dir);
  EXPECT_THROW(ExportFlight(DemoManifest(), m.initial_body_from_lidar, 0.0, options, &progress),
               Cancelled);
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(options.out_dir)) {
    const std::string name = entry.path().filename().string();
    EXPECT_NE(name.front(), '.') << "temporary file left: " << name;
    LasHeader header;
    EXPECT_NO_THROW(ReadLasPoints(entry.path().string(), &header)) << name;
    EXPECT_GT(header.point_count, 0u);
    ++files;
  }
  EXPECT_GE(files, 1u);  // the first line completed before 80 % of the flight
  std::printf("%zu complete files after the interruption\n", files);
}

}  // namespace
}  // namespace boresight
