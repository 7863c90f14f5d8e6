#include "core/lidar/pcd_sweeps.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "core/util/error.h"

namespace boresight {
namespace fs = std::filesystem;
namespace {

int FirstField(const std::vector<PointField>& fields, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    const int i = FindField(fields, name);
    if (i >= 0) return i;
  }
  return -1;
}

// The sweep's stamp from a file name such as "1635236489.468000000.pcd": false if the stem is
// not one number.
bool StampFromFileName(const fs::path& file, double* stamp_s) {
  const std::string stem = file.stem().string();
  if (stem.empty()) return false;
  char* end = nullptr;
  const double value = std::strtod(stem.c_str(), &end);
  if (end != stem.c_str() + stem.size() || !std::isfinite(value)) return false;
  *stamp_s = value;
  return true;
}

class PcdSweepsReader : public LidarReader {
 public:
  PcdSweepsReader(const std::string& path, const LidarReaderOptions& options)
      : path_(path), options_(options) {
    options.Check();
    ParseTimeSystem(options.time_system, &time_system_);
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
      for (const fs::directory_entry& entry : fs::directory_iterator(path, ec)) {
        if (entry.is_regular_file(ec) && entry.path().extension() == ".pcd") {
          files_.push_back(entry.path());
        }
      }
      if (ec) throw Error(FileErrorMessage(path, "cannot list the folder: " + ec.message()));
      std::sort(files_.begin(), files_.end());
      if (files_.empty()) {
        throw Error(FileErrorMessage(path,
                                     "the folder holds no .pcd files (lidar.format "
                                     "pcd-sweeps reads one sweep per .pcd file)"));
      }
    } else if (fs::is_regular_file(path, ec)) {
      files_.push_back(path);
    } else {
      throw Error(FileErrorMessage(path, "no such folder or PCD file"));
    }
    for (const fs::path& f : files_) total_bytes_ += fs::file_size(f, ec);
    stats_.sensor_model = "PCD sweeps";
    stats_.data_unit = "sweeps";
    stats_.time_source = "per-point field";
  }

  bool ReadBatch(LidarPoints* batch) override {
    batch->clear();
    while (batch->empty() && next_ < files_.size()) ReadSweep(files_[next_++], batch);
    if (!batch->empty()) {
      if (stats_.points == 0) stats_.first_time_gps_sow = batch->front().time_gps_sow;
      stats_.first_time_gps_sow = std::min(stats_.first_time_gps_sow, batch->front().time_gps_sow);
      stats_.last_time_gps_sow = std::max(stats_.last_time_gps_sow, batch->back().time_gps_sow);
      stats_.points += batch->size();
    }
    return !batch->empty();
  }

  double FractionRead() const override {
    return total_bytes_ == 0
               ? 1.0
               : static_cast<double>(stats_.bytes_read) / static_cast<double>(total_bytes_);
  }
  const LidarReadStats& stats() const override { return stats_; }

 private:
  void ReadSweep(const fs::path& file, LidarPoints* batch) {
    const std::string name = file.string();
    const PcdCloud cloud = ReadPcd(name);
    std::error_code ec;
    stats_.bytes_read += fs::file_size(file, ec);
    ++stats_.data_packets;  // sweeps
    const std::vector<PointField>& fields = cloud.header.fields;
    int xyz[3];
    for (int k = 0; k < 3; ++k) {
      const char* axis = k == 0 ? "x" : k == 1 ? "y" : "z";
      xyz[k] = FindField(fields, axis);
      if (xyz[k] < 0 || !IsFloating(fields[xyz[k]].type)) {
        throw Error(FileErrorMessage(name, std::string("the cloud has no float field '") + axis +
                                               "' (it has " + DescribeFields(fields) + ")"));
      }
    }
    PointTimeField time;
    std::string problem;
    if (!FindPointTimeField(fields, options_.time_field, &time, &problem)) {
      throw Error(FileErrorMessage(name, problem));
    }
    double stamp_s = 0.0;
    if (time.relative && !StampFromFileName(file, &stamp_s)) {
      throw Error(FileErrorMessage(
          name, "time field " + time.description +
                    " is relative to the sweep's stamp, which a PCD file does not carry: the "
                    "file name must be the stamp in seconds (e.g. 1635236489.468000000.pcd)"));
    }
    const int intensity = FirstField(fields, {"intensity", "reflectivity"});
    const int ring = FirstField(fields, {"ring", "laser_id"});
    if (stats_.notes.empty()) {
      stats_.notes = std::to_string(files_.size()) + " PCD files; time field " + time.description +
                     (time.relative ? " + the file name's stamp" : "") + ", " +
                     ToString(time_system_) + " time" +
                     (time_system_ == TimeSystem::kUnix
                          ? " + " + std::to_string(options_.leap_seconds) + " leap s"
                          : std::string());
    }
    const std::size_t n = static_cast<std::size_t>(cloud.header.points);
    const std::size_t first = batch->size();
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d p(cloud.Value(i, xyz[0]), cloud.Value(i, xyz[1]),
                              cloud.Value(i, xyz[2]));
      if (!p.allFinite()) continue;
      const double range = p.norm();
      if (range < options_.min_range_m || range > options_.max_range_m) continue;
      const double raw = cloud.Value(i, time.field);
      if (!std::isfinite(raw)) {
        throw Error(FileErrorMessage(
            name,
            "point " + std::to_string(i) + " has a non-finite time (" + time.description + ")"));
      }
      double t = raw * time.scale_to_s;
      if (!time.relative && time.scale_to_s == 1.0 && std::fabs(t) > 1e15) t *= 1e-9;  // ns
      if (time.relative) t += stamp_s;
      CheckPlausible(name, i, t, time);
      LidarPoint point;
      point.time_gps_sow = GpsSecondsOfWeek(t, time_system_, options_.leap_seconds);
      point.point_in_lidar_m = p.cast<float>();
      if (intensity >= 0) {
        const double v = cloud.Value(i, intensity);
        point.intensity = static_cast<std::uint8_t>(
            std::isfinite(v) ? std::lround(std::clamp(v, 0.0, 255.0)) : 0);
      }
      if (ring >= 0) {
        const double v = cloud.Value(i, ring);
        point.laser_id = static_cast<std::uint8_t>(
            std::isfinite(v) ? std::lround(std::clamp(v, 0.0, 255.0)) : 0);
      }
      batch->push_back(point);
    }
    const auto by_time = [](const LidarPoint& a, const LidarPoint& b) {
      return a.time_gps_sow < b.time_gps_sow;
    };
    const auto begin = batch->begin() + static_cast<std::ptrdiff_t>(first);
    if (!std::is_sorted(begin, batch->end(), by_time))
      std::stable_sort(begin, batch->end(), by_time);
  }

  // A Unix time before 1973 is a GPS second of week (or a relative time) and vice versa.
  void CheckPlausible(const std::string& name, std::size_t i, double t,
                      const PointTimeField& time) const {
    if (time_system_ == TimeSystem::kUnix && !(t > 1.0e8)) {
      throw Error(FileErrorMessage(
          name, "point " + std::to_string(i) + ": time " + std::to_string(t) + " s from " +
                    time.description +
                    " is not a Unix time (before 1973); if the sweeps hold GPS seconds of week "
                    "set lidar.time_system: gps-sow"));
    }
    if (time_system_ == TimeSystem::kGpsSow && !(t > -1.0 && t < 604800.0 + 3600.0)) {
      throw Error(FileErrorMessage(
          name, "point " + std::to_string(i) + ": time " + std::to_string(t) + " s from " +
                    time.description +
                    " is not a GPS second of week; if the sweeps hold Unix times set "
                    "lidar.time_system: unix"));
    }
  }

  std::string path_;
  LidarReaderOptions options_;
  TimeSystem time_system_ = TimeSystem::kUnix;
  std::vector<fs::path> files_;
  std::size_t next_ = 0;
  std::uint64_t total_bytes_ = 0;
  LidarReadStats stats_;
};

}  // namespace

std::unique_ptr<LidarReader> OpenPcdSweepsReader(const std::string& path,
                                                 const LidarReaderOptions& options) {
  return std::make_unique<PcdSweepsReader>(path, options);
}

void WritePcdSweep(const std::string& path, const LidarPoints& points, PcdData data,
                   TimeSystem time_system, int leap_seconds, int gps_week) {
  std::vector<PointField> fields = {
      {"x", ScalarType::kFloat32, 0, 1},   {"y", ScalarType::kFloat32, 0, 1},
      {"z", ScalarType::kFloat32, 0, 1},   {"intensity", ScalarType::kFloat32, 0, 1},
      {"ring", ScalarType::kUint16, 0, 1}, {"timestamp", ScalarType::kFloat64, 0, 1}};
  constexpr std::size_t kStep = 4 * 4 + 2 + 8;
  std::vector<std::uint8_t> records(points.size() * kStep);
  // Unix = GPS week start + sow - leap: the whole seconds first, one rounding at the end.
  const double week_start_unix_s =
      static_cast<double>(static_cast<std::int64_t>(gps_week) * 604800 + 315964800 - leap_seconds);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const LidarPoint& p = points[i];
    std::uint8_t* r = records.data() + i * kStep;
    for (int k = 0; k < 3; ++k) WriteScalar(p.point_in_lidar_m[k], ScalarType::kFloat32, r + 4 * k);
    WriteScalar(p.intensity, ScalarType::kFloat32, r + 12);
    WriteScalar(p.laser_id, ScalarType::kUint16, r + 16);
    const double t =
        time_system == TimeSystem::kUnix ? week_start_unix_s + p.time_gps_sow : p.time_gps_sow;
    WriteScalar(t, ScalarType::kFloat64, r + 18);
  }
  WritePcd(path, std::move(fields), records, points.size(), data);
}

}  // namespace boresight
