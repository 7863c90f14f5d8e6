#include "core/flight/las_lidar_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/lidar/velodyne_packet.h"
#include "core/util/error.h"

namespace boresight {
namespace {

constexpr double kSecondsPerWeek = 604800.0;
constexpr double kAdjustedStandardOffsetS = 1e9;  // adjusted standard GPS time = GPS time - 1e9
constexpr std::size_t kPointsPerBatch = 65536;

std::string FormatTime(double t) {
  char text[48];
  std::snprintf(text, sizeof(text), "%.6f", t);
  return text;
}

// GPS seconds of week of a LAS time.
double SecondsOfWeek(double las_time, bool adjusted_standard) {
  if (!adjusted_standard) return las_time;
  const double t = std::fmod(las_time + kAdjustedStandardOffsetS, kSecondsPerWeek);
  return t < 0 ? t + kSecondsPerWeek : t;
}

std::string SpanOf(const Trajectory& trajectory) {
  return "[" + FormatTime(trajectory.start_time()) + ", " + FormatTime(trajectory.end_time()) +
         "] s of " + trajectory.source_name();
}

}  // namespace

struct LasLidarReader::Strip {
  std::string path;
  std::unique_ptr<LasReader> reader;
  Crs crs;
  std::unique_ptr<CachedSmoothMap> local_from_file;
  bool adjusted_standard = false;
  double first_time_gps_sow = 0.0;
};

std::string InverseGeoreferencingStats::BriefReport() const {
  char text[512];
  if (points == 0) return "inverse georeferencing: no points";
  int n = std::snprintf(text, sizeof(text),
                        "inverse georeferencing: %llu points, sensor-frame range %.2f / %.2f / "
                        "%.2f m (min / mean / max), %llu outside the range filter",
                        static_cast<unsigned long long>(points), min_range_m, mean_range_m,
                        max_range_m, static_cast<unsigned long long>(points_outside_range));
  if (scan_angle_points > 0) {
    std::snprintf(text + n, sizeof(text) - n,
                  "; recovered across-track angle %.2f .. %.2f deg, LAS scan angle minus "
                  "recovered %.3f deg mean, %.3f deg rms (%llu points)",
                  recovered_scan_angle_min_deg, recovered_scan_angle_max_deg,
                  scan_angle_mean_difference_deg, scan_angle_rms_difference_deg,
                  static_cast<unsigned long long>(scan_angle_points));
  } else {
    std::snprintf(text + n, sizeof(text) - n, "; the files carry no scan angle");
  }
  return text;
}

LasLidarReader::LasLidarReader(const LasSourceOptions& options, const Trajectory& trajectory)
    : options_(options),
      trajectory_(trajectory),
      cursor_(trajectory),
      lidar_from_body_(options.production_body_from_lidar.Inverse()) {
  Require(!options.paths.empty(), "LAS source: no files");
  Require(!trajectory.empty(), "LAS source: the trajectory is empty");
  Require(std::isfinite(options.production_lidar_time_offset_s),
          "LAS source: the production time offset must be finite");
  int manifest_epsg = 0;
  if (!options.crs.empty() && !Crs::ParseEpsgText(options.crs, &manifest_epsg)) {
    throw Error("lidar.crs: '" + options.crs + "' is not of the form EPSG:NNNNN");
  }
  VelodyneModel model;
  if (VelodyneModelFromString(options.model, &model)) {
    std::vector<std::pair<double, int>> lasers;
    for (int i = 0; i < NumLasers(model); ++i) {
      lasers.emplace_back(DegToRad(DefaultVerticalAngleDeg(model, i)), i);
    }
    std::sort(lasers.begin(), lasers.end());
    for (std::size_t k = 0; k < lasers.size(); ++k) {
      laser_by_elevation_.push_back(static_cast<std::uint8_t>(lasers[k].second));
      if (k > 0) {
        laser_sine_boundaries_.push_back(std::sin(0.5 * (lasers[k - 1].first + lasers[k].first)));
      }
    }
  }
  const double offset = options.production_lidar_time_offset_s;
  std::string crs_names;
  for (const std::string& path : options.paths) {
    auto strip = std::make_unique<Strip>();
    strip->path = path;
    strip->reader = std::make_unique<LasReader>(path);
    const LasHeader& h = strip->reader->header();
    if (!h.has_gps_time()) {
      throw Error(FileErrorMessage(path, 104,
                                   "point format " + std::to_string(h.point_format) +
                                       " has no GPS time; inverse georeferencing needs every "
                                       "point's time (formats 1, 3 - 10)"));
    }
    if (!h.crs_problem.empty()) {
      throw Error(FileErrorMessage(
          path, "unsupported coordinate reference system in the " + h.crs_source + ": " +
                    h.crs_problem +
                    " (boresight converts WGS 84 UTM EPSG:326zz/327zz, geographic 4326/4979 and "
                    "ECEF 4978; reproject the strips, e.g. with pdal translate)"));
    }
    int epsg = h.crs_epsg;
    if (epsg != 0 && manifest_epsg != 0 && epsg != manifest_epsg) {
      throw Error(FileErrorMessage(path, "the file's " + h.crs_source +
                                             " state EPSG:" + std::to_string(epsg) +
                                             " but the manifest's lidar.crs "
                                             "says " +
                                             options.crs));
    }
    if (epsg == 0) epsg = manifest_epsg;
    if (epsg == 0) {
      throw Error(FileErrorMessage(
          path,
          "states no coordinate reference system (no GeoTIFF keys, no WKT VLR): give it "
          "in the manifest as lidar.crs: EPSG:NNNNN"));
    }
    try {
      strip->crs = Crs::FromEpsg(epsg);
    } catch (const Error& e) {
      throw Error(FileErrorMessage(path, e.what()));
    }
    strip->local_from_file =
        std::make_unique<CachedSmoothMap>(LocalFromCrsMap(trajectory.frame(), strip->crs));
    strip->adjusted_standard = h.adjusted_standard_gps_time();
    if (h.point_count == 0) {
      strip->first_time_gps_sow = std::numeric_limits<double>::infinity();
    } else {
      // The time type, from the first point: the header's claim against the values.
      LasReader peek(path);
      std::vector<LasPoint> first;
      peek.ReadBatch(&first, 1);
      const double raw = first.front().gps_time;
      if (!strip->adjusted_standard && (raw < 0 || raw > kSecondsPerWeek)) {
        throw Error(FileErrorMessage(
            path, 6,
            "time type mismatch: the global encoding (bit 0 clear) says GPS seconds of the "
            "week, but the first point's time " +
                FormatTime(raw) +
                " s is outside 0..604800 s (adjusted standard GPS time? then set bit 0)"));
      }
      const double sow = SecondsOfWeek(raw, strip->adjusted_standard);
      if (!trajectory.Contains(sow + offset)) {
        const double other = strip->adjusted_standard ? raw : SecondsOfWeek(raw, true);
        if (trajectory.Contains(other + offset)) {
          throw Error(FileErrorMessage(
              path, 6,
              std::string("time type mismatch with the trajectory: the global encoding says ") +
                  (strip->adjusted_standard ? "adjusted standard GPS time" : "GPS week seconds") +
                  ", which puts the first point at " + FormatTime(sow) +
                  " s of week, outside the trajectory " + SpanOf(trajectory) + "; read as " +
                  (strip->adjusted_standard ? "GPS week seconds" : "adjusted standard GPS time") +
                  " it falls inside: fix bit 0 of the global encoding"));
        }
      }
      strip->first_time_gps_sow = sow;
    }
    total_points_ += h.point_count;
    if (crs_names.find(strip->crs.Name()) == std::string::npos) {
      crs_names += (crs_names.empty() ? "" : ", ") + strip->crs.Name();
    }
    strips_.push_back(std::move(strip));
  }
  std::stable_sort(strips_.begin(), strips_.end(),
                   [](const std::unique_ptr<Strip>& a, const std::unique_ptr<Strip>& b) {
                     return a->first_time_gps_sow < b->first_time_gps_sow;
                   });
  stats_.sensor_model = "LAS (" + std::to_string(strips_.size()) +
                        (strips_.size() == 1 ? " file" : " files") + ", " + crs_names + ")";
  stats_.time_source = strips_.front()->adjusted_standard ? "LAS adjusted standard GPS time"
                                                          : "LAS GPS week seconds";
  UpdateStats();
}

LasLidarReader::~LasLidarReader() = default;

bool LasLidarReader::ReadBatch(LidarPoints* batch) {
  batch->clear();
  batch->reserve(kPointsPerBatch);
  const double offset = options_.production_lidar_time_offset_s;
  while (batch->empty() && current_ < strips_.size()) {
    Strip& strip = *strips_[current_];
    const std::uint64_t first_index = strip.reader->points_read();
    if (!strip.reader->ReadBatch(&las_batch_, kPointsPerBatch)) {
      ++current_;
      continue;
    }
    points_done_ += las_batch_.size();
    const LasHeader& h = strip.reader->header();
    stats_.bytes_read += las_batch_.size() * h.point_record_length;
    for (std::size_t i = 0; i < las_batch_.size(); ++i) {
      const LasPoint& q = las_batch_[i];
      const double t = SecondsOfWeek(q.gps_time, strip.adjusted_standard);
      const double pose_time = t + offset;
      if (!trajectory_.Contains(pose_time)) {
        const std::uint64_t index = first_index + i;
        throw Error(FileErrorMessage(
            strip.path, h.offset_to_point_data + index * h.point_record_length,
            "point " + std::to_string(index) + " at GPS time " + FormatTime(t) + " s of week" +
                (offset != 0 ? " (pose time " + FormatTime(pose_time) + " s)" : "") +
                (trajectory_.InGap(pose_time) && pose_time >= trajectory_.start_time() &&
                         pose_time <= trajectory_.end_time()
                     ? " falls in a gap of the trajectory " + SpanOf(trajectory_)
                     : " is outside the trajectory's span " + SpanOf(trajectory_)) +
                ": the strips must have been georeferenced from this trajectory"));
      }
      const Eigen::Vector3d local = (*strip.local_from_file)(q.position);
      const Rigid3d local_from_body = cursor_.LocalFromBodyAt(pose_time);
      const Eigen::Vector3d body =
          local_from_body.rotation.transpose() * (local - local_from_body.translation);
      const Eigen::Vector3d lidar = lidar_from_body_ * body;
      const double range = lidar.norm();
      if (range < options_.min_range_m || range > options_.max_range_m) {
        ++georeferencing_.points_outside_range;
        continue;
      }
      InverseGeoreferencingStats& g = georeferencing_;
      if (g.points == 0) {
        g.min_range_m = g.max_range_m = range;
        g.recovered_scan_angle_min_deg = std::numeric_limits<double>::infinity();
        g.recovered_scan_angle_max_deg = -std::numeric_limits<double>::infinity();
      }
      ++g.points;
      g.min_range_m = std::min(g.min_range_m, range);
      g.max_range_m = std::max(g.max_range_m, range);
      range_sum_m_ += range;
      if (q.scan_angle_deg != 0.0f) {
        const double recovered_deg = RadToDeg(std::atan2(body.y(), body.z()));
        const double d = static_cast<double>(q.scan_angle_deg) - recovered_deg;
        ++g.scan_angle_points;
        angle_difference_sum_ += d;
        angle_difference_square_sum_ += d * d;
        g.recovered_scan_angle_min_deg = std::min(g.recovered_scan_angle_min_deg, recovered_deg);
        g.recovered_scan_angle_max_deg = std::max(g.recovered_scan_angle_max_deg, recovered_deg);
      }
      LidarPoint p;
      p.time_gps_sow = t;
      p.point_in_lidar_m = lidar.cast<float>();
      p.intensity = static_cast<std::uint8_t>(q.intensity >> 8);
      if (!laser_sine_boundaries_.empty()) {
        // The nearest factory elevation: sorted boundaries between neighbours, in sine.
        const double sine = lidar.z() / range;
        const std::size_t rank = static_cast<std::size_t>(
            std::upper_bound(laser_sine_boundaries_.begin(), laser_sine_boundaries_.end(), sine) -
            laser_sine_boundaries_.begin());
        p.laser_id = laser_by_elevation_[rank];
      }
      batch->push_back(p);
    }
  }
  for (const LidarPoint& p : *batch) {  // the span (strips need not be in time order)
    if (stats_.points == 0) stats_.first_time_gps_sow = stats_.last_time_gps_sow = p.time_gps_sow;
    stats_.first_time_gps_sow = std::min(stats_.first_time_gps_sow, p.time_gps_sow);
    stats_.last_time_gps_sow = std::max(stats_.last_time_gps_sow, p.time_gps_sow);
    ++stats_.points;
  }
  UpdateStats();
  return !batch->empty();
}

void LasLidarReader::UpdateStats() {
  InverseGeoreferencingStats& g = georeferencing_;
  if (g.points > 0) g.mean_range_m = range_sum_m_ / static_cast<double>(g.points);
  if (g.scan_angle_points > 0) {
    const double n = static_cast<double>(g.scan_angle_points);
    g.scan_angle_mean_difference_deg = angle_difference_sum_ / n;
    g.scan_angle_rms_difference_deg = std::sqrt(angle_difference_square_sum_ / n);
  }
  stats_.notes = g.BriefReport();
}

double LasLidarReader::FractionRead() const {
  return total_points_ == 0
             ? 1.0
             : static_cast<double>(points_done_) / static_cast<double>(total_points_);
}

}  // namespace boresight
