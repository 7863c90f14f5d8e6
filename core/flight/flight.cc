#include "core/flight/flight.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>
#include <utility>

#include "core/lidar/ros_bag_readers.h"
#include "core/nav/ascii_trajectory.h"
#include "core/nav/pose_text.h"
#include "core/nav/sbet.h"
#include "core/util/error.h"

namespace boresight {
namespace {

std::string FormatTime(double t) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6f", t);
  return buffer;
}

void CheckCancel(ProgressSink* progress) {
  if (progress != nullptr && progress->IsCancelRequested()) throw Cancelled{};
}

// Keeps every stride-th candidate; halves the kept set (doubling the stride) when it would
// exceed the budget. kept[j] is always candidate j * stride.
class Thinner {
 public:
  Thinner(std::uint64_t stride, std::uint64_t budget) : stride_(stride), budget_(budget) {}

  bool Keep() { return candidates_++ % stride_ == 0; }

  // Call after appending; returns how many kept points it removed.
  std::uint64_t Enforce(LidarPoints* kept) {
    std::uint64_t removed = 0;
    while (budget_ > 0 && kept->size() > budget_) {
      std::size_t out = 0;
      for (std::size_t j = 0; j < kept->size(); j += 2) (*kept)[out++] = (*kept)[j];
      removed += kept->size() - out;
      kept->resize(out);
      stride_ *= 2;
      applied_ = true;
    }
    return removed;
  }

  std::uint64_t stride() const { return stride_; }
  bool applied() const { return applied_; }

 private:
  std::uint64_t stride_;
  std::uint64_t budget_;
  std::uint64_t candidates_ = 0;
  bool applied_ = false;
};

}  // namespace

void LoadFlightOptions::Check() const {
  Require(decimation >= 1, "LoadFlightOptions.decimation must be >= 1");
  Require(max_points == 0 || max_points >= 2, "LoadFlightOptions.max_points must be 0 or >= 2");
  Require(std::isfinite(min_range_m) && min_range_m >= 0.0,
          "LoadFlightOptions.min_range_m must be >= 0");
  Require(std::isfinite(max_range_m) && max_range_m > min_range_m,
          "LoadFlightOptions.max_range_m must be greater than min_range_m");
  Require(std::isfinite(max_trajectory_gap_s) && max_trajectory_gap_s > 0.0,
          "LoadFlightOptions.max_trajectory_gap_s must be a positive number of seconds");
}

std::string FlightLoadStats::BriefReport() const {
  std::ostringstream out;
  const std::uint64_t outside =
      points_before_trajectory + points_after_trajectory + points_in_trajectory_gaps;
  out << "kept " << points_kept << " of " << points_read << " LiDAR points";
  if (final_decimation > 1) {
    out << " (every " << final_decimation << "th" << (budget_applied ? ", point budget" : "")
        << ")";
  }
  out << "; " << outside << " outside the trajectory (" << points_before_trajectory << " before, "
      << points_after_trajectory << " after";
  if (points_in_trajectory_gaps > 0) out << ", " << points_in_trajectory_gaps << " in its gaps";
  out << "); trajectory " << trajectory_records << " records "
      << FormatTime(trajectory_start_gps_sow) << " .. " << FormatTime(trajectory_end_gps_sow)
      << " s; LiDAR " << FormatTime(first_point_time_gps_sow) << " .. "
      << FormatTime(last_point_time_gps_sow) << " s (offset " << lidar_time_offset_s << " s)";
  if (points_read > 0 && 2 * outside > points_read) {
    out << "; WARNING: most points are outside the trajectory - check time.lidar_time_offset_s "
           "and time.leap_seconds";
  }
  if (had_to_sort) out << "; reader batches were out of time order (sorted)";
  if (!lidar.gps_fixes.empty()) out << "; " << gps_fixes.BriefReport();
  char seconds_text[32];
  std::snprintf(seconds_text, sizeof(seconds_text), "%.2f", seconds);
  out << "; " << seconds_text << " s";
  return out.str();
}

TrajectoryOptions TrajectoryOptionsFor(const LoadFlightOptions& options) {
  TrajectoryOptions t;
  t.origin = options.origin;
  t.max_gap_s = options.max_trajectory_gap_s;
  return t;
}

Trajectory LoadTrajectory(const TrajectorySource& source, const TrajectoryOptions& options) {
  if (source.format == "sbet") return Trajectory(ReadSbet(source.path), source.path, options);
  if (source.format == "novatel-ascii") {
    return Trajectory(ReadNovatelAscii(source.path), source.path, options);
  }
  if (source.format == "pose-text" || source.format == "pose-3x4-text" ||
      source.format == "ros1-bag" || source.format == "ros2-bag") {
    if (!source.has_origin) {
      throw Error(FileErrorMessage(source.path, "a " + source.format +
                                                    " trajectory needs the geodetic origin of its "
                                                    "local frame (trajectory.origin)"));
    }
    PoseTextOptions pose;
    pose.three_by_four = source.format == "pose-3x4-text";
    if (!ParseTimeSystem(source.time_system, &pose.time_system)) {
      throw Error(FileErrorMessage(
          source.path, "unknown time system '" + source.time_system + "' (unix, gps-sow)"));
    }
    pose.utc_offset_h = source.utc_offset_h;
    pose.leap_seconds = source.leap_seconds;
    const LocalTangentFrame frame(Geodetic{DegToRad(source.origin_latitude_deg),
                                           DegToRad(source.origin_longitude_deg),
                                           source.origin_height_m});
    if (source.format != "ros1-bag" && source.format != "ros2-bag") {
      return Trajectory(ReadPoseText(source.path, pose, frame), source.path, frame, options);
    }
    RosPoseOptions ros;
    ros.format = source.format;
    ros.topic = source.topic;
    ros.orientation_topic = source.orientation_topic;
    ros.frame = &frame;
    ros.parent_frame = source.parent_frame;
    ros.child_frame = source.child_frame;
    ros.time_system = pose.time_system;
    ros.leap_seconds = source.leap_seconds;
    ros.max_gap_s = options.max_gap_s;
    std::string topic;
    const std::vector<StampedPose> poses = ReadRosBagPoses(source.path, ros, &topic);
    std::vector<NavRecord> records;
    records.reserve(poses.size());
    for (const StampedPose& p : poses) {
      records.push_back(NavRecordFromLocalPose(p.time_gps_sow, p.local_from_body, frame));
    }
    DeriveMotionFromPoses(&records, frame);
    return Trajectory(std::move(records), source.path + " (topic " + topic + ")", frame, options);
  }
  if (source.format == "ascii") {
    return Trajectory(ReadAsciiTrajectory(source.path, source.ascii), source.path, options);
  }
  throw Error(FileErrorMessage(source.path, "unknown trajectory format '" + source.format + "'"));
}

LidarReaderOptions LidarReaderOptionsFor(const FlightManifest& manifest,
                                         const LoadFlightOptions& options) {
  LidarReaderOptions r;
  r.format = manifest.lidar.format;
  r.model = manifest.lidar.model;
  r.calibration_xml = manifest.lidar.calibration_xml;
  r.leap_seconds = manifest.leap_seconds;
  r.min_range_m = options.min_range_m;
  r.max_range_m = options.max_range_m;
  r.keep_second_returns = options.keep_second_returns;
  r.time_field = manifest.lidar.time_field;
  r.time_system = manifest.lidar.time_system;
  r.topic = manifest.lidar.topic;
  return r;
}

namespace {

// The filtering shared by LoadFlightFromReader and StreamFlightPointsFromReader: time offset,
// trajectory span and gaps, decimation (thinner.Keep). Reads the whole recording once; every
// batch's accepted points go to on_batch(LidarPoints* accepted, double fraction_read).
// Returns with the statistics filled except points_kept, final_decimation, budget_applied
// and seconds.
template <typename OnBatch>
void ReadAcceptedPoints(const FlightManifest& manifest, const Trajectory& trajectory,
                        LidarReader& reader, Thinner* thinner, FlightLoadStats* stats,
                        ProgressSink* progress, OnBatch on_batch) {
  if (trajectory.empty()) throw Error(FileErrorMessage(manifest.manifest_path, "empty trajectory"));
  stats->lidar_time_offset_s = manifest.lidar_time_offset_s;
  stats->trajectory_start_gps_sow = trajectory.start_time();
  stats->trajectory_end_gps_sow = trajectory.end_time();
  stats->trajectory_records = trajectory.size();
  const std::string stage =
      "reading " + std::filesystem::path(manifest.lidar.path).filename().string();
  const double offset = manifest.lidar_time_offset_s;
  const double t0 = trajectory.start_time(), t1 = trajectory.end_time();
  const bool has_gaps = !trajectory.gaps().empty();
  LidarPoints batch;
  double last_accepted_time = -std::numeric_limits<double>::infinity();
  bool first = true;
  if (progress != nullptr) progress->Update(stage, 0.0);
  while (true) {
    CheckCancel(progress);
    if (!reader.ReadBatch(&batch)) break;
    stats->points_read += batch.size();
    std::size_t accepted = 0;
    for (LidarPoint p : batch) {
      p.time_gps_sow += offset;
      if (first) {
        stats->first_point_time_gps_sow = stats->last_point_time_gps_sow = p.time_gps_sow;
        first = false;
      }
      stats->first_point_time_gps_sow = std::min(stats->first_point_time_gps_sow, p.time_gps_sow);
      stats->last_point_time_gps_sow = std::max(stats->last_point_time_gps_sow, p.time_gps_sow);
      if (!(p.time_gps_sow >= t0)) {
        ++stats->points_before_trajectory;
        continue;
      }
      if (p.time_gps_sow > t1) {
        ++stats->points_after_trajectory;
        continue;
      }
      if (has_gaps && trajectory.InGap(p.time_gps_sow)) {
        ++stats->points_in_trajectory_gaps;
        continue;
      }
      if (!thinner->Keep()) {
        ++stats->points_decimated;
        continue;
      }
      if (p.time_gps_sow < last_accepted_time) stats->had_to_sort = true;
      last_accepted_time = p.time_gps_sow;
      batch[accepted++] = p;  // in place: accepted <= the index read
    }
    batch.resize(accepted);
    const double fraction = std::clamp(reader.FractionRead(), 0.0, 1.0);
    on_batch(&batch, fraction);
    if (progress != nullptr) progress->Update(stage, fraction);
  }
  stats->lidar = reader.stats();
  // A gross offset between the LiDAR's clock and the trajectory's, seen in the LiDAR's own
  // GPS fixes, is named before any work is spent on points posed at the wrong times.
  stats->gps_fixes = CompareGpsFixesWithTrajectory(stats->lidar.gps_fixes, trajectory, offset);
  const std::string problem = GrossTimeOffsetProblem(stats->gps_fixes, manifest.leap_seconds);
  if (!problem.empty()) {
    throw Error(FileErrorMessage(manifest.lidar.path, problem +
                                                          "; check time.leap_seconds and "
                                                          "time.lidar_time_offset_s in " +
                                                          manifest.manifest_path));
  }
}

// The errors of a load that kept nothing.
void CheckSomethingKept(const FlightManifest& manifest, const FlightLoadStats& stats,
                        const LoadFlightOptions& options) {
  if (stats.points_read == 0) {
    throw Error(FileErrorMessage(manifest.lidar.path, "the LiDAR recording holds no points"));
  }
  if (stats.points_kept == 0) {
    throw Error(FileErrorMessage(
        manifest.lidar.path,
        "no LiDAR point falls inside the span of the trajectory " + manifest.trajectory.path +
            " [" + FormatTime(stats.trajectory_start_gps_sow) + ", " +
            FormatTime(stats.trajectory_end_gps_sow) + "] s: the points span [" +
            FormatTime(stats.first_point_time_gps_sow) + ", " +
            FormatTime(stats.last_point_time_gps_sow) + "] s after the time offset" +
            (stats.points_in_trajectory_gaps > 0
                 ? " (" + std::to_string(stats.points_in_trajectory_gaps) +
                       " fell in trajectory gaps longer than max_trajectory_gap_s = " +
                       std::to_string(options.max_trajectory_gap_s) + " s)"
                 : std::string()) +
            "; check time.lidar_time_offset_s and time.leap_seconds in " + manifest.manifest_path));
  }
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Flight LoadFlightFromReader(const FlightManifest& manifest, Trajectory trajectory,
                            LidarReader& reader, const LoadFlightOptions& options,
                            ProgressSink* progress) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  Flight flight;
  flight.manifest = manifest;
  FlightLoadStats& stats = flight.stats;
  LidarPoints& kept = flight.points;
  Thinner thinner(options.decimation, options.max_points);
  bool reserved = false;
  ReadAcceptedPoints(manifest, trajectory, reader, &thinner, &stats, progress,
                     [&](LidarPoints* accepted, double fraction) {
                       kept.insert(kept.end(), accepted->begin(), accepted->end());
                       stats.points_decimated += thinner.Enforce(&kept);
                       // Reserve once, from the rate so far, so a long flight does not grow by
                       // doubling (which would briefly need three times the memory).
                       if (!reserved && fraction >= 0.02) {
                         const double estimate =
                             static_cast<double>(kept.size()) / fraction * 1.05 + 1024.0;
                         double target = estimate;
                         if (options.max_points > 0)
                           target = std::min(target, static_cast<double>(options.max_points));
                         if (target > static_cast<double>(kept.capacity())) {
                           kept.reserve(static_cast<std::size_t>(target));
                         }
                         reserved = true;
                       }
                     });
  if (stats.had_to_sort) {
    std::stable_sort(kept.begin(), kept.end(), [](const LidarPoint& a, const LidarPoint& b) {
      return a.time_gps_sow < b.time_gps_sow;
    });
  }
  if (kept.capacity() > kept.size() + kept.size() / 8 + 4096) kept.shrink_to_fit();
  stats.points_kept = kept.size();
  stats.final_decimation = thinner.stride();
  stats.budget_applied = thinner.applied();
  CheckSomethingKept(manifest, stats, options);
  flight.trajectory = std::move(trajectory);
  stats.seconds = SecondsSince(start);
  if (progress != nullptr) {
    progress->Update("reading " + std::filesystem::path(manifest.lidar.path).filename().string(),
                     1.0);
  }
  return flight;
}

FlightLoadStats StreamFlightPointsFromReader(const FlightManifest& manifest,
                                             const Trajectory& trajectory, LidarReader& reader,
                                             const LoadFlightOptions& options,
                                             const FlightPointSink& sink, ProgressSink* progress) {
  options.Check();
  Require(options.max_points == 0,
          "LoadFlightOptions.max_points (a budget of the in-memory load) must be 0 when "
          "streaming; use decimation");
  const auto start = std::chrono::steady_clock::now();
  FlightLoadStats stats;
  Thinner thinner(options.decimation, 0);
  ReadAcceptedPoints(manifest, trajectory, reader, &thinner, &stats, progress,
                     [&](LidarPoints* accepted, double) {
                       stats.points_kept += accepted->size();
                       if (!accepted->empty()) sink(*accepted);
                     });
  stats.final_decimation = thinner.stride();
  CheckSomethingKept(manifest, stats, options);
  stats.seconds = SecondsSince(start);
  if (progress != nullptr) {
    progress->Update("reading " + std::filesystem::path(manifest.lidar.path).filename().string(),
                     1.0);
  }
  return stats;
}

}  // namespace boresight
