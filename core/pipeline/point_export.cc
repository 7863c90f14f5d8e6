#include "core/pipeline/point_export.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>

#include "core/flight/las_writer.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;

// A line's file completes once the stream is this far past the line's end (the readers
// deliver in time order up to a packet's worth of dual returns).
constexpr double kLineCompleteLagS = 1.0;

// One output file of points in the output CRS.
class PointFileWriter {
 public:
  virtual ~PointFileWriter() = default;
  virtual void Write(const LasPoint& point) = 0;
  virtual void Commit() = 0;
  virtual std::uint64_t points() const = 0;
};

class LasPointFileWriter : public PointFileWriter {
 public:
  LasPointFileWriter(const std::string& path, const LasWriteOptions& options)
      : writer_(path, options) {}
  void Write(const LasPoint& point) override { writer_.Write(point); }
  void Commit() override { writer_.Commit(); }
  std::uint64_t points() const override { return writer_.points(); }

 private:
  LasWriter writer_;
};

// PCD and PLY: a text header with a fixed-width point count (completed at the end), then
// packed little-endian records x y z (f64), intensity (u16), gps_time (f64), scan_angle
// (f32), line (u16): 40 bytes.
class BinaryPointFileWriter : public PointFileWriter {
 public:
  static constexpr std::size_t kRecordBytes = 8 * 3 + 2 + 8 + 4 + 2;

  BinaryPointFileWriter(const std::string& path, bool pcd, const Crs& crs)
      : file_(path), pcd_(pcd), crs_(crs) {
    const std::string header = Header(0);
    file_.Write(header.data(), header.size());
    records_.reserve(kRecordBytes * 32768);
  }
  void Write(const LasPoint& p) override {
    char r[kRecordBytes];
    std::memcpy(r, p.position.data(), 24);
    std::memcpy(r + 24, &p.intensity, 2);
    std::memcpy(r + 26, &p.gps_time, 8);
    std::memcpy(r + 34, &p.scan_angle_deg, 4);
    std::memcpy(r + 38, &p.point_source_id, 2);
    records_.insert(records_.end(), r, r + kRecordBytes);
    ++count_;
    if (records_.size() >= kRecordBytes * 32768) Flush();
  }
  void Commit() override {
    Flush();
    const std::string header = Header(count_);
    file_.WriteAt(0, header.data(), header.size());
    file_.Commit();
  }
  std::uint64_t points() const override { return count_; }

 private:
  void Flush() {
    file_.Write(records_.data(), records_.size());
    records_.clear();
  }
  // The same length whatever the count (10 digits).
  std::string Header(std::uint64_t count) const {
    char n[16];
    std::snprintf(n, sizeof(n), "%010llu", static_cast<unsigned long long>(count));
    if (pcd_) {
      return std::string("# .PCD v0.7 - Point Cloud Data file format; CRS ") + crs_.Name() +
             "\nVERSION 0.7\nFIELDS x y z intensity gps_time scan_angle line\n"
             "SIZE 8 8 8 2 8 4 2\nTYPE F F F U F F U\nCOUNT 1 1 1 1 1 1 1\nWIDTH " +
             n + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA binary\n";
    }
    return std::string("ply\nformat binary_little_endian 1.0\ncomment crs ") + crs_.Name() +
           "\nelement vertex " + n +
           "\nproperty double x\nproperty double y\nproperty double z\nproperty ushort "
           "intensity\nproperty double gps_time\nproperty float scan_angle\nproperty ushort "
           "line\nend_header\n";
  }

  AtomicFileStream file_;
  bool pcd_;
  Crs crs_;
  std::vector<char> records_;
  std::uint64_t count_ = 0;
};

}  // namespace

void ExportOptions::Check() const {
  Require(!out_dir.empty(), "export: no output folder");
  Require(format == "las" || format == "pcd" || format == "ply",
          "export format: '" + format + "' is not one of las, pcd, ply");
  Require(epsg == 0 || Crs::IsSupportedEpsg(epsg),
          "export CRS: EPSG:" + std::to_string(epsg) +
              " is not supported (WGS 84 UTM EPSG:326zz/327zz, geographic 4326/4979, ECEF 4978)");
  load.Check();
  Require(load.max_points == 0, "export: a point budget is not available (use decimation)");
  segmentation.Check();
}

std::string ExportResult::BriefReport() const {
  std::string text = "exported " + std::to_string(points_written) + " points in " +
                     std::to_string(files.size()) + " files (" + crs.Name() + "); " +
                     std::to_string(points_outside_lines) + " points outside the lines";
  if (points_late > 0) text += ", " + std::to_string(points_late) + " late (not written)";
  char rate[96];
  std::snprintf(rate, sizeof(rate), "; %.2f s, %.2f million points/s read", seconds,
                seconds > 0 ? static_cast<double>(load.points_read) / seconds / 1e6 : 0.0);
  return text + rate;
}

ExportResult ExportFlight(const std::string& manifest_path, const Extrinsics& body_from_lidar,
                          double lidar_time_offset_s, const ExportOptions& options,
                          ProgressSink* progress) {
  options.Check();
  Require(std::isfinite(lidar_time_offset_s), "export: the LiDAR time offset must be finite");
  for (int i = 0; i < 6; ++i) {
    Require(std::isfinite(body_from_lidar[i]),
            std::string("export: extrinsic ") + Extrinsics::ParameterName(i) + " is not finite");
  }
  const auto start = std::chrono::steady_clock::now();
  Flight flight = LoadFlightWithoutPoints(manifest_path, options.load, progress);
  flight.manifest.lidar_time_offset_s = lidar_time_offset_s;
  const Trajectory& trajectory = flight.trajectory;
  const std::vector<FlightLine> lines =
      SegmentFlightLines(trajectory.records(), options.segmentation).lines;
  if (lines.empty()) {
    throw Error(
        FileErrorMessage(trajectory.source_name(), "the trajectory has no flight line to export"));
  }
  ExportResult result;
  result.crs =
      options.epsg != 0 ? Crs::FromEpsg(options.epsg) : Crs::UtmFor(trajectory.frame().origin());
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) {
    throw Error(FileErrorMessage(options.out_dir, "cannot create the folder: " + ec.message()));
  }
  std::vector<double> begins;
  for (const FlightLine& line : lines) begins.push_back(line.begin_time_gps_sow);

  const Rigid3d body_from_lidar_transform = body_from_lidar.ToBodyFromLidar();
  const LocalTangentFrame& frame = trajectory.frame();
  Trajectory::Cursor cursor(trajectory);
  CachedSmoothMap crs_from_local = CrsFromLocalMap(frame, result.crs);
  // Segments in time order: turn g (before line g; with include_turns) is 2g, line k is
  // 2k + 1, the turn after the last line 2n.
  const std::size_t n = lines.size();
  const std::size_t segments = 2 * n + 1;
  auto segment_id = [&](std::size_t s) {
    return s % 2 == 1 ? lines[s / 2].id : kTurnIdBase + static_cast<int>(s / 2);
  };
  auto segment_end = [&](std::size_t s) {
    if (s % 2 == 1) return lines[s / 2].end_time_gps_sow;
    return s / 2 < n ? lines[s / 2].begin_time_gps_sow : std::numeric_limits<double>::infinity();
  };
  std::map<std::size_t, std::unique_ptr<PointFileWriter>> open;  // by segment
  std::vector<bool> completed(segments, false);
  LasWriteOptions las_options;
  las_options.crs = result.crs;
  if (result.crs.kind() == Crs::Kind::kGeographic) {
    las_options.scale = Eigen::Vector3d(1e-9, 1e-9, 1e-3);
  }
  const std::string extension = "." + options.format;
  auto file_name = [&](std::size_t s) {
    char name[32];
    if (s % 2 == 1) {
      std::snprintf(name, sizeof(name), "line_%02d", lines[s / 2].id);
    } else {
      std::snprintf(name, sizeof(name), "turn_%02d", static_cast<int>(s / 2));
    }
    return (fs::path(options.out_dir) / (name + extension)).string();
  };
  auto writer_of = [&](std::size_t s) -> PointFileWriter& {
    auto it = open.find(s);
    if (it != open.end()) return *it->second;
    std::unique_ptr<PointFileWriter> writer;
    if (options.format == "las") {
      LasWriteOptions o = las_options;
      o.file_source_id = static_cast<std::uint16_t>(segment_id(s));
      writer = std::make_unique<LasPointFileWriter>(file_name(s), o);
    } else {
      writer = std::make_unique<BinaryPointFileWriter>(file_name(s), options.format == "pcd",
                                                       result.crs);
    }
    return *open.emplace(s, std::move(writer)).first->second;
  };
  auto complete = [&](std::size_t s) {
    completed[s] = true;
    auto it = open.find(s);
    if (it == open.end()) return;
    it->second->Commit();
    result.files.push_back({segment_id(s), file_name(s), it->second->points()});
    result.points_written += it->second->points();
    open.erase(it);
  };

  LasPoint out;
  out.return_number = 1;
  out.number_of_returns = 1;
  auto write_batch = [&](const LidarPoints& points) {
    double earliest = points.front().time_gps_sow;
    for (const LidarPoint& p : points) {
      earliest = std::min(earliest, p.time_gps_sow);
      const double t = p.time_gps_sow;  // on the trajectory's base (offset applied)
      const std::size_t after = static_cast<std::size_t>(
          std::upper_bound(begins.begin(), begins.end(), t) - begins.begin());
      std::size_t s = 2 * after - 1;  // line after - 1
      if (after == 0 || t > lines[after - 1].end_time_gps_sow) {
        if (!options.include_turns) {
          ++result.points_outside_lines;
          continue;
        }
        s = 2 * after;  // the turn before line `after`
      }
      if (completed[s]) {
        ++result.points_late;
        continue;
      }
      const Eigen::Vector3d body = body_from_lidar_transform * p.point_in_lidar_m.cast<double>();
      const Eigen::Vector3d local = cursor.LocalFromBodyAt(t) * body;
      out.position = crs_from_local(local);
      out.gps_time = t;
      out.intensity = static_cast<std::uint16_t>(p.intensity << 8);
      out.scan_angle_deg = static_cast<float>(RadToDeg(std::atan2(body.y(), body.z())));
      out.point_source_id = static_cast<std::uint16_t>(segment_id(s));
      out.return_number = static_cast<std::uint8_t>(p.return_index + 1);
      out.number_of_returns = out.return_number;
      writer_of(s).Write(out);
    }
    // Segments the stream has left behind are complete.
    for (std::size_t s = 0; s < segments; ++s) {
      if (!completed[s] && segment_end(s) < earliest - kLineCompleteLagS) complete(s);
    }
  };
  // The reader decodes on this thread while a worker georeferences and writes (the two take
  // about the same time). Cancelled or a reader's Error: the open writers remove their files.
  result.load =
      StreamFlightPointsOnWorker(flight.manifest, trajectory, options.load, write_batch, progress);
  for (std::size_t s = 0; s < segments; ++s) complete(s);
  std::sort(result.files.begin(), result.files.end(),
            [](const ExportedFile& a, const ExportedFile& b) { return a.path < b.path; });
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

ExportResult WriteLasFlight(const std::string& manifest_path, const std::string& out_dir,
                            const std::string& las_manifest_path, ProgressSink* progress) {
  const FlightManifest source = LoadFlightManifest(manifest_path);
  ExportOptions options;
  options.out_dir = out_dir;
  options.include_turns = true;
  ExportResult result = ExportFlight(manifest_path, source.initial_body_from_lidar,
                                     source.lidar_time_offset_s, options, progress);
  if (result.files.empty()) {
    throw Error(FileErrorMessage(manifest_path, "no flight line has LiDAR points to write"));
  }
  FlightManifest las = source;
  las.manifest_path.clear();  // every path below is absolute
  las.name = source.name + " (LAS strips)";
  las.lidar.format = "las";
  las.lidar.calibration_xml.clear();
  las.lidar.paths.clear();
  for (const ExportedFile& f : result.files) {
    las.lidar.paths.push_back(fs::absolute(f.path).lexically_normal().string());
  }
  las.lidar.path = las.lidar.paths.front();
  las.production_body_from_lidar = source.initial_body_from_lidar;
  las.production_lidar_time_offset_s = 0.0;  // the strips' times are trajectory times
  las.lidar_time_offset_s = 0.0;
  SaveFlightManifest(las, las_manifest_path);
  return result;
}

}  // namespace boresight
